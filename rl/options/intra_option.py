"""Intra-option Q-learning (Sutton, Precup & Singh 1999, Section 6, Theorem 3).

Every primitive transition ``(s, a, r, s')`` updates every Markov option ``o`` whose
policy would have taken ``a`` in ``s``::

    U(s', o) = (1 - beta_o(s')) Q(s', o) + beta_o(s') max_{o' in O_s'} Q(s', o')
    Q(s, o) += alpha [r + gamma U(s', o) - Q(s, o)]

The behaviour that generated the transitions is arbitrary (e.g. a random policy over
primitive actions).  Stochastic option policies are handled with the importance ratio
``pi_o(a|s) / b(a|s)`` when the behaviour probability is supplied.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ldlf.rl.options.models import markov_option_arrays
from ldlf.rl.options.option import Option
from ldlf.rl.tabular.mdp import TabularMDP
from ldlf.rl.tabular.schedules import VisitStepSize

__all__ = ["IntraOptionQLearning", "consistent_options"]


def consistent_options(
    pi: np.ndarray, state: int, action: int, behaviour_probability: float | None
) -> tuple[np.ndarray, np.ndarray]:
    """Options to update for a transition and their importance weights.

    Args:
        pi: Option policies ``pi[o, s, a]``.
        state: The state ``s``.
        action: The action taken.
        behaviour_probability: ``b(a|s)``, or ``None`` to update only the options whose
            policy takes ``a`` with probability one (deterministic consistency).

    Returns:
        ``(option_indices, weights)``.
    """
    probs = pi[:, state, action]
    if behaviour_probability is None:
        idx = np.flatnonzero(probs >= 1.0 - 1e-12)
        return idx, np.ones(idx.size)
    if not 0.0 < behaviour_probability <= 1.0:
        raise ValueError(
            f"expected a behaviour probability in (0, 1], actually: {behaviour_probability}"
        )
    idx = np.flatnonzero(probs > 0.0)
    return idx, probs[idx] / behaviour_probability


class IntraOptionQLearning:
    """Learns ``Q(s, o)`` for all Markov options from primitive transitions.

    Args:
        mdp: Supplies the state/action counts and terminal mask (its dynamics are unused).
        options: Markov options.
        gamma: Discount factor.
        step_size: Constant step size, or ``None`` for ``1 / n(s, o)^exponent``.
        exponent: Exponent of the visit-count schedule.
        initial_value: Initial ``Q`` entries.
    """

    def __init__(
        self,
        mdp: TabularMDP,
        options: Sequence[Option],
        *,
        gamma: float | None = None,
        step_size: float | None = None,
        exponent: float = 0.8,
        initial_value: float = 0.0,
    ) -> None:
        self.pi, self.beta, self.available = markov_option_arrays(mdp, options)
        self.gamma = mdp.gamma if gamma is None else float(gamma)
        if not 0.0 <= self.gamma <= 1.0:
            raise ValueError(f"expected gamma in [0, 1], actually: {self.gamma}")
        self.q = np.full((mdp.num_states, len(options)), float(initial_value))
        self._alpha = VisitStepSize(self.q.shape, step_size, exponent)

    def u_values(self, next_state: int) -> np.ndarray:
        """``U(s', o)`` for every option: continue with ``o`` or re-choose greedily."""
        allowed = self.available[next_state]
        best = float(self.q[next_state, allowed].max()) if allowed.any() else 0.0
        beta = self.beta[:, next_state]
        return (1.0 - beta) * self.q[next_state] + beta * best

    def update(
        self,
        state: int,
        action: int,
        reward: float,
        next_state: int,
        terminated: bool,
        behaviour_probability: float | None = None,
    ) -> np.ndarray:
        """Updates all options consistent with one primitive transition.

        Args:
            state: ``s``.
            action: ``a``.
            reward: ``r``.
            next_state: ``s'``.
            terminated: Whether ``s'`` is terminal (no bootstrap).
            behaviour_probability: ``b(a|s)`` for importance weighting (see
                :func:`consistent_options`).

        Returns:
            Indices of the updated options.
        """
        idx, weights = consistent_options(self.pi, state, action, behaviour_probability)
        if idx.size == 0:
            return idx
        target = reward
        if not terminated:
            target = reward + self.gamma * self.u_values(next_state)[idx]
        alpha = self._alpha((np.full(idx.size, state), idx))
        self.q[state, idx] += np.minimum(alpha * weights, 1.0) * (target - self.q[state, idx])
        return idx
