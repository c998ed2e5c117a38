"""Options ``(I, pi, beta)``: Markov options, primitive actions and semi-Markov options.

An option is started with :meth:`OptionBase.activate`, which returns an
:class:`Activation` holding whatever local state the option keeps while it runs (nothing
for Markov options, a step counter or a position in a sequence for semi-Markov ones).  The
activation chooses either a primitive action (an ``int``) or another option, which the
call-and-return executor (:mod:`ldlf.rl.options.execution`) then runs to completion.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import Any, TypeAlias

import numpy as np

from ldlf.rl.tabular.sampling import sample_index

__all__ = [
    "Activation",
    "Choice",
    "OptionBase",
    "Option",
    "primitive_option",
    "primitive_options",
    "SemiMarkovOption",
    "TimeoutOption",
    "SequenceOption",
]

#: what an activation chooses: a primitive action or an option to call
Choice: TypeAlias = "int | OptionBase"


class Activation(ABC):
    """One running instance of an option (its local execution state)."""

    @abstractmethod
    def choose(self, state: int, rng: np.random.Generator) -> Choice:
        """Picks a primitive action or a sub-option to run in ``state``."""

    @abstractmethod
    def terminates(self, state: int, rng: np.random.Generator) -> bool:
        """Samples whether the option stops on entering ``state``.

        Called after each primitive action chosen by this activation, and after each
        sub-option it called has returned.
        """


class OptionBase(ABC):
    """Common interface of all options."""

    name: str

    #: Whether pi and beta depend only on the current state.
    is_markov: bool = False

    @abstractmethod
    def initiates(self, state: int) -> bool:
        """Whether ``state`` is in the initiation set ``I``."""

    @abstractmethod
    def activate(self, state: int) -> Activation:
        """Starts the option in ``state`` and returns its activation."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


# the values are whatever the user's function or array holds: numbers or probability vectors
def _as_function(value: object, what: str) -> Callable[[int], Any]:
    if callable(value):
        return value
    array = np.asarray(value)
    if array.ndim == 0:
        raise ValueError(
            f"expected a callable or a per-state array for {what}, actually: {value!r}"
        )

    def lookup(state: int) -> Any:
        return array[int(state)]

    return lookup


class Option(OptionBase):
    """A Markov option over primitive actions.

    Each component may be given as a callable of the state index or as a per-state array:

    Args:
        initiation: ``I(s) -> bool`` or a boolean vector ``[S]``.
        policy: ``pi(s) -> probabilities over actions`` or an array ``[S, A]``.
        termination: ``beta(s) -> probability`` or a vector ``[S]`` with entries in [0, 1].
        name: Label used in reprs and plots.

    Raises:
        ValueError: If given arrays are malformed.
    """

    is_markov = True

    def __init__(
        self,
        initiation: Callable[[int], bool] | np.ndarray | Sequence[bool],
        policy: Callable[[int], np.ndarray] | np.ndarray,
        termination: Callable[[int], float] | np.ndarray | Sequence[float],
        *,
        name: str = "option",
    ) -> None:
        if not callable(policy):
            pi = np.asarray(policy, dtype=float)
            if pi.ndim != 2:
                raise ValueError(f"expected a policy array of shape (S, A), actually: {pi.shape}")
            if np.any(pi < 0) or not np.allclose(pi.sum(axis=1), 1.0):
                raise ValueError(
                    "expected policy rows that are probability vectors, actually: row sums "
                    f"{pi.sum(axis=1).round(6).tolist()[:8]}, minimum {pi.min():.3g}"
                )
            policy = pi
        if not callable(termination):
            beta = np.asarray(termination, dtype=float)
            if beta.ndim != 1 or np.any((beta < 0) | (beta > 1)):
                raise ValueError(
                    f"expected a termination vector with entries in [0, 1], actually: {beta}"
                )
            termination = beta
        self._initiation = _as_function(initiation, "initiation")
        self._policy = _as_function(policy, "policy")
        self._termination = _as_function(termination, "termination")
        self.name = name

    def initiates(self, state: int) -> bool:
        """Whether the option may start in ``state``."""
        return bool(self._initiation(state))

    def action_probabilities(self, state: int) -> np.ndarray:
        """``pi(. | s)`` as a float vector."""
        return np.asarray(self._policy(state), dtype=float)

    def termination_probability(self, state: int) -> float:
        """``beta(s)``."""
        return float(self._termination(state))

    def activate(self, state: int) -> Activation:
        """Markov options keep no local state."""
        return _MarkovActivation(self)

    def initiation_vector(self, num_states: int) -> np.ndarray:
        """``I`` as a boolean vector over ``range(num_states)``."""
        return np.array([self.initiates(s) for s in range(num_states)], dtype=bool)

    def policy_matrix(self, num_states: int) -> np.ndarray:
        """``pi`` as an ``[S, A]`` array (validated)."""
        pi = np.array([self.action_probabilities(s) for s in range(num_states)], dtype=float)
        if np.any(pi < 0) or not np.allclose(pi.sum(axis=1), 1.0):
            raise ValueError(
                f"expected option {self.name!r} to give distributions over actions, actually: "
                f"row sums {pi.sum(axis=1).round(6).tolist()[:8]}, minimum {pi.min():.3g}"
            )
        return pi

    def termination_vector(self, num_states: int) -> np.ndarray:
        """``beta`` as a vector over ``range(num_states)`` (validated)."""
        beta = np.array([self.termination_probability(s) for s in range(num_states)])
        if np.any((beta < 0) | (beta > 1)):
            raise ValueError(f"expected beta in [0, 1] for {self.name!r}, actually: {beta}")
        return beta


class _MarkovActivation(Activation):
    def __init__(self, option: Option) -> None:
        self.option = option

    def choose(self, state: int, rng: np.random.Generator) -> Choice:
        return sample_index(self.option.action_probabilities(state), rng)

    def terminates(self, state: int, rng: np.random.Generator) -> bool:
        beta = self.option.termination_probability(state)
        return beta >= 1.0 or (beta > 0.0 and rng.random() < beta)


def primitive_option(action: int, num_actions: int, *, name: str | None = None) -> Option:
    """A primitive action as a one-step option (available everywhere, beta = 1).

    Args:
        action: The action index.
        num_actions: Size of the action set.
        name: Label; defaults to ``"a<action>"``.
    """
    if not 0 <= action < num_actions:
        raise ValueError(f"expected an action in [0, {num_actions}), actually: {action}")
    probs = np.zeros(num_actions)
    probs[action] = 1.0
    probs.setflags(write=False)
    return Option(lambda s: True, lambda s: probs, lambda s: 1.0, name=name or f"a{action}")


def primitive_options(num_actions: int) -> list[Option]:
    """All primitive actions as one-step options, in action order."""
    return [primitive_option(a, num_actions) for a in range(num_actions)]


class SemiMarkovOption(OptionBase):
    """Base class of options whose policy or termination depends on the history."""

    is_markov = False


class TimeoutOption(SemiMarkovOption):
    """Runs a Markov option but stops after at most ``max_steps`` primitive steps.

    The step counter is the activation's local state, which makes the option semi-Markov.

    Args:
        inner: The option to follow.
        max_steps: Time-out in primitive steps (positive).
        name: Label; defaults to ``"<inner>|<max_steps>"``.
    """

    def __init__(self, inner: Option, max_steps: int, *, name: str | None = None) -> None:
        if max_steps <= 0:
            raise ValueError(f"expected a positive max_steps, actually: {max_steps}")
        self.inner = inner
        self.max_steps = int(max_steps)
        self.name = name or f"{inner.name}|{max_steps}"

    def initiates(self, state: int) -> bool:
        """Same initiation set as the wrapped option."""
        return self.inner.initiates(state)

    def activate(self, state: int) -> Activation:
        """Fresh counter for each run."""
        return _TimeoutActivation(self)


class _TimeoutActivation(Activation):
    def __init__(self, option: TimeoutOption) -> None:
        self.option = option
        self.steps = 0

    def choose(self, state: int, rng: np.random.Generator) -> Choice:
        self.steps += 1
        return sample_index(self.option.inner.action_probabilities(state), rng)

    def terminates(self, state: int, rng: np.random.Generator) -> bool:
        if _MarkovActivation(self.option.inner).terminates(state, rng):
            return True
        return self.steps >= self.option.max_steps


class SequenceOption(SemiMarkovOption):
    """Calls its children one after the other (call-and-return), then terminates.

    Children may be options or primitive action indices; the option's position in the
    sequence is the activation's local state.

    Args:
        children: Non-empty sequence of options / actions.
        name: Label.
    """

    def __init__(self, children: Sequence[Choice], *, name: str = "sequence") -> None:
        if len(children) == 0:
            raise ValueError("expected at least one child, actually: an empty sequence")
        for child in children:
            if not isinstance(child, (OptionBase, int, np.integer)):
                raise ValueError(f"expected options or action indices, actually: {child!r}")
        self.children = tuple(children)
        self.name = name

    def initiates(self, state: int) -> bool:
        """The first child's initiation set (any state if it is a primitive action)."""
        first = self.children[0]
        return first.initiates(state) if isinstance(first, OptionBase) else True

    def activate(self, state: int) -> Activation:
        """Starts at the first child."""
        return _SequenceActivation(self)


class _SequenceActivation(Activation):
    def __init__(self, option: SequenceOption) -> None:
        self.option = option
        self.position = 0

    def choose(self, state: int, rng: np.random.Generator) -> Choice:
        if self.position >= len(self.option.children):
            raise RuntimeError(f"sequence {self.option.name!r} asked to act after finishing")
        child = self.option.children[self.position]
        self.position += 1
        return child

    def terminates(self, state: int, rng: np.random.Generator) -> bool:
        return self.position >= len(self.option.children)
