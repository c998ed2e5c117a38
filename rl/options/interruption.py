"""Interrupting options (Sutton, Precup & Singh 1999, Theorem 2).

Given a Markov policy ``mu`` over Markov options with values ``Q^mu(s, o)`` and
``V^mu(s)``, the interrupted policy ``mu'`` follows the same options but stops the running
option ``o`` on entering ``s`` whenever ``Q^mu(s, o) < V^mu(s)`` and then picks a new option
with ``mu``.  Theorem 2: ``V^{mu'} >= V^mu`` everywhere.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ldlf.rl.options.models import exact_option_models, markov_option_arrays, option_values
from ldlf.rl.options.option import Option
from ldlf.rl.options.policy_values import (
    check_option_policy,
    evaluate_pair_chain,
    evaluate_with_models,
)
from ldlf.rl.tabular.mdp import TabularMDP

__all__ = ["InterruptionResult", "interruption_mask", "evaluate_interruption"]


@dataclass(frozen=True, eq=False)
class InterruptionResult:
    """Exact values of a policy over options with and without interruption.

    Attributes:
        values: ``V^mu`` (call-and-return).
        interrupted_values: ``V^{mu'}`` (interrupting when ``Q^mu(s, o) < V^mu(s)``).
        q: ``Q^mu[s, o]``.
        interrupt: ``[O, S]`` mask of where a running option is cut short.
    """

    values: np.ndarray
    interrupted_values: np.ndarray
    q: np.ndarray
    interrupt: np.ndarray


def interruption_mask(q: np.ndarray, values: np.ndarray, tolerance: float = 1e-9) -> np.ndarray:
    """Where continuing an option is worse than re-choosing: ``Q(s, o) < V(s) - tolerance``.

    Args:
        q: ``Q[s, o]``.
        values: ``V[s]``.
        tolerance: Margin that keeps round-off from triggering interruptions.

    Returns:
        Boolean mask of shape ``[O, S]``.
    """
    q = np.asarray(q, dtype=float)
    return (q < np.asarray(values, dtype=float)[:, None] - tolerance).T


def evaluate_interruption(
    mdp: TabularMDP,
    options: Sequence[Option],
    mu: np.ndarray,
    *,
    tolerance: float = 1e-9,
) -> InterruptionResult:
    """Evaluates ``mu`` and its interrupted version exactly.

    Args:
        mdp: The MDP.
        options: Markov options.
        mu: Markov policy over options ``[S, O]`` (zero on unavailable options).
        tolerance: Interruption margin (see :func:`interruption_mask`).

    Returns:
        The :class:`InterruptionResult`.
    """
    pi, beta, available = markov_option_arrays(mdp, options)
    mu = check_option_policy(mu, available, mdp.terminal)
    models = exact_option_models(mdp, options)
    values = evaluate_with_models(models, mu)
    q = option_values(models, values)
    interrupt = interruption_mask(q, values, tolerance) & ~mdp.terminal[None, :]
    continuation = (1.0 - beta) * ~interrupt
    chain = evaluate_pair_chain(mdp, pi, continuation, mu * mdp.continuation[:, None])
    return InterruptionResult(values, chain.values, q, interrupt)
