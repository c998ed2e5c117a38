"""Horde (Sutton et al. 2011): many GVFs learned off-policy and in parallel from one stream.

Each demon answers one scalar :class:`~ldlf.rl.gvf.gvf.GVF` with a linear prediction
``v_k(s) = theta_k . phi(s)`` over shared features (one-hot features make it tabular).  The
behaviour policy ``b`` produces a single stream of transitions; demon ``k`` reweights each
one by the importance ratio ``rho_k = pi_k(a|s) / b(a|s)``.  Two updates, vectorised over
the demons:

* ``"td"``: off-policy TD(lambda) with per-decision importance sampling::

      delta = c + gamma(s') theta . phi(s') - theta . phi(s)
      e     = rho (phi(s) + gamma(s) lambda e)
      theta += alpha delta e

* ``"gtd"``: GTD(lambda) (Maei 2011; the algorithm of the Horde paper), stable with
  function approximation off-policy::

      theta += alpha (delta e - gamma(s') (1 - lambda) (w . e) phi(s'))
      w     += alpha_w (delta e - (w . phi(s)) phi(s))

With ``lambda = 0`` GTD is TDC and converges to the off-policy TD fixed point
:func:`td_fixed_point`; in the tabular case both converge to
:func:`~ldlf.rl.gvf.gvf.gvf_values`.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Literal

import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.gvf.gvf import GVF
from ldlf.rl.tabular.mdp import TabularMDP
from ldlf.rl.tabular.sampling import sample_from_cdf

__all__ = ["Horde", "behaviour_stream", "stationary_distribution", "td_fixed_point"]

Algorithm = Literal["td", "gtd"]


class Horde:
    """Demons sharing features, one per scalar GVF component, learned from one stream.

    Args:
        gvfs: The questions (vector cumulants are split into one demon per component).
        features: ``phi[N, D]``; ``np.eye(N)`` for the tabular case.
        algorithm: ``"td"`` or ``"gtd"`` (see the module docstring).
        step_size: ``alpha``, constant.
        secondary_step_size: ``alpha_w`` of GTD's second weights (default ``alpha``).
        trace_decay: ``lambda`` in ``[0, 1]``.

    Example:
        >>> q = GVF(np.ones((2, 1)), np.ones((2, 1, 2)), np.zeros(2))
        >>> horde = Horde([q], np.eye(2), step_size=0.5)
        >>> _ = horde.update(0, 0, 1, 1.0)
        >>> horde.predictions().round(2).tolist()
        [[0.5, 0.0]]
    """

    def __init__(
        self,
        gvfs: Sequence[GVF],
        features: np.ndarray,
        *,
        algorithm: Algorithm = "gtd",
        step_size: float = 0.05,
        secondary_step_size: float | None = None,
        trace_decay: float = 0.0,
    ) -> None:
        if algorithm not in ("td", "gtd"):
            raise ConfigError(f"expected algorithm 'td' or 'gtd', actually: {algorithm!r}")
        demons = [c for g in gvfs for c in g.components()]
        if not demons:
            raise ConfigError("expected at least one GVF, actually: none")
        phi = np.asarray(features, dtype=float)
        n = demons[0].num_states
        if phi.ndim != 2 or phi.shape[0] != n:
            raise ConfigError(f"expected features of shape ({n}, D), actually: {phi.shape}")
        if any(d.policy.shape != demons[0].policy.shape for d in demons):
            raise ConfigError("expected every GVF over the same states and actions")
        if not 0.0 < step_size <= 1.0:
            raise ConfigError(f"expected step_size in (0, 1], actually: {step_size}")
        if not 0.0 <= trace_decay <= 1.0:
            raise ConfigError(f"expected trace_decay in [0, 1], actually: {trace_decay}")
        self.names = [d.name for d in demons]
        self.algorithm: Algorithm = algorithm
        self.features = phi
        self.alpha = float(step_size)
        self.alpha_w = float(step_size if secondary_step_size is None else secondary_step_size)
        self.lam = float(trace_decay)
        self.policy = np.stack([d.policy for d in demons])  # [K, N, A]
        self.cumulant = np.stack([d.cumulant for d in demons])  # [K, N, A, N]
        self.continuation = np.stack([d.continuation for d in demons])  # [K, N]
        k, d = len(demons), phi.shape[1]
        self.theta = np.zeros((k, d))
        self.w = np.zeros((k, d))
        self.trace = np.zeros((k, d))
        self._gamma_now = np.zeros(k)

    @property
    def num_demons(self) -> int:
        """Number of scalar predictions."""
        return int(self.theta.shape[0])

    def start(self) -> None:
        """Clears the eligibility traces (call at the start of each behaviour episode)."""
        self.trace[:] = 0.0
        self._gamma_now[:] = 0.0

    def update(
        self, state: int, action: int, next_state: int, behaviour_probability: float
    ) -> np.ndarray:
        """Learns from one transition of the behaviour stream.

        Args:
            state: The state ``s``.
            action: The behaviour's action ``a``.
            next_state: The next state ``s'``.
            behaviour_probability: ``b(action | state)`` (positive).

        Returns:
            The TD errors ``delta[K]``.
        """
        if not behaviour_probability > 0.0:
            raise ConfigError(
                f"expected a positive behaviour probability, actually: {behaviour_probability}"
            )
        phi, phi2 = self.features[state], self.features[next_state]
        rho = self.policy[:, state, action] / behaviour_probability
        c = self.cumulant[:, state, action, next_state]
        g2 = self.continuation[:, next_state]
        delta = c + g2 * (self.theta @ phi2) - self.theta @ phi
        decay = (self._gamma_now * self.lam)[:, None]
        self.trace = rho[:, None] * (phi[None, :] + decay * self.trace)
        if self.algorithm == "td":
            self.theta += self.alpha * delta[:, None] * self.trace
        else:
            correction = (g2 * (1.0 - self.lam) * (self.w * self.trace).sum(axis=1))[:, None]
            self.theta += self.alpha * (delta[:, None] * self.trace - correction * phi2[None, :])
            self.w += self.alpha_w * (
                delta[:, None] * self.trace - (self.w @ phi)[:, None] * phi[None, :]
            )
        self._gamma_now = g2
        return delta

    def predictions(self) -> np.ndarray:
        """``v[K, N]``: every demon's prediction in every state."""
        return self.theta @ self.features.T


def behaviour_stream(
    mdp: TabularMDP,
    behaviour: np.ndarray,
    steps: int,
    *,
    seed: int,
    start: np.ndarray | None = None,
) -> Iterator[tuple[int, int, int, float, bool]]:
    """Samples one stream of behaviour transitions, restarting after terminal states.

    Args:
        mdp: The MDP to sample.
        behaviour: ``b[N, A]``.
        steps: Number of transitions.
        seed: Seed of the generator.
        start: Start distribution (uniform over non-terminal states by default).

    Yields:
        ``(s, a, s', b(a|s), restarted)``; ``restarted`` is True for the first transition of
        each episode (call :meth:`Horde.start` before it).
    """
    b = np.asarray(behaviour, dtype=float)
    if b.shape != (mdp.num_states, mdp.num_actions):
        raise ConfigError(
            f"expected a behaviour of shape {(mdp.num_states, mdp.num_actions)}, "
            f"actually: {b.shape}"
        )
    rng = np.random.default_rng(seed)
    p0 = mdp.continuation if start is None else np.asarray(start, dtype=float)
    start_cdf = np.cumsum(p0)
    action_cdf = np.cumsum(b, axis=1)
    next_cdf = np.cumsum(mdp.transitions, axis=2)
    state = sample_from_cdf(start_cdf, rng)
    fresh = True
    for _ in range(steps):
        action = sample_from_cdf(action_cdf[state], rng)
        nxt = sample_from_cdf(next_cdf[state, action], rng)
        yield state, action, nxt, float(b[state, action]), fresh
        fresh = bool(mdp.terminal[nxt])
        state = sample_from_cdf(start_cdf, rng) if fresh else nxt


def stationary_distribution(mdp: TabularMDP, behaviour: np.ndarray) -> np.ndarray:
    """Stationary state distribution of an ergodic MDP (no terminal states) under ``behaviour``."""
    if mdp.terminal.any():
        raise ConfigError("expected an MDP without terminal states (a continuing stream)")
    p_b = np.einsum("sa,sat->st", np.asarray(behaviour, dtype=float), mdp.transitions)
    values, vectors = np.linalg.eig(p_b.T)
    d = np.real(vectors[:, np.argmin(np.abs(values - 1.0))])
    return d / d.sum()


def td_fixed_point(
    transitions: np.ndarray, gvf: GVF, features: np.ndarray, weighting: np.ndarray
) -> np.ndarray:
    """The off-policy TD(0) fixed point ``theta*`` of a scalar GVF under state weights ``d``.

    Solves ``Phi^T D (r_pi + P_pi Gamma Phi theta - Phi theta) = 0``, the point to which TDC
    (GTD with ``lambda = 0``) converges when the stream visits states with frequencies ``d``.
    """
    phi = np.asarray(features, dtype=float)
    p = np.asarray(transitions, dtype=float)
    p_pi = np.einsum("sa,sat->st", gvf.policy, p) * gvf.continuation[None, :]
    r = np.einsum("sa,sat,sat->s", gvf.policy, p, gvf.cumulant)
    dmat = np.diag(np.asarray(weighting, dtype=float))
    a = phi.T @ dmat @ (phi - p_pi @ phi)
    return np.linalg.solve(a, phi.T @ dmat @ r)
