"""Exact option models and SMDP planning with them.

For a Markov option ``o = (I, pi, beta)`` on a tabular MDP the reward model
``R^o(s) = E[r_1 + gamma r_2 + ... + gamma^{k-1} r_k]`` and the discounted transition model
``P^o(s, x) = sum_k gamma^k Pr(k, s_k = x)`` satisfy (with ``D = diag(1 - beta)``,
``B = diag(beta)``, ``P_pi[s, s'] = sum_a pi(a|s) P(s'|s, a)``)::

    (I - gamma P_pi D) R^o = r_pi
    (I - gamma P_pi D) P^o = gamma P_pi B

Options always terminate on entering a terminal state of the MDP.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ldlf.rl.options.option import Option
from ldlf.rl.tabular.mdp import SweepResult, TabularMDP, iterate_backups

__all__ = [
    "OptionModels",
    "markov_option_arrays",
    "exact_option_model",
    "exact_option_models",
    "concatenate_option_models",
    "smdp_value_iteration",
    "option_values",
]


@dataclass(frozen=True, eq=False)
class OptionModels:
    """Models of a set of options.

    Attributes:
        reward: ``R[o, s]``.
        transition: ``P[o, s, x]`` (discounted; rows sum to ``E[gamma^k] <= 1``).
        available: ``I[s, o]``, whether option ``o`` may start in ``s``.
        terminal: Terminal-state mask (value zero).
    """

    reward: np.ndarray
    transition: np.ndarray
    available: np.ndarray
    terminal: np.ndarray

    def __post_init__(self) -> None:
        num_options, num_states = self.reward.shape
        if self.transition.shape != (num_options, num_states, num_states):
            raise ValueError(
                f"expected transition of shape {(num_options, num_states, num_states)}, "
                f"actually: {self.transition.shape}"
            )
        if self.available.shape != (num_states, num_options):
            raise ValueError(
                f"expected available of shape {(num_states, num_options)}, "
                f"actually: {self.available.shape}"
            )
        if self.terminal.shape != (num_states,):
            raise ValueError(
                f"expected terminal of shape {(num_states,)}, actually: {self.terminal.shape}"
            )

    @property
    def num_options(self) -> int:
        """Number of options."""
        return int(self.reward.shape[0])

    @property
    def num_states(self) -> int:
        """Number of states."""
        return int(self.reward.shape[1])


def markov_option_arrays(
    mdp: TabularMDP, options: Sequence[Option]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tabulates Markov options.

    Args:
        mdp: The MDP (fixes the numbers of states and actions).
        options: Markov options.

    Returns:
        ``(pi[O, S, A], beta[O, S], available[S, O])`` where ``beta`` is forced to 1 at
        terminal states.
    """
    for option in options:
        if not isinstance(option, Option):
            raise ValueError(f"expected Markov options (Option), actually: {option!r}")
    n = mdp.num_states
    pi = np.array([o.policy_matrix(n) for o in options]).reshape(len(options), n, -1)
    if pi.shape[2] != mdp.num_actions:
        raise ValueError(
            f"expected option policies over {mdp.num_actions} actions, actually: {pi.shape[2]}"
        )
    beta = np.array([o.termination_vector(n) for o in options]).reshape(len(options), n)
    beta = np.where(mdp.terminal[None, :], 1.0, beta)
    available = np.array([o.initiation_vector(n) for o in options]).reshape(len(options), n).T
    return pi, beta, available


def _model_from_arrays(
    mdp: TabularMDP, pi: np.ndarray, beta: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    p_pi = np.einsum("sa,sat->st", pi, mdp.transitions)
    r_pi = (pi * mdp.rewards).sum(axis=1)
    a = np.eye(mdp.num_states) - mdp.gamma * p_pi * (1.0 - beta)[None, :]
    reward = np.linalg.solve(a, r_pi)
    transition = np.linalg.solve(a, mdp.gamma * p_pi * beta[None, :])
    return reward, transition


def exact_option_model(mdp: TabularMDP, option: Option) -> tuple[np.ndarray, np.ndarray]:
    """Exact reward and discounted transition model of one Markov option.

    Args:
        mdp: The MDP.
        option: A Markov option whose policy is defined in every state.

    Returns:
        ``(R^o[S], P^o[S, S])``, defined for every start state (not only ``I``).
    """
    pi, beta, _ = markov_option_arrays(mdp, [option])
    return _model_from_arrays(mdp, pi[0], beta[0])


def exact_option_models(mdp: TabularMDP, options: Sequence[Option]) -> OptionModels:
    """Exact models of several Markov options, stacked into :class:`OptionModels`."""
    pi, beta, available = markov_option_arrays(mdp, options)
    rewards, transitions = [], []
    for o in range(len(options)):
        r, p = _model_from_arrays(mdp, pi[o], beta[o])
        rewards.append(r)
        transitions.append(p)
    return OptionModels(np.array(rewards), np.array(transitions), available, mdp.terminal.copy())


def concatenate_option_models(
    parts: Sequence[OptionModels], terminal: np.ndarray | None = None
) -> OptionModels:
    """One model set from several, options in order (e.g. models of different MDPs).

    Sutton, Precup & Singh (1999) plan for a goal inside a room with the hallway options'
    models computed "assuming there is no goal state" beside the primitive actions' models
    of the task: ``concatenate_option_models([exact_option_models(task, primitives),
    exact_option_models(goal_free, hallway)], task.terminal)``.

    Args:
        parts: Model sets over the same states.
        terminal: Terminal mask of the combined set (the first part's by default).

    Returns:
        The stacked :class:`OptionModels`.

    Raises:
        ValueError: No parts, or parts over different numbers of states.
    """
    if not parts:
        raise ValueError("expected at least one set of option models, actually: none")
    sizes = {part.num_states for part in parts}
    if len(sizes) != 1:
        raise ValueError(
            f"expected option models over the same states, actually: sizes {sorted(sizes)}"
        )
    mask = parts[0].terminal if terminal is None else np.asarray(terminal, dtype=bool)
    return OptionModels(
        np.concatenate([part.reward for part in parts]),
        np.concatenate([part.transition for part in parts]),
        np.concatenate([part.available for part in parts], axis=1),
        mask.copy(),
    )


def option_values(models: OptionModels, values: np.ndarray) -> np.ndarray:
    """``Q(s, o) = R^o(s) + sum_x P^o(s, x) V(x)`` for every pair (ignores availability).

    Args:
        models: Option models.
        values: State values (terminal entries are treated as zero).

    Returns:
        Array ``Q[s, o]``.
    """
    v = np.where(models.terminal, 0.0, np.asarray(values, dtype=float))
    return (models.reward + models.transition @ v).T


def smdp_value_iteration(
    models: OptionModels,
    *,
    tolerance: float = 1e-10,
    max_sweeps: int = 10_000,
    initial: np.ndarray | None = None,
) -> SweepResult:
    """Synchronous value iteration over options, ``V(s) = max_{o in O_s} Q(s, o)``.

    Args:
        models: Models of the options (with their initiation sets).
        tolerance: Stop when a sweep changes no value by more than this.
        max_sweeps: Upper bound on sweeps.
        initial: Starting values (zeros by default).

    Returns:
        The :class:`~ldlf.rl.tabular.mdp.SweepResult`; values are optimal for the option set.

    Raises:
        ValueError: If some non-terminal state has no available option.
    """
    stranded = np.flatnonzero(~models.available.any(axis=1) & ~models.terminal)
    if stranded.size:
        raise ValueError(
            f"expected an available option in every non-terminal state, actually: none in "
            f"states {stranded.tolist()[:10]}"
        )
    mask = ~models.available

    def backup(v: np.ndarray) -> np.ndarray:
        q = np.where(mask, -np.inf, option_values(models, v))
        return np.where(models.terminal, 0.0, q.max(axis=1))

    return iterate_backups(
        backup, models.num_states, tolerance=tolerance, max_sweeps=max_sweeps, initial=initial
    )
