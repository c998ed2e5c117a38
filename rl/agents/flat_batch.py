"""A rollout's transitions as one flat batch: the steps of every sub-environment in a row.

A2C and PPO learn from the valid steps of a :class:`~ldlf.rl.agents.rollout.Rollout`
(``[T, N, ...]`` tensors, a NEXT_STEP autoreset call is not a transition) with their
advantages and returns; :func:`flatten_rollout` is that one reshaping.
"""

from __future__ import annotations

from typing import NamedTuple

import torch

from ldlf.rl.agents.rollout import Rollout

__all__ = ["FlatBatch", "flatten_rollout"]


class FlatBatch(NamedTuple):
    """The valid transitions of a rollout, every tensor ``[B, ...]`` (``B <= T * N``).

    Attributes:
        obs: observations acted on, ``[B, obs_dim]``.
        automata: their automaton states, ``[B, m]``.
        actions: the actions taken.
        log_probs: their log-probabilities at collection.
        values: ``V(s)`` at collection.
        advantages: the advantage estimates.
        returns: the value targets.
    """

    obs: torch.Tensor
    automata: torch.Tensor
    actions: torch.Tensor
    log_probs: torch.Tensor
    values: torch.Tensor
    advantages: torch.Tensor
    returns: torch.Tensor


def flatten_rollout(rollout: Rollout, advantages: torch.Tensor, returns: torch.Tensor) -> FlatBatch:
    """The valid steps of ``rollout`` (and their ``[T, N]`` advantages and returns), flat.

    Example:
        >>> from ldlf.rl.agents.rollout import Rollout
        >>> z = torch.zeros(2, 3)
        >>> rollout = Rollout(
        ...     torch.zeros(2, 3, 4), torch.zeros(2, 3, 1, dtype=torch.long), *[z] * 7,
        ...     torch.tensor([[True, False, True]] * 2), torch.zeros(2, 3, 4),
        ...     torch.zeros(2, 3, 1, dtype=torch.long), z, None,
        ... )
        >>> batch = flatten_rollout(rollout, z, z)
        >>> tuple(batch.obs.shape), tuple(batch.returns.shape)
        ((4, 4), (4,))
    """
    valid = rollout.valid.reshape(-1)

    def flat(t: torch.Tensor) -> torch.Tensor:
        return t.reshape(-1, *t.shape[2:])[valid]

    return FlatBatch(
        flat(rollout.obs),
        flat(rollout.automata),
        flat(rollout.actions),
        flat(rollout.log_probs),
        flat(rollout.values),
        flat(advantages),
        flat(returns),
    )
