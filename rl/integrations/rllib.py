"""Ray RLlib as a client of the product MDP, with the multi-head actor-critic as an RLModule.

The product MDP is registered as an RLlib env, the actor-critic becomes an RLlib
``RLModule``, and :func:`ppo_config` trains it with RLlib PPO and several env runners.

Needs the ``ray`` extra (``pip install ".[ray]"``); nothing else in ``ldlf`` imports this
module.  The same configuration trains on one machine or on a Ray cluster: RLlib places its
env runners wherever ``ray.init(address=...)`` connects (see ``examples/rllib/``).

* :func:`make_product_env` builds ``TemporalGoalWrapper(SapientinoCase(...))`` from an RLlib
  ``env_config``; :func:`register_product_env` registers it under :data:`ENV_NAME`.
* :class:`MultiHeadRLModule` wraps :func:`ldlf.rl.agents.networks.network_for_spaces`: the
  automaton state in the observation selects the actor and critic heads inside the module,
  exactly as in ``ldlf train`` (``model_config``: ``network``, ``hidden``, ``seed``).
* :func:`ppo_config` puts them together.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import torch
from ray.rllib.algorithms.ppo import PPOConfig
from ray.rllib.core.columns import Columns
from ray.rllib.core.rl_module.apis.value_function_api import ValueFunctionAPI
from ray.rllib.core.rl_module.rl_module import RLModuleSpec
from ray.rllib.core.rl_module.torch import TorchRLModule
from ray.tune.registry import register_env

from ldlf.rl.agents.networks import NETWORK_KINDS, ActorCritic, network_for_spaces
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
from ldlf.rl.wrapper import TemporalGoalWrapper

__all__ = [
    "ENV_NAME",
    "MultiHeadRLModule",
    "make_product_env",
    "register_product_env",
    "ppo_config",
]

#: the name under which :func:`register_product_env` registers the product env with RLlib
ENV_NAME = "ldlf/SapientinoProduct"


def make_product_env(env_config: dict[str, Any] | None = None) -> TemporalGoalWrapper:
    """The product MDP of SapientinoCase and its colour-order goal (or given goals).

    Args:
        env_config: RLlib's env config (a dict, also RLlib's ``EnvContext``) with optional
            keys ``map_file`` (default: the built-in two-colour map), ``max_episode_steps``
            (400), ``goals`` (a spec-file path or ``(formula, reward)`` pairs; default the
            map's colour order at reward 1).
    """
    config = dict(env_config or {})
    unknown = set(config) - {"map_file", "max_episode_steps", "goals"}
    if unknown:
        raise ValueError(
            f"expected env_config keys map_file, max_episode_steps, goals, "
            f"actually also: {sorted(unknown)}"
        )
    base = SapientinoCase(
        config.get("map_file"), max_episode_steps=config.get("max_episode_steps", 400)
    )
    goals = config.get("goals") or [(base.goal_formula, 1.0)]
    return TemporalGoalWrapper(base, goals, SapientinoLabeler(), goal_info=False)


def register_product_env(name: str = ENV_NAME) -> str:
    """Register :func:`make_product_env` with RLlib (Ray Tune's registry) under ``name``."""
    register_env(name, make_product_env)
    return name


class MultiHeadRLModule(TorchRLModule, ValueFunctionAPI):
    """The project's actor-critic (``separate``, ``shared`` or ``flat``) as an RLlib module.

    The observation must be the product observation ``{"obs": Box, "automata":
    MultiDiscrete}``; the heads are chosen per sample from ``automata`` inside
    :meth:`_forward`, so RLlib sees an ordinary discrete-action policy with a value function.

    ``model_config`` keys: ``network`` (default ``"shared"``), ``hidden`` (``(64, 64)``),
    ``seed`` (weight initialisation; None uses torch's global generator).
    """

    def setup(self) -> None:
        """Build the network from the spaces and ``model_config``."""
        space = self.observation_space
        box = space.get("obs") if isinstance(space, gym.spaces.Dict) else None
        states = space.get("automata") if isinstance(space, gym.spaces.Dict) else None
        if not (isinstance(box, gym.spaces.Box) and isinstance(states, gym.spaces.MultiDiscrete)):
            raise ValueError(
                "expected the product observation space Dict(obs=Box, automata=MultiDiscrete), "
                f"actually: {space}"
            )
        if not isinstance(self.action_space, gym.spaces.Discrete):
            raise ValueError(f"expected a Discrete action space, actually: {self.action_space}")
        config = dict(self.model_config or {})
        kind = config.get("network", "shared")
        if kind not in NETWORK_KINDS:
            raise ValueError(f"expected network in {NETWORK_KINDS}, actually: {kind!r}")
        self.net: ActorCritic = network_for_spaces(
            kind,
            space,
            self.action_space,
            hidden=tuple(config.get("hidden", (64, 64))),
            encoding=config.get("encoding", "auto"),
            seed=config.get("seed"),
        )

    def _heads(self, batch: dict[str, Any]) -> tuple[torch.Tensor, torch.Tensor]:
        obs = batch[Columns.OBS]
        return self.net(obs["obs"], obs["automata"].long())

    def _forward(self, batch: dict[str, Any], **kwargs: Any) -> dict[str, Any]:
        logits, _ = self._heads(batch)
        return {Columns.ACTION_DIST_INPUTS: logits}

    def _forward_train(self, batch: dict[str, Any], **kwargs: Any) -> dict[str, Any]:
        logits, value = self._heads(batch)
        # the values ride along as "embeddings": compute_values then needs no second pass
        return {Columns.ACTION_DIST_INPUTS: logits, Columns.EMBEDDINGS: value}

    def compute_values(self, batch: dict[str, Any], embeddings: Any = None) -> torch.Tensor:
        """State values ``[B]`` (from :meth:`_forward_train`'s pass when given)."""
        if embeddings is not None:
            return embeddings
        return self._heads(batch)[1]


def ppo_config(
    *,
    num_env_runners: int = 2,
    num_envs_per_env_runner: int = 8,
    network: str = "shared",
    seed: int = 0,
    env_config: dict[str, Any] | None = None,
    train_batch_size: int = 4096,
    minibatch_size: int = 512,
    num_epochs: int = 4,
    lr: float = 3e-4,
    hidden: tuple[int, ...] = (64, 64),
) -> PPOConfig:
    """RLlib PPO on the product env with :class:`MultiHeadRLModule`.

    Args:
        num_env_runners: remote sampling workers (0: sample in the driver).
        num_envs_per_env_runner: environments stepped by each runner (gymnasium vector).
        network: ``separate``, ``shared`` or ``flat``.
        seed: seeds RLlib (env runners, sampling) and the weight initialisation.
        env_config: see :func:`make_product_env`.
        train_batch_size: env steps per PPO iteration (per learner).
        minibatch_size: SGD minibatch size.
        num_epochs: passes over each iteration's batch.
        lr: Adam learning rate.
        hidden: hidden layer sizes of the network.
    """
    if network not in NETWORK_KINDS:
        raise ValueError(f"expected network in {NETWORK_KINDS}, actually: {network!r}")
    config = dict(env_config or {})
    if isinstance(config.get("map_file"), Path):
        config["map_file"] = str(config["map_file"])
    register_product_env()
    return (
        PPOConfig()
        .environment(ENV_NAME, env_config=config)
        .env_runners(
            num_env_runners=num_env_runners,
            num_envs_per_env_runner=num_envs_per_env_runner,
            num_cpus_per_env_runner=1,
        )
        .training(
            train_batch_size_per_learner=train_batch_size,
            minibatch_size=minibatch_size,
            num_epochs=num_epochs,
            lr=lr,
        )
        .rl_module(
            rl_module_spec=RLModuleSpec(
                module_class=MultiHeadRLModule,
                model_config={"network": network, "hidden": list(hidden), "seed": seed},
            )
        )
        .debugging(seed=seed)
    )
