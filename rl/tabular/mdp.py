"""Finite MDPs given by explicit arrays, with exact planning routines.

A :class:`TabularMDP` holds the one-step model ``P[s, a, s']`` and the expected rewards
``R[s, a]``.  Terminal states have value zero by definition: every backup multiplies the
value of the next state by ``1 - terminal[s']``, so a terminal state need not be absorbing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import cast

import numpy as np

__all__ = [
    "TabularMDP",
    "SweepResult",
    "q_from_values",
    "value_iteration",
    "evaluate_policy",
    "greedy_policy",
    "iterate_backups",
    "sweeps_to_tolerance",
]


def _check_probability_rows(array: np.ndarray, what: str, atol: float = 1e-8) -> None:
    if np.any(array < -atol):
        raise ValueError(f"expected non-negative {what}, actually: minimum {array.min():.3g}")
    sums = array.sum(axis=-1)
    if not np.allclose(sums, 1.0, atol=1e-6):
        worst = float(sums.flat[np.argmax(np.abs(sums - 1.0))])
        raise ValueError(f"expected {what} rows summing to 1, actually: a row sums to {worst:.6g}")


@dataclass(frozen=True, eq=False)
class TabularMDP:
    """A finite discounted MDP.

    Attributes:
        transitions: Array ``P[s, a, s']`` of transition probabilities.
        rewards: Array ``R[s, a]`` of expected immediate rewards.
        gamma: Discount factor in ``[0, 1)``.
        terminal: Boolean mask of terminal states (value zero, episode ends on entry).
        transition_rewards: Optional ``r[s, a, s']`` used by simulators; defaults to ``R``
            broadcast over next states.
    """

    transitions: np.ndarray
    rewards: np.ndarray
    gamma: float
    # None means "derive it": __post_init__ always replaces the default by an array, so the
    # fields are arrays for every reader (the ignores cover the default only)
    terminal: np.ndarray = field(default=None)  # type: ignore[arg-type]
    transition_rewards: np.ndarray = field(default=None)  # type: ignore[arg-type]

    def __post_init__(self) -> None:
        p = np.asarray(self.transitions, dtype=float)
        if p.ndim != 3 or p.shape[0] != p.shape[2]:
            raise ValueError(f"expected transitions of shape (S, A, S), actually: {p.shape}")
        num_states, num_actions, _ = p.shape
        _check_probability_rows(p, "transition probabilities")
        r = np.asarray(self.rewards, dtype=float)
        if r.shape != (num_states, num_actions):
            raise ValueError(
                f"expected rewards of shape {(num_states, num_actions)}, actually: {r.shape}"
            )
        if not 0.0 <= float(self.gamma) < 1.0:
            raise ValueError(f"expected gamma in [0, 1), actually: {self.gamma}")
        given_terminal = cast("np.ndarray | None", self.terminal)  # see the field comment
        given_rewards = cast("np.ndarray | None", self.transition_rewards)
        term = (
            np.zeros(num_states, dtype=bool)
            if given_terminal is None
            else np.asarray(given_terminal, dtype=bool)
        )
        if term.shape != (num_states,):
            raise ValueError(
                f"expected terminal mask of shape {(num_states,)}, actually: {term.shape}"
            )
        if given_rewards is None:
            rsas = np.broadcast_to(r[:, :, None], p.shape).copy()
        else:
            rsas = np.asarray(given_rewards, dtype=float)
            if rsas.shape != p.shape:
                raise ValueError(
                    f"expected transition_rewards of shape {p.shape}, actually: {rsas.shape}"
                )
        for name, value in (
            ("transitions", p),
            ("rewards", r),
            ("terminal", term),
            ("transition_rewards", rsas),
        ):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "gamma", float(self.gamma))

    @classmethod
    def from_transition_rewards(
        cls,
        transitions: np.ndarray,
        transition_rewards: np.ndarray,
        gamma: float,
        terminal: np.ndarray | None = None,
    ) -> TabularMDP:
        """Builds an MDP whose reward depends on the next state.

        Args:
            transitions: ``P[s, a, s']``.
            transition_rewards: ``r[s, a, s']``, the reward received on that transition.
            gamma: Discount factor.
            terminal: Terminal-state mask.

        Returns:
            The MDP with ``R[s, a] = sum_s' P[s, a, s'] r[s, a, s']``.
        """
        p = np.asarray(transitions, dtype=float)
        rsas = np.asarray(transition_rewards, dtype=float)
        if rsas.shape != p.shape:
            raise ValueError(
                f"expected transition_rewards of shape {p.shape}, actually: {rsas.shape}"
            )
        r = (p * rsas).sum(axis=2)
        if terminal is None:
            return cls(p, r, gamma, transition_rewards=rsas)
        return cls(p, r, gamma, terminal, rsas)

    @property
    def num_states(self) -> int:
        """Number of states."""
        return int(self.transitions.shape[0])

    @property
    def num_actions(self) -> int:
        """Number of primitive actions."""
        return int(self.transitions.shape[1])

    @property
    def continuation(self) -> np.ndarray:
        """``1 - terminal`` as floats: the weight of a next state's value in a backup."""
        return 1.0 - self.terminal.astype(float)


def q_from_values(mdp: TabularMDP, values: np.ndarray) -> np.ndarray:
    """One-step lookahead ``Q(s, a) = R(s, a) + gamma sum_s' P(s'|s, a) V(s')``.

    Args:
        mdp: The MDP.
        values: State values ``V[s]`` (terminal entries are ignored).

    Returns:
        Array ``Q[s, a]``.
    """
    v = np.asarray(values, dtype=float) * mdp.continuation
    return mdp.rewards + mdp.gamma * mdp.transitions @ v


@dataclass(frozen=True)
class SweepResult:
    """Outcome of an iterative planning run.

    Attributes:
        values: Final state values.
        sweeps: Number of synchronous sweeps performed.
        history: Values after each sweep, shape ``(sweeps + 1, S)``; row 0 is the start.
    """

    values: np.ndarray
    sweeps: int
    history: np.ndarray


def iterate_backups(
    backup: Callable[[np.ndarray], np.ndarray],
    num_states: int,
    *,
    tolerance: float = 1e-10,
    max_sweeps: int = 10_000,
    initial: np.ndarray | None = None,
) -> SweepResult:
    """Applies a synchronous backup operator until the values stop changing.

    Args:
        backup: Maps a value vector to the backed-up vector.
        num_states: Size of the value vector.
        tolerance: Stop when the sup-norm change of one sweep is below this.
        max_sweeps: Upper bound on the number of sweeps.
        initial: Starting values (zeros by default).

    Returns:
        The final values, sweep count and per-sweep history.
    """
    if tolerance <= 0:
        raise ValueError(f"expected a positive tolerance, actually: {tolerance}")
    v = np.zeros(num_states) if initial is None else np.asarray(initial, dtype=float).copy()
    history = [v.copy()]
    for sweep in range(1, max_sweeps + 1):
        new = backup(v)
        history.append(new.copy())
        delta = float(np.max(np.abs(new - v))) if num_states else 0.0
        v = new
        if delta < tolerance:
            return SweepResult(v, sweep, np.array(history))
    return SweepResult(v, max_sweeps, np.array(history))


def value_iteration(
    mdp: TabularMDP, *, tolerance: float = 1e-10, max_sweeps: int = 10_000
) -> SweepResult:
    """Synchronous value iteration over primitive actions, starting from ``V = 0``.

    Args:
        mdp: The MDP.
        tolerance: Stop when a sweep changes no value by more than this.
        max_sweeps: Upper bound on the number of sweeps.

    Returns:
        A :class:`SweepResult` with the (near-)optimal values.
    """
    mask = mdp.continuation

    def backup(v: np.ndarray) -> np.ndarray:
        return q_from_values(mdp, v).max(axis=1) * mask

    return iterate_backups(backup, mdp.num_states, tolerance=tolerance, max_sweeps=max_sweeps)


def evaluate_policy(mdp: TabularMDP, policy: np.ndarray) -> np.ndarray:
    """Exact value of a stationary stochastic policy by solving a linear system.

    Args:
        mdp: The MDP.
        policy: ``pi[s, a]``, rows summing to one.

    Returns:
        The values ``V^pi[s]`` (zero at terminal states).
    """
    pi = np.asarray(policy, dtype=float)
    if pi.shape != (mdp.num_states, mdp.num_actions):
        raise ValueError(
            f"expected a policy of shape {(mdp.num_states, mdp.num_actions)}, actually: {pi.shape}"
        )
    _check_probability_rows(pi, "policy probabilities")
    mask = mdp.continuation
    p_pi = np.einsum("sa,sat->st", pi, mdp.transitions) * mask[None, :]
    r_pi = (pi * mdp.rewards).sum(axis=1)
    a = np.eye(mdp.num_states) - mdp.gamma * p_pi
    values = np.linalg.solve(a, r_pi)
    return values * mask


def greedy_policy(q: np.ndarray, available: np.ndarray | None = None) -> np.ndarray:
    """Deterministic greedy policy (first maximiser) as a one-hot matrix.

    Args:
        q: Action or option values ``Q[s, o]``.
        available: Optional boolean mask of allowed choices per state.

    Returns:
        A one-hot array with the shape of ``q``.
    """
    q = np.asarray(q, dtype=float)
    masked = q if available is None else np.where(available, q, -np.inf)
    best = np.argmax(masked, axis=1)
    out = np.zeros_like(q)
    out[np.arange(q.shape[0]), best] = 1.0
    return out


def sweeps_to_tolerance(
    history: np.ndarray, target: np.ndarray, tolerance: float, states: np.ndarray | None = None
) -> int | None:
    """First sweep at which the values are within ``tolerance`` of ``target``.

    Args:
        history: Per-sweep values, as in :attr:`SweepResult.history`.
        target: Reference values (e.g. ``V*``).
        tolerance: Sup-norm tolerance.
        states: Optional index array restricting the comparison.

    Returns:
        The sweep index, or ``None`` if the history never gets that close.
    """
    errors = np.abs(np.asarray(history) - np.asarray(target)[None, :])
    if states is not None:
        errors = errors[:, states]
    ok = np.flatnonzero(errors.max(axis=1) <= tolerance)
    return int(ok[0]) if ok.size else None
