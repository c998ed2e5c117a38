"""General value functions: questions ``(target policy, cumulant, continuation)``.

A general value function (Sutton et al. 2011, "Horde") asks what the discounted sum of a
cumulant ``c`` will be while a target policy ``pi`` is followed, with a state-dependent
continuation ``gamma(s')`` in ``[0, 1]`` in place of the discount::

    v(s) = E_pi[ c(S_t, A_t, S_t+1) + gamma(S_t+1) v(S_t+1) | S_t = s ]

The cumulant may be a vector (one prediction per component).  On a finite MDP the answer
is one linear solve, :func:`gvf_values`.  Several classical quantities are GVFs (seed 000,
"Option models are GVFs"), and the constructors here build them so that the identities can
be checked against :mod:`~ldlf.rl.options.models`:

* the reward model of an option ``o``: policy ``pi_o``, cumulant ``r``, continuation
  ``gamma (1 - beta_o)`` (:func:`option_reward_gvf`);
* its discounted transition model: cumulant ``gamma beta_o(s') e_s'``, same continuation
  (:func:`option_transition_gvf`);
* successor features of a policy: cumulant ``phi(s')``, continuation ``gamma``
  (:func:`successor_feature_gvf`); with ``phi(s') = e_s'`` and continuation ``gamma (1 -
  beta_o)`` they are the option's discounted occupancy, and then ``P^o = gamma Psi^o
  diag(beta_o)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.options.models import markov_option_arrays
from ldlf.rl.options.option import Option
from ldlf.rl.tabular.mdp import TabularMDP

__all__ = [
    "GVF",
    "gvf_values",
    "option_reward_gvf",
    "option_transition_gvf",
    "successor_feature_gvf",
]


@dataclass(frozen=True, eq=False)
class GVF:
    """A question over a finite state space of ``N`` states and ``A`` actions.

    Attributes:
        policy: Target policy ``pi[N, A]`` (rows are probability vectors).
        cumulant: ``c[N, A, N]`` (scalar) or ``c[N, A, N, D]`` (vector cumulant): the signal
            received on the transition ``(s, a, s')``.
        continuation: ``gamma[N]`` in ``[0, 1]``, applied on arrival in ``s'``.
        name: Label.

    Example:
        >>> pi = np.ones((2, 1))
        >>> c = np.ones((2, 1, 2))
        >>> GVF(pi, c, np.array([0.5, 0.5]), name="ones").num_outputs
        1
    """

    policy: np.ndarray
    cumulant: np.ndarray
    continuation: np.ndarray
    name: str = "gvf"

    def __post_init__(self) -> None:
        pi = np.asarray(self.policy, dtype=float)
        c = np.asarray(self.cumulant, dtype=float)
        g = np.asarray(self.continuation, dtype=float)
        if pi.ndim != 2:
            raise ConfigError(f"expected a policy of shape (N, A), actually: {pi.shape}")
        n, a = pi.shape
        if np.any(pi < -1e-12) or not np.allclose(pi.sum(axis=1), 1.0):
            raise ConfigError(f"expected policy rows that are distributions in GVF {self.name!r}")
        if c.shape[:3] != (n, a, n) or c.ndim not in (3, 4):
            raise ConfigError(
                f"expected a cumulant of shape {(n, a, n)} or {(n, a, n)} + (D,), actually: "
                f"{c.shape}"
            )
        if g.shape != (n,) or np.any((g < 0) | (g > 1)):
            raise ConfigError(
                f"expected a continuation of shape {(n,)} with entries in [0, 1], actually: "
                f"shape {g.shape}, range [{g.min(initial=0):.3g}, {g.max(initial=0):.3g}]"
            )
        for name, value in (("policy", pi), ("cumulant", c), ("continuation", g)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def num_states(self) -> int:
        """``N``."""
        return int(self.policy.shape[0])

    @property
    def num_outputs(self) -> int:
        """``D`` for a vector cumulant, 1 for a scalar one."""
        return 1 if self.cumulant.ndim == 3 else int(self.cumulant.shape[3])

    def components(self) -> list[GVF]:
        """One scalar GVF per cumulant component (the same policy and continuation)."""
        if self.cumulant.ndim == 3:
            return [self]
        return [
            GVF(self.policy, self.cumulant[..., d], self.continuation, name=f"{self.name}[{d}]")
            for d in range(self.num_outputs)
        ]


def gvf_values(transitions: np.ndarray, gvf: GVF) -> np.ndarray:
    """The exact answer ``v[N]`` (or ``v[N, D]``) of a GVF on a finite MDP.

    States from which no cumulant can ever be collected get 0 without a solve, so
    continuation 1 is allowed wherever the chain stops (continuation 0) or collects nothing;
    a question whose sum diverges is refused.

    Args:
        transitions: ``P[N, A, N]``.
        gvf: The question.

    Returns:
        The values.

    Raises:
        ConfigError: Mismatched shapes, or an undiscounted sum that does not converge.

    Example:
        >>> p = np.array([[[0.0, 1.0]], [[0.0, 1.0]]])  # 0 -> 1, 1 absorbs
        >>> q = GVF(np.ones((2, 1)), np.array([[[0.0, 1.0]], [[0.0, 0.0]]]), np.zeros(2))
        >>> gvf_values(p, q).tolist()
        [1.0, 0.0]
    """
    p = np.asarray(transitions, dtype=float)
    if p.shape != gvf.cumulant.shape[:3]:
        raise ConfigError(
            f"expected transitions of shape {gvf.cumulant.shape[:3]}, actually: {p.shape}"
        )
    n = gvf.num_states
    p_pi = np.einsum("sa,sat->st", gvf.policy, p)
    reward = np.einsum("sa,sat,sat...->s...", gvf.policy, p, gvf.cumulant)
    m = p_pi * gvf.continuation[None, :]
    # states that can reach a non-zero cumulant through continued transitions
    flat = np.abs(reward).reshape(n, -1).sum(axis=1) > 0
    live = flat.copy()
    reach = m > 0
    while True:
        grown = live | (reach & live[None, :]).any(axis=1)
        if np.array_equal(grown, live):
            break
        live = grown
    out = np.zeros_like(reward)
    idx = np.flatnonzero(live)
    if idx.size:
        a = np.eye(idx.size) - m[np.ix_(idx, idx)]
        try:
            solved = np.linalg.solve(a, reward[idx])
        except np.linalg.LinAlgError as err:
            raise ConfigError(
                f"expected GVF {gvf.name!r} to converge (continuation < 1 on some reachable "
                "state), actually: its sum diverges"
            ) from err
        if not np.all(np.isfinite(solved)) or np.linalg.cond(a) > 1e12:
            raise ConfigError(
                f"expected GVF {gvf.name!r} to converge (continuation < 1 on some reachable "
                "state), actually: its sum diverges"
            )
        out[idx] = solved
    return out


def _option_arrays(mdp: TabularMDP, option: Option) -> tuple[np.ndarray, np.ndarray]:
    pi, beta, _ = markov_option_arrays(mdp, [option])
    return pi[0], beta[0]


def option_reward_gvf(mdp: TabularMDP, option: Option) -> GVF:
    """The reward model of ``option`` as a GVF: cumulant ``r``, continuation ``gamma (1 - beta)``.

    Its answer equals ``exact_option_model(mdp, option)[0]``.
    """
    pi, beta = _option_arrays(mdp, option)
    return GVF(
        pi, mdp.transition_rewards, mdp.gamma * (1.0 - beta), name=f"reward model {option.name}"
    )


def option_transition_gvf(mdp: TabularMDP, option: Option) -> GVF:
    """The discounted transition model of ``option`` as a GVF with a vector cumulant.

    Cumulant ``gamma beta(s') e_s'`` (one component per arrival state), continuation
    ``gamma (1 - beta)``; its answer equals ``exact_option_model(mdp, option)[1]``.
    """
    pi, beta = _option_arrays(mdp, option)
    n, a = mdp.num_states, mdp.num_actions
    cumulant = np.broadcast_to(np.diag(mdp.gamma * beta)[None, None], (n, a, n, n))
    return GVF(pi, cumulant, mdp.gamma * (1.0 - beta), name=f"transition model {option.name}")


def successor_feature_gvf(
    mdp: TabularMDP,
    policy: np.ndarray,
    features: np.ndarray,
    continuation: np.ndarray | None = None,
) -> GVF:
    """Successor features of ``policy``: cumulant ``phi(s')``, continuation ``gamma`` by default.

    Args:
        mdp: The MDP (its ``gamma`` and terminal states give the default continuation).
        policy: ``pi[N, A]``.
        features: ``phi[N, D]``, read on arrival.
        continuation: ``gamma[N]`` instead of ``gamma`` (0 at terminal states).
    """
    phi = np.asarray(features, dtype=float)
    n, a = mdp.num_states, mdp.num_actions
    if phi.ndim != 2 or phi.shape[0] != n:
        raise ConfigError(f"expected features of shape ({n}, D), actually: {phi.shape}")
    cont = mdp.gamma * mdp.continuation if continuation is None else continuation
    cumulant = np.broadcast_to(phi[None, None], (n, a, n, phi.shape[1]))
    return GVF(policy, cumulant, cont, name="successor features")
