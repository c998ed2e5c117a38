"""Learning option policies for subgoals off-policy (Sutton, Precup & Singh 1999, Section 7).

An option with a fixed termination condition ``beta`` is given a terminal subgoal value
``g(s)``; its policy should maximise the reward collected while it runs plus ``g`` of the
state where it stops.  The subgoal action values satisfy::

    Q_g(s, a) = R(s, a)
                + gamma sum_s' P(s'|s, a) [beta(s') g(s') + (1 - beta(s')) max_a' Q_g(s', a')]

and are learned by Q-learning from any stream of primitive transitions, so that many
subgoal options can be learned at once from the same experience.
"""

from __future__ import annotations

import numpy as np

from ldlf.rl.options.option import Option
from ldlf.rl.tabular.mdp import TabularMDP, iterate_backups
from ldlf.rl.tabular.schedules import VisitStepSize

__all__ = ["SubgoalOptionLearner", "exact_subgoal_values", "subgoal_policy_values"]


def _check_subgoals(
    termination: np.ndarray, subgoal_values: np.ndarray, domain: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    beta = np.atleast_2d(np.asarray(termination, dtype=float))
    g = np.atleast_2d(np.asarray(subgoal_values, dtype=float))
    dom = np.atleast_2d(np.asarray(domain, dtype=bool))
    if not beta.shape == g.shape == dom.shape:
        raise ValueError(
            "expected termination, subgoal_values and domain of equal shape [K, S], actually: "
            f"{beta.shape}, {g.shape}, {dom.shape}"
        )
    if np.any((beta < 0) | (beta > 1)):
        raise ValueError(
            "expected termination probabilities in [0, 1], actually: range "
            f"[{beta.min():.3g}, {beta.max():.3g}]"
        )
    return beta, g, dom


def exact_subgoal_values(
    mdp: TabularMDP,
    termination: np.ndarray,
    subgoal_values: np.ndarray,
    *,
    tolerance: float = 1e-12,
) -> np.ndarray:
    """Optimal subgoal action values by value iteration.

    Args:
        mdp: The MDP.
        termination: ``beta[S]`` of the option.
        subgoal_values: ``g[S]``.
        tolerance: Convergence threshold.

    Returns:
        ``Q_g[S, A]``.
    """
    beta, g, _ = _check_subgoals(termination, subgoal_values, np.ones_like(termination, bool))
    beta, g = beta[0], g[0]
    live = mdp.continuation

    def q_of(v: np.ndarray) -> np.ndarray:
        after = live * (beta * g + (1.0 - beta) * v)
        return mdp.rewards + mdp.gamma * mdp.transitions @ after

    result = iterate_backups(lambda v: q_of(v).max(axis=1), mdp.num_states, tolerance=tolerance)
    return q_of(result.values)


def subgoal_policy_values(
    mdp: TabularMDP,
    policy: np.ndarray,
    termination: np.ndarray,
    subgoal_values: np.ndarray,
) -> np.ndarray:
    """Exact subgoal value ``V_g^pi(s)`` of running ``pi`` until ``beta`` stops it.

    Args:
        mdp: The MDP.
        policy: ``pi[S, A]``.
        termination: ``beta[S]``.
        subgoal_values: ``g[S]``.

    Returns:
        ``V[S]``: expected discounted reward until termination plus discounted ``g`` there.
    """
    beta, g, _ = _check_subgoals(termination, subgoal_values, np.ones_like(termination, bool))
    beta, g = beta[0], g[0]
    pi = np.asarray(policy, dtype=float)
    if pi.shape != (mdp.num_states, mdp.num_actions):
        raise ValueError(
            f"expected a policy of shape {(mdp.num_states, mdp.num_actions)}, actually: {pi.shape}"
        )
    live = mdp.continuation
    p_pi = np.einsum("sa,sat->st", pi, mdp.transitions) * live[None, :]
    r_pi = (pi * mdp.rewards).sum(axis=1) + mdp.gamma * p_pi @ (beta * g)
    a = np.eye(mdp.num_states) - mdp.gamma * p_pi * (1.0 - beta)[None, :]
    return np.linalg.solve(a, r_pi)


class SubgoalOptionLearner:
    """Off-policy Q-learning of several subgoal options from one transition stream.

    Args:
        num_states: Number of states.
        num_actions: Number of primitive actions.
        termination: ``beta[K, S]`` of the ``K`` options being learned.
        subgoal_values: ``g[K, S]``.
        domain: ``[K, S]`` mask of the states where each option's policy is learned (where
            it may be running, e.g. its room).
        gamma: Discount factor.
        step_size: Constant step size, or ``None`` for ``1 / n^exponent`` per ``(k, s, a)``.
        exponent: Exponent of the visit-count schedule.
    """

    def __init__(
        self,
        num_states: int,
        num_actions: int,
        termination: np.ndarray,
        subgoal_values: np.ndarray,
        domain: np.ndarray,
        *,
        gamma: float,
        step_size: float | None = None,
        exponent: float = 0.8,
    ) -> None:
        self.beta, self.g, self.domain = _check_subgoals(termination, subgoal_values, domain)
        if self.beta.shape[1] != num_states:
            raise ValueError(f"expected [K, {num_states}] arrays, actually: {self.beta.shape}")
        self.gamma = float(gamma)
        self.q = np.zeros((self.beta.shape[0], num_states, num_actions))
        self._alpha = VisitStepSize(self.q.shape, step_size, exponent)

    def update(
        self, state: int, action: int, reward: float, next_state: int, terminated: bool
    ) -> np.ndarray:
        """One Q-learning step for every option whose domain contains ``state``.

        Returns:
            Indices of the updated options.
        """
        idx = np.flatnonzero(self.domain[:, state])
        if idx.size == 0:
            return idx
        target = np.full(idx.size, float(reward))
        if not terminated:
            beta = self.beta[idx, next_state]
            after = beta * self.g[idx, next_state] + (1.0 - beta) * self.q[idx, next_state].max(1)
            target += self.gamma * after
        alpha = self._alpha((idx, np.full(idx.size, state), np.full(idx.size, action)))
        self.q[idx, state, action] += alpha * (target - self.q[idx, state, action])
        return idx

    def greedy_policies(self) -> np.ndarray:
        """Greedy policies ``[K, S, A]`` (one-hot, first maximiser)."""
        best = self.q.argmax(axis=2)
        out = np.zeros_like(self.q)
        k, s = np.indices(best.shape)
        out[k, s, best] = 1.0
        return out

    def options(self, initiation: np.ndarray, names: list[str] | None = None) -> list[Option]:
        """The learned options: greedy policies with the given initiation sets.

        Args:
            initiation: ``[K, S]`` boolean initiation masks.
            names: Optional option names.
        """
        init = np.atleast_2d(np.asarray(initiation, dtype=bool))
        if init.shape != self.beta.shape:
            raise ValueError(
                f"expected initiation of shape {self.beta.shape}, actually: {init.shape}"
            )
        policies = self.greedy_policies()
        labels = names or [f"subgoal{k}" for k in range(init.shape[0])]
        return [
            Option(init[k], policies[k], self.beta[k], name=labels[k]) for k in range(init.shape[0])
        ]
