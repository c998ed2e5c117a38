"""Exact evaluation of policies over Markov options on tabular MDPs.

Two equivalent views are provided:

* SMDP view: ``V = sum_o mu(o|s) [R^o + P^o V]`` with the option models.
* Augmented-chain view over (state, running option) pairs, which also handles options
  whose continuation depends on more than ``beta`` (interruption, option-critic)::

      Z(s, o) = sum_a pi_o(a|s) [R(s, a) + gamma sum_s' P(s'|s, a) W(s', o)]
      W(s', o) = c(s', o) Z(s', o) + (1 - c(s', o)) sum_o' mu(o'|s') Z(s', o')

  where ``c(s', o)`` is the probability that ``o`` keeps running on entering ``s'``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ldlf.rl.options.models import OptionModels, exact_option_models
from ldlf.rl.options.option import Option
from ldlf.rl.tabular.mdp import TabularMDP

__all__ = [
    "PairValues",
    "check_option_policy",
    "evaluate_with_models",
    "evaluate_pair_chain",
    "evaluate_call_and_return",
]


@dataclass(frozen=True, eq=False)
class PairValues:
    """Values of a policy over options in the augmented chain.

    Attributes:
        z: ``Z[s, o]``, value of being in ``s`` with ``o`` running (before acting).
        values: ``V[s] = sum_o mu(o|s) Z[s, o]``.
        q_u: ``Q_U[s, o, a]``, value of taking ``a`` in ``s`` while running ``o``.
        w: ``W[s', o]``, value of arriving in ``s'`` with ``o`` running (the "U" of
            option-critic); zero at terminal states.
    """

    z: np.ndarray
    values: np.ndarray
    q_u: np.ndarray
    w: np.ndarray


def check_option_policy(mu: np.ndarray, available: np.ndarray, terminal: np.ndarray) -> np.ndarray:
    """Validates a policy over options ``mu[s, o]``.

    Args:
        mu: Probabilities of starting each option in each state.
        available: Initiation mask ``[S, O]``.
        terminal: Terminal mask (rows of terminal states are not checked).

    Returns:
        ``mu`` as a float array.

    Raises:
        ValueError: If shapes differ, mass lies on unavailable options or rows do not sum to 1.
    """
    mu = np.asarray(mu, dtype=float)
    if mu.shape != available.shape:
        raise ValueError(f"expected mu of shape {available.shape}, actually: {mu.shape}")
    live = ~np.asarray(terminal, dtype=bool)
    if np.any(mu < 0):
        raise ValueError(f"expected non-negative mu, actually: minimum {mu.min():.3g}")
    if np.any((mu > 0) & ~available):
        s, o = np.argwhere((mu > 0) & ~available)[0]
        raise ValueError(
            f"expected mu to choose only available options, actually: option {o} in state {s}"
        )
    sums = mu[live].sum(axis=1)
    if not np.allclose(sums, 1.0):
        raise ValueError(
            f"expected mu rows summing to 1 in non-terminal states, actually: sums {sums.min():.3g}"
            f"..{sums.max():.3g}"
        )
    return mu


def evaluate_with_models(models: OptionModels, mu: np.ndarray) -> np.ndarray:
    """Exact value of a Markov policy over options (call-and-return) from option models.

    Args:
        models: Option models.
        mu: Policy over options ``[S, O]``.

    Returns:
        ``V^mu[s]``.
    """
    mu = check_option_policy(mu, models.available, models.terminal)
    live = ~models.terminal
    mu = mu * live[:, None]
    r = np.einsum("so,os->s", mu, models.reward)
    p = np.einsum("so,osx->sx", mu, models.transition) * live[None, :]
    return np.linalg.solve(np.eye(models.num_states) - p, r) * live


def evaluate_call_and_return(
    mdp: TabularMDP, options: Sequence[Option], mu: np.ndarray
) -> np.ndarray:
    """Exact value of ``mu`` over the given Markov options (see :func:`evaluate_with_models`)."""
    return evaluate_with_models(exact_option_models(mdp, options), mu)


def evaluate_pair_chain(
    mdp: TabularMDP, pi: np.ndarray, continuation: np.ndarray, mu: np.ndarray
) -> PairValues:
    """Solves the augmented (state, option) chain exactly.

    Args:
        mdp: The MDP.
        pi: Intra-option policies ``pi[o, s, a]``.
        continuation: ``c[o, s']``, probability that ``o`` keeps running on entering ``s'``.
        mu: Policy over options ``[S, O]`` used whenever an option stops.

    Returns:
        The :class:`PairValues`.
    """
    pi = np.asarray(pi, dtype=float)
    c = np.asarray(continuation, dtype=float)
    num_options, num_states, num_actions = pi.shape
    if (num_states, num_actions) != (mdp.num_states, mdp.num_actions):
        raise ValueError(
            f"expected pi of shape (O, {mdp.num_states}, {mdp.num_actions}), actually: {pi.shape}"
        )
    if c.shape != (num_options, num_states):
        raise ValueError(
            f"expected continuation of shape {(num_options, num_states)}, actually: {c.shape}"
        )
    mu = np.asarray(mu, dtype=float)
    if mu.shape != (num_states, num_options):
        raise ValueError(f"expected mu of shape {(num_states, num_options)}, actually: {mu.shape}")
    live = mdp.continuation
    # G[s', o, o']: distribution of the option running after entering s' with o.
    g = (1.0 - c.T)[:, :, None] * mu[:, None, :]
    g[:, np.arange(num_options), np.arange(num_options)] += c.T
    p_so = np.einsum("osa,sat->sot", pi, mdp.transitions) * live[None, None, :]
    k = np.einsum("sot,tou->sotu", p_so, g).reshape(num_states * num_options, -1)
    r = np.einsum("osa,sa->so", pi, mdp.rewards).reshape(-1)
    z = np.linalg.solve(np.eye(num_states * num_options) - mdp.gamma * k, r)
    z = z.reshape(num_states, num_options)
    w = (np.einsum("tou,tu->to", g, z)) * live[:, None]
    q_u = mdp.rewards[:, None, :] + mdp.gamma * np.einsum("sat,to->soa", mdp.transitions, w)
    values = (mu * z).sum(axis=1) * live
    return PairValues(z, values, q_u, w)
