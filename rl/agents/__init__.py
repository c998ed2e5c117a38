"""Agents over the product MDP: multi-head actor-critic networks, A2C and PPO.

The seed paper's two architectures (one expert network per automaton state, or shared
layers with one output head per automaton state) and a flat baseline, trained by A2C or PPO on a
vector of :class:`~ldlf.rl.wrapper.TemporalGoalWrapper` environments.

Example:
    >>> from ldlf.rl.agents import make_network
    >>> make_network("separate", obs_dim=4, num_actions=5, nvec=[4], seed=0).num_heads
    4
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ldlf.rl.agents.a2c import A2C, A2CConfig
    from ldlf.rl.agents.counterfactual_critic import CounterfactualBatch, CounterfactualCritic
    from ldlf.rl.agents.networks import (
        NETWORK_KINDS,
        ActorCritic,
        FlatActorCritic,
        HeadIndexer,
        HeadLinear,
        SeparateExperts,
        SharedTrunk,
        layer_init,
        make_network,
    )
    from ldlf.rl.agents.ppo import PPO, PPOConfig, ppo_loss
    from ldlf.rl.agents.rollout import (
        Callback,
        EpisodeRecord,
        Potential,
        Rollout,
        RolloutAgent,
        UpdateStats,
        compute_gae,
        network_for_spaces,
        product_spaces,
    )
    from ldlf.rl.agents.shaping import SHAPING_KINDS, AutomatonPotential, acceptance_distances

# Imported on first use: the configs (``ldlf.rl.agents.config``) are read by the command
# line's parser, which must not pay for torch.
_LAZY: dict[str, str] = {
    "A2C": "ldlf.rl.agents.a2c",
    "A2CConfig": "ldlf.rl.agents.a2c",
    "CounterfactualBatch": "ldlf.rl.agents.counterfactual_critic",
    "CounterfactualCritic": "ldlf.rl.agents.counterfactual_critic",
    "NETWORK_KINDS": "ldlf.rl.agents.networks",
    "ActorCritic": "ldlf.rl.agents.networks",
    "FlatActorCritic": "ldlf.rl.agents.networks",
    "HeadIndexer": "ldlf.rl.agents.networks",
    "HeadLinear": "ldlf.rl.agents.networks",
    "SeparateExperts": "ldlf.rl.agents.networks",
    "SharedTrunk": "ldlf.rl.agents.networks",
    "layer_init": "ldlf.rl.agents.networks",
    "make_network": "ldlf.rl.agents.networks",
    "PPO": "ldlf.rl.agents.ppo",
    "PPOConfig": "ldlf.rl.agents.ppo",
    "ppo_loss": "ldlf.rl.agents.ppo",
    "Callback": "ldlf.rl.agents.rollout",
    "EpisodeRecord": "ldlf.rl.agents.rollout",
    "Potential": "ldlf.rl.agents.rollout",
    "Rollout": "ldlf.rl.agents.rollout",
    "RolloutAgent": "ldlf.rl.agents.rollout",
    "UpdateStats": "ldlf.rl.agents.rollout",
    "compute_gae": "ldlf.rl.agents.rollout",
    "network_for_spaces": "ldlf.rl.agents.rollout",
    "product_spaces": "ldlf.rl.agents.rollout",
    "SHAPING_KINDS": "ldlf.rl.agents.shaping",
    "AutomatonPotential": "ldlf.rl.agents.shaping",
    "acceptance_distances": "ldlf.rl.agents.shaping",
}

__all__ = [
    "A2C",
    "A2CConfig",
    "PPO",
    "PPOConfig",
    "ppo_loss",
    "RolloutAgent",
    "Rollout",
    "Potential",
    "CounterfactualCritic",
    "CounterfactualBatch",
    "Callback",
    "EpisodeRecord",
    "UpdateStats",
    "compute_gae",
    "product_spaces",
    "network_for_spaces",
    "NETWORK_KINDS",
    "ActorCritic",
    "FlatActorCritic",
    "HeadIndexer",
    "HeadLinear",
    "SeparateExperts",
    "SharedTrunk",
    "layer_init",
    "make_network",
    "AutomatonPotential",
    "acceptance_distances",
    "SHAPING_KINDS",
]


def __getattr__(name: str) -> Any:
    """Import the agent module that defines ``name`` on first use (torch loads then)."""
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name]), name)
    globals()[name] = value
    return value
