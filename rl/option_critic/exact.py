"""Exact option-critic quantities on a tabular MDP and the two gradient theorems.

For softmax intra-option policies ``pi(a|s, o) ∝ exp(theta[s, o, a] / T)``, sigmoid
terminations ``beta(s, o) = sigmoid(nu[s, o])`` and a fixed policy over options
``mu(o|s)`` this module computes ``Q_Omega``, ``Q_U``, ``U`` exactly (linear solves on the
augmented chain) and the analytic gradients of Bacon, Harb & Precup (2017):

* Theorem 1 (intra-option policy gradient)::

      dQ_Omega(s0, o0)/dtheta = sum_{s,o} mu_Omega(s, o | s0, o0)
                                sum_a dpi(a|s, o)/dtheta Q_U(s, o, a)

  with ``mu_Omega`` the discounted occupancy of (state, option) pairs;

* Theorem 2 (termination gradient)::

      dU(s1, o0)/dnu = - sum_{s',o} mu_Omega(s', o | s1, o0) dbeta(s', o)/dnu A_Omega(s', o)

  with ``A_Omega = Q_Omega - V_Omega`` and the occupancy of arrival pairs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ldlf.rl.option_critic.tabular import sigmoid, softmax
from ldlf.rl.options.policy_values import evaluate_pair_chain
from ldlf.rl.tabular.mdp import TabularMDP

__all__ = [
    "ExactOptionCritic",
    "exact_option_critic",
    "intra_option_policy_gradient",
    "termination_gradient",
]


@dataclass(frozen=True, eq=False)
class ExactOptionCritic:
    """Exact values of a parametrised option-critic policy.

    Attributes:
        q_omega: ``Q_Omega[s, o]``.
        q_u: ``Q_U[s, o, a]``.
        u: ``U[s', o]`` (value of arriving in ``s'`` with ``o`` running).
        v: ``V_Omega[s] = sum_o mu(o|s) Q_Omega(s, o)``.
        pi: ``pi[o, s, a]``.
        beta: ``beta[o, s]``.
    """

    q_omega: np.ndarray
    q_u: np.ndarray
    u: np.ndarray
    v: np.ndarray
    pi: np.ndarray
    beta: np.ndarray


def _check_params(mdp: TabularMDP, theta: np.ndarray, nu: np.ndarray, mu: np.ndarray) -> None:
    n, a = mdp.num_states, mdp.num_actions
    if theta.ndim != 3 or theta.shape[0] != n or theta.shape[2] != a:
        raise ValueError(f"expected theta of shape ({n}, O, {a}), actually: {theta.shape}")
    o = theta.shape[1]
    if nu.shape != (n, o):
        raise ValueError(f"expected nu of shape {(n, o)}, actually: {nu.shape}")
    if mu.shape != (n, o):
        raise ValueError(f"expected mu of shape {(n, o)}, actually: {mu.shape}")


def exact_option_critic(
    mdp: TabularMDP, theta: np.ndarray, nu: np.ndarray, mu: np.ndarray, temperature: float = 1.0
) -> ExactOptionCritic:
    """Solves for the option-critic value functions.

    Args:
        mdp: The MDP.
        theta: Policy logits ``[S, O, A]``.
        nu: Termination logits ``[S, O]``.
        mu: Policy over options ``[S, O]``.
        temperature: Softmax temperature.

    Returns:
        The :class:`ExactOptionCritic`.
    """
    theta, nu, mu = (np.asarray(x, dtype=float) for x in (theta, nu, mu))
    _check_params(mdp, theta, nu, mu)
    pi = softmax(theta, temperature).transpose(1, 0, 2)
    beta = np.asarray(sigmoid(nu)).T
    chain = evaluate_pair_chain(mdp, pi, 1.0 - beta, mu)
    return ExactOptionCritic(chain.z, chain.q_u, chain.w, chain.values, pi, beta)


def _switch_kernel(beta: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """``G[s', o, o']``: option running after the termination decision in ``s'``."""
    num_options = beta.shape[0]
    g = beta.T[:, :, None] * mu[:, None, :]
    g[:, np.arange(num_options), np.arange(num_options)] += 1.0 - beta.T
    return g


def _occupancy(k: np.ndarray, gamma: float, start: tuple[int, int]) -> np.ndarray:
    """Discounted occupancy ``[S, O]`` of the (state, option) chain ``k[s, o, s', o']``."""
    n, o = k.shape[:2]
    return np.linalg.solve(
        (np.eye(n * o) - gamma * k.reshape(n * o, n * o)).T, np.eye(n * o)[start[0] * o + start[1]]
    ).reshape(n, o)


def intra_option_policy_gradient(
    mdp: TabularMDP,
    theta: np.ndarray,
    nu: np.ndarray,
    mu: np.ndarray,
    start: tuple[int, int],
    temperature: float = 1.0,
) -> np.ndarray:
    """Analytic ``dQ_Omega(s0, o0) / dtheta`` (Theorem 1).

    Args:
        mdp: The MDP.
        theta: Policy logits ``[S, O, A]``.
        nu: Termination logits ``[S, O]``.
        mu: Policy over options ``[S, O]``.
        start: ``(s0, o0)``.
        temperature: Softmax temperature.

    Returns:
        Gradient with the shape of ``theta``.
    """
    ex = exact_option_critic(mdp, theta, nu, mu, temperature)
    n, o = ex.q_omega.shape
    # Pair chain (s, o) -> (s', o'): act with pi_o, move, then the termination decision.
    p_so = np.einsum("osa,sat->sot", ex.pi, mdp.transitions) * mdp.continuation[None, None, :]
    k = np.einsum("sot,tou->sotu", p_so, _switch_kernel(ex.beta, np.asarray(mu, float)))
    occupancy = _occupancy(k, mdp.gamma, start)
    pi_so = ex.pi.transpose(1, 0, 2)
    advantage = ex.q_u - ex.q_omega[:, :, None]
    return occupancy[:, :, None] * pi_so * advantage / temperature


def termination_gradient(
    mdp: TabularMDP,
    theta: np.ndarray,
    nu: np.ndarray,
    mu: np.ndarray,
    start: tuple[int, int],
    temperature: float = 1.0,
) -> np.ndarray:
    """Analytic ``dU(s1, o0) / dnu`` (Theorem 2).

    Args:
        mdp: The MDP.
        theta: Policy logits ``[S, O, A]``.
        nu: Termination logits ``[S, O]``.
        mu: Policy over options ``[S, O]``.
        start: ``(s1, o0)``: arrival state (non-terminal) and the option running.
        temperature: Softmax temperature.

    Returns:
        Gradient with the shape of ``nu``.
    """
    ex = exact_option_critic(mdp, theta, nu, mu, temperature)
    n, o = ex.q_omega.shape
    # Arrival-pair chain (s', o) -> termination decision -> act -> (s'', o').
    g = _switch_kernel(ex.beta, np.asarray(mu, float))
    p_so = np.einsum("osa,sat->sot", ex.pi, mdp.transitions) * mdp.continuation[None, None, :]
    k = np.einsum("sou,sut->sout", g, p_so).transpose(0, 1, 3, 2)
    occupancy = _occupancy(k, mdp.gamma, start)
    beta = ex.beta.T
    advantage = ex.q_omega - ex.v[:, None]
    return -occupancy * beta * (1.0 - beta) * advantage
