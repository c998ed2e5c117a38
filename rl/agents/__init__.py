"""Agents over the product MDP: the multi-head networks, A2C, PPO, DQN and tabular learners.

The seed paper's two architectures (one expert network per automaton state, or shared
layers with one output head per automaton state) and a flat baseline
(:mod:`~ldlf.rl.agents.networks`, over an observation encoder chosen from the space,
:mod:`~ldlf.rl.agents.encoders`), trained by A2C or PPO on a vector of
:class:`~ldlf.rl.wrapper.TemporalGoalWrapper` environments, or by DQN.

Example:
    >>> from ldlf.rl.agents import make_network
    >>> make_network("separate", obs_dim=4, num_actions=5, nvec=[4], seed=0).num_heads
    4
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ldlf.lazy import lazy_attributes

if TYPE_CHECKING:
    from ldlf.rl.agents.a2c import A2C, A2CConfig
    from ldlf.rl.agents.counterfactual_critic import CounterfactualBatch, CounterfactualCritic
    from ldlf.rl.agents.encoders import ENCODINGS, Encoder, make_encoder
    from ldlf.rl.agents.heads import HeadIndexer, HeadLinear, Tower, layer_init
    from ldlf.rl.agents.networks import (
        HEAD_KINDS,
        NETWORK_KINDS,
        ActorCritic,
        ProductNetwork,
        QNetwork,
        build_network,
        make_network,
        network_for_spaces,
        product_spaces,
        split_product,
    )
    from ldlf.rl.agents.ppo import PPO, PPOConfig, ppo_loss
    from ldlf.rl.agents.records import EpisodeRecord, UpdateStats
    from ldlf.rl.agents.rollout import Callback, Potential, Rollout, RolloutAgent, compute_gae
    from ldlf.rl.agents.shaping import SHAPING_KINDS, AutomatonPotential, acceptance_distances

# Imported on first use: the configs (``ldlf.rl.agents.config``) are read by the command
# line's parser, which must not pay for torch.
_LAZY: dict[str, str] = {
    "A2C": "ldlf.rl.agents.a2c",
    "A2CConfig": "ldlf.rl.agents.a2c",
    "CounterfactualBatch": "ldlf.rl.agents.counterfactual_critic",
    "CounterfactualCritic": "ldlf.rl.agents.counterfactual_critic",
    "ENCODINGS": "ldlf.rl.agents.encoders",
    "Encoder": "ldlf.rl.agents.encoders",
    "make_encoder": "ldlf.rl.agents.encoders",
    "HeadIndexer": "ldlf.rl.agents.heads",
    "HeadLinear": "ldlf.rl.agents.heads",
    "Tower": "ldlf.rl.agents.heads",
    "layer_init": "ldlf.rl.agents.heads",
    "HEAD_KINDS": "ldlf.rl.agents.networks",
    "NETWORK_KINDS": "ldlf.rl.agents.networks",
    "ActorCritic": "ldlf.rl.agents.networks",
    "ProductNetwork": "ldlf.rl.agents.networks",
    "QNetwork": "ldlf.rl.agents.networks",
    "build_network": "ldlf.rl.agents.networks",
    "make_network": "ldlf.rl.agents.networks",
    "network_for_spaces": "ldlf.rl.agents.networks",
    "product_spaces": "ldlf.rl.agents.networks",
    "split_product": "ldlf.rl.agents.networks",
    "PPO": "ldlf.rl.agents.ppo",
    "PPOConfig": "ldlf.rl.agents.ppo",
    "ppo_loss": "ldlf.rl.agents.ppo",
    "EpisodeRecord": "ldlf.rl.agents.records",
    "UpdateStats": "ldlf.rl.agents.records",
    "Callback": "ldlf.rl.agents.rollout",
    "Potential": "ldlf.rl.agents.rollout",
    "Rollout": "ldlf.rl.agents.rollout",
    "RolloutAgent": "ldlf.rl.agents.rollout",
    "compute_gae": "ldlf.rl.agents.rollout",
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
    "split_product",
    "network_for_spaces",
    "build_network",
    "make_network",
    "ProductNetwork",
    "ActorCritic",
    "QNetwork",
    "NETWORK_KINDS",
    "HEAD_KINDS",
    "ENCODINGS",
    "Encoder",
    "make_encoder",
    "HeadIndexer",
    "HeadLinear",
    "Tower",
    "layer_init",
    "AutomatonPotential",
    "acceptance_distances",
    "SHAPING_KINDS",
]

__getattr__ = lazy_attributes(__name__, _LAZY)
