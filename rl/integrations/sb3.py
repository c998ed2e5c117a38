"""Stable-Baselines3 with counterfactual experience over automaton states.

:class:`CounterfactualReplayBuffer` plugs into SB3's off-policy algorithms (``DQN``, ``SAC``,
``TD3``) through their ``replay_buffer_class`` / ``replay_buffer_kwargs`` arguments, as SB3's
own ``HerReplayBuffer`` does, over an environment wrapped by
:class:`~ldlf.rl.TemporalGoalWrapper`.  The goal automata do not influence the environment, so
a stored transition ``(s, a, s')`` whose new observation had the letter ``ℓ`` is also a
transition of the product MDP from any joint automaton state ``q`` to ``δ(q, ℓ)``
(counterfactual experience, CRM: Toro Icarte et al., JAIR 2022).  The buffer stores each
transition with the letter its automata read (``info["letter_mask"]``), the base reward
(``info["base_reward"]``) and the base termination (``info["base_terminated"]``); on sampling,
a fraction ``counterfactual_ratio`` of each batch has its ``"automata"`` observation replaced
by a uniformly drawn *acting* joint state (``acting`` of the counterfactual tables)
and its next ``"automata"`` observation, reward and termination recomputed from the DFAs with
the wrapper's rules (the :class:`~ldlf.rl.counterfactual.Counterfactual` tables, filled from the
memo the wrapper steps through).  Ratio 0 samples exactly what SB3's ``DictReplayBuffer``
samples.

Observations stay the wrapper's ``Dict(obs=..., automata=MultiDiscrete)``: use SB3's
``MultiInputPolicy`` (which one-hot encodes the automaton states), or
:class:`MultiHeadDQNPolicy` for DQN (ldlf's multi-head Q-networks,
:func:`~ldlf.rl.agents.networks.build_network` with head kind q: one head per joint automaton
state).  No flattening wrapper: the buffer needs the automaton part of the observation by its key.

Timeouts are SB3's: a step that ended on truncation alone (``info["TimeLimit.truncated"]``) is
not terminal; a relabelled step is terminal when the base environment terminated or the
automata's rule ends the episode in the relabelled state (truncation does not matter then,
as for a real step: termination wins).  ``handle_timeout_termination=False`` is refused (the
relabelled termination needs to know which steps were cut by a time limit).

The buffer draws its random numbers from NumPy's global generator, as SB3's buffers do, so
``model = DQN(..., seed=s)`` seeds it.  It pickles without its tables (rebuilt from the goals
on first use), so ``model.save_replay_buffer`` / ``load_replay_buffer`` work, and
``model.save`` / ``DQN.load`` keep ``replay_buffer_class`` and ``replay_buffer_kwargs``.

Example:
    >>> from stable_baselines3 import DQN
    >>> from ldlf.rl import TemporalGoalWrapper
    >>> from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
    >>> base = SapientinoCase(max_episode_steps=50)
    >>> env = TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler())
    >>> model = DQN("MultiInputPolicy", env, learning_starts=32, seed=0, device="cpu",
    ...             replay_buffer_class=CounterfactualReplayBuffer,
    ...             replay_buffer_kwargs=counterfactual_kwargs(env, counterfactual_ratio=0.5))
    >>> _ = model.learn(200)
    >>> model.replay_buffer.size(), len(model.replay_buffer.counterfactual.acting)
    (200, 3)
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.buffers import DictReplayBuffer
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.type_aliases import DictReplayBufferSamples, Schedule
from stable_baselines3.common.vec_env import VecNormalize
from stable_baselines3.dqn.policies import DQNPolicy, QNetwork
from torch import nn

from ldlf.errors import ConfigError
from ldlf.rl.counterfactual import Counterfactual
from ldlf.rl.goals import DEFAULT_DFA_CACHE, resolve_goals
from ldlf.rl.product import GoalProduct, check_rules
from ldlf.rl.wrapper import TemporalGoalWrapper

__all__ = [
    "CounterfactualReplayBuffer",
    "MultiHeadDQNPolicy",
    "counterfactual_kwargs",
    "INFO_KEYS",
]

#: the ``info`` keys of a wrapper step that the buffer reads
INFO_KEYS = ("letter_mask", "base_reward", "base_terminated")


def _goal_wrapper(env: Any) -> TemporalGoalWrapper:
    """The :class:`TemporalGoalWrapper` inside ``env`` (e.g. under ``Monitor``)."""
    inner = env
    while True:
        if isinstance(inner, TemporalGoalWrapper):
            return inner
        if not isinstance(inner, gym.Wrapper):
            raise ConfigError(
                f"expected an environment wrapped by TemporalGoalWrapper, actually: "
                f"{type(env).__name__} without one"
            )
        inner = inner.env


def counterfactual_kwargs(
    env: gym.Env[Any, Any],
    *,
    counterfactual_ratio: float = 0.5,
    start_letters: Sequence[int] | None = None,
) -> dict[str, Any]:
    """The ``replay_buffer_kwargs`` of :class:`CounterfactualReplayBuffer` for ``env``.

    The goals (as ``[formula text, reward]``), ``reward_on`` and ``terminate_on`` of the
    :class:`TemporalGoalWrapper` inside ``env``; a VecEnv's sub-environments are built alike,
    so one of them (or an env made by the same function) is enough.

    Raises:
        ConfigError: ``env`` has no TemporalGoalWrapper.
    """
    wrapper = _goal_wrapper(env)
    return {
        # lists, not tuples: SB3 saves these kwargs with the model as JSON
        "goals": [[str(g.formula), g.reward] for g in wrapper.goals],
        "reward_on": wrapper.reward_on,
        "terminate_on": wrapper.terminate_on,
        "counterfactual_ratio": counterfactual_ratio,
        "start_letters": None if start_letters is None else list(start_letters),
    }


class CounterfactualReplayBuffer(DictReplayBuffer):
    """SB3's ``DictReplayBuffer`` that relabels automaton states (see the module docstring).

    Args:
        buffer_size: as SB3's (the total over the sub-environments).
        observation_space: the wrapper's ``Dict(obs=..., automata=MultiDiscrete)``.
        action_space: the action space.
        device: as SB3's.
        n_envs: the number of sub-environments.
        optimize_memory_usage: must be False (as for SB3's ``DictReplayBuffer``).
        handle_timeout_termination: must be True (see the module docstring).
        goals: the wrapper's goals (a spec path, ``(formula, reward)`` pairs or RewardSpecs);
            :func:`counterfactual_kwargs` reads them from the env.
        reward_on: the wrapper's reward rule.
        terminate_on: the wrapper's termination rule.
        counterfactual_ratio: the fraction of each sampled batch whose automaton states are
            relabelled (``int(ratio * batch_size)`` samples, as HER's ``her_ratio``).
        start_letters: the letter masks a reset observation can have (default: any), which
            decides the acting states drawn (see :class:`~ldlf.rl.counterfactual.Counterfactual`).

    Attributes:
        letter_columns: ``[buffer_size, n_envs]`` the stored letters (columns of
            :attr:`counterfactual`).
        base_rewards: ``[buffer_size, n_envs]`` the base environment's reward of each step.
        base_terminated: ``[buffer_size, n_envs]`` the base environment's termination.

    Raises:
        ConfigError: a ratio outside ``[0, 1]``, ``handle_timeout_termination=False``, bad
            rules, or an observation space whose ``"automata"`` part is not the goals'.
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Dict,
        action_space: spaces.Space[Any],
        device: torch.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        *,
        goals: str | Path | Sequence[Any],
        reward_on: str = "accepting",
        terminate_on: str = "sink_or_accept",
        counterfactual_ratio: float = 0.5,
        start_letters: Sequence[int] | None = None,
    ) -> None:
        """Allocate SB3's arrays and the letters, base rewards and base terminations."""
        ratio = float(counterfactual_ratio)
        if not 0.0 <= ratio <= 1.0:
            raise ConfigError(
                f"expected counterfactual_ratio in [0, 1], actually: {counterfactual_ratio!r}"
            )
        if not handle_timeout_termination:
            raise ConfigError(
                "expected handle_timeout_termination=True (relabelled steps need to know which "
                "steps a time limit cut), actually: False"
            )
        check_rules(reward_on, terminate_on)
        if not isinstance(observation_space, spaces.Dict) or not isinstance(
            observation_space.spaces.get("automata"), spaces.MultiDiscrete
        ):
            raise ConfigError(
                f"expected the Dict observation space of a TemporalGoalWrapper (with a "
                f"MultiDiscrete 'automata'), actually: {observation_space}"
            )
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device,
            n_envs=n_envs,
            optimize_memory_usage=optimize_memory_usage,
            handle_timeout_termination=True,
        )
        self.goals = goals
        self.reward_on, self.terminate_on = reward_on, terminate_on
        self.counterfactual_ratio = ratio
        self.start_letters = None if start_letters is None else [int(x) for x in start_letters]
        automata_space: spaces.MultiDiscrete = observation_space["automata"]  # type: ignore[assignment]
        nvec = np.asarray(automata_space.nvec).tolist()
        if self.counterfactual.product.nvec.tolist() != nvec:
            raise ConfigError(
                f"expected the goals' automaton sizes {self.counterfactual.product.nvec.tolist()} "
                f"in the observation space, actually: {nvec}"
            )
        shape = (self.buffer_size, self.n_envs)
        self.letter_columns = np.zeros(shape, dtype=np.int64)
        self.base_rewards = np.zeros(shape, dtype=np.float32)
        self.base_terminated = np.zeros(shape, dtype=bool)

    @property
    def counterfactual(self) -> Counterfactual:
        """The counterfactual tables of the goals (built on first use, not pickled)."""
        table: Counterfactual | None = self.__dict__.get("_table")
        if table is None:
            cache = DEFAULT_DFA_CACHE
            product = GoalProduct.of_goals(
                resolve_goals(self.goals, cache),
                cache,
                reward_on=self.reward_on,
                terminate_on=self.terminate_on,
            )
            table = self._table = Counterfactual(product, start_letters=self.start_letters)
        return table

    def __getstate__(self) -> dict[str, Any]:
        """SB3's state without the tables (they hold the DFAs; rebuilt from the goals)."""
        state = self.__dict__.copy()
        state.pop("_table", None)
        return state

    def add(  # type: ignore[override]
        self,
        obs: dict[str, np.ndarray],
        next_obs: dict[str, np.ndarray],
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        """Store a step of every sub-environment, with its letter from ``infos``.

        Raises:
            ConfigError: an ``info`` without the wrapper's keys (:data:`INFO_KEYS`; the
                wrapper made with ``goal_info=False``, or not wrapped).
        """
        table = self.counterfactual
        pos = self.pos
        for i, info in enumerate(infos):
            missing = [k for k in INFO_KEYS if k not in info]
            if missing:
                raise ConfigError(
                    f"expected the info of a TemporalGoalWrapper step (goal_info=True) with "
                    f"{list(INFO_KEYS)}, actually: no {missing} in sub-environment {i}'s info"
                )
            self.letter_columns[pos, i] = table.column(info["letter_mask"])
            self.base_rewards[pos, i] = info["base_reward"]
            self.base_terminated[pos, i] = info["base_terminated"]
        super().add(obs, next_obs, action, reward, done, infos)

    def _get_samples(  # type: ignore[override]
        self, batch_inds: np.ndarray, env: VecNormalize | None = None
    ) -> DictReplayBufferSamples:
        # the same draws as SB3's DictReplayBuffer, then the relabelling draws
        env_indices = np.random.randint(0, high=self.n_envs, size=(len(batch_inds),))
        obs = {k: v[batch_inds, env_indices] for k, v in self.observations.items()}
        next_obs = {k: v[batch_inds, env_indices] for k, v in self.next_observations.items()}
        rewards = self.rewards[batch_inds, env_indices]
        dones = self.dones[batch_inds, env_indices] * (1 - self.timeouts[batch_inds, env_indices])
        n = int(self.counterfactual_ratio * len(batch_inds))
        if n:
            table = self.counterfactual
            b, e = batch_inds[:n], env_indices[:n]
            q = table.acting[np.random.randint(0, len(table.acting), size=n)]
            col = self.letter_columns[b, e]
            obs["automata"][:n] = table.automata[q]
            next_obs["automata"][:n] = table.automata[table.next[q, col]]
            rewards[:n] = self.base_rewards[b, e] + table.rewards[q, col]
            dones[:n] = self.base_terminated[b, e] | table.terminated[q, col]
        obs_ = self._normalize_obs(obs, env)
        next_obs_ = self._normalize_obs(next_obs, env)
        assert isinstance(obs_, dict) and isinstance(next_obs_, dict)
        return DictReplayBufferSamples(
            observations={k: self.to_torch(v) for k, v in obs_.items()},
            actions=self.to_torch(self.actions[batch_inds, env_indices]),
            next_observations={k: self.to_torch(v) for k, v in next_obs_.items()},
            dones=self.to_torch(dones).reshape(-1, 1),
            rewards=self.to_torch(self._normalize_reward(rewards.reshape(-1, 1), env)),
        )


class _JointHeadFeatures(BaseFeaturesExtractor):
    """The flat base observation and the joint automaton state's index (a last column).

    SB3 one-hot encodes the ``MultiDiscrete`` states before the extractor; the index is
    decoded from the codes (row-major over ``nvec``, as :func:`~ldlf.rl.joint_index`).
    """

    strides: torch.Tensor

    def __init__(self, observation_space: spaces.Dict) -> None:
        automata_space: spaces.MultiDiscrete = observation_space["automata"]  # type: ignore[assignment]
        nvec = np.asarray(automata_space.nvec, dtype=np.int64)
        obs_dim = int(np.prod(observation_space["obs"].shape or ()))
        super().__init__(observation_space, features_dim=obs_dim + 1)
        self.nvec = [int(n) for n in nvec]
        strides = np.concatenate((np.cumprod(nvec[::-1])[::-1][1:], [1]))
        self.register_buffer("strides", torch.as_tensor(strides, dtype=torch.int64))

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        parts = torch.split(observations["automata"], self.nvec, dim=1)
        states = torch.stack([p.argmax(dim=1) for p in parts], dim=1)
        head = (states * self.strides).sum(dim=1, keepdim=True)
        return torch.cat([observations["obs"].float().flatten(1), head.float()], dim=1)


class _HeadQ(nn.Module):
    """``features -> Q``: the head index is the features' last column."""

    def __init__(self, network: nn.Module) -> None:
        super().__init__()
        self.network = network

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        out: torch.Tensor = self.network(features[:, :-1], features[:, -1].long())
        return out


class MultiHeadDQNPolicy(DQNPolicy):
    """SB3's DQN policy with ldlf's multi-head Q-network (one head per joint automaton state).

    SB3's ``QNetwork`` is kept (its ``_predict``, saving, the target copy); its MLP is
    replaced by :func:`~ldlf.rl.agents.networks.build_network` (head kind q) over the base
    observation, with ``prod(nvec)`` heads indexed by the joint automaton state.

    Args:
        observation_space: the wrapper's ``Dict(obs=Box, automata=MultiDiscrete)``.
        action_space: ``Discrete``.
        lr_schedule: SB3's learning-rate schedule.
        network: ``"shared"``, ``"separate"`` or ``"flat"``.
        hidden: the hidden layer sizes.
        encoding: ``"scale"`` or ``"onehot"`` (the observation encoding of the Q-network).
        seed: seeds the weights (the target network starts as a copy).
        **kwargs: the rest of SB3's ``DQNPolicy`` arguments.
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Discrete,
        lr_schedule: Schedule,
        network: str = "shared",
        hidden: Sequence[int] = (64, 64),
        encoding: str = "scale",
        seed: int = 0,
        **kwargs: Any,
    ) -> None:
        """Build SB3's DQN policy around the multi-head network."""
        self.network_kind, self.hidden = network, tuple(int(h) for h in hidden)
        self.encoding, self.network_seed = encoding, int(seed)
        kwargs["features_extractor_class"] = _JointHeadFeatures
        super().__init__(observation_space, action_space, lr_schedule, **kwargs)

    def make_q_net(self) -> QNetwork:
        """SB3's ``QNetwork`` whose MLP is ldlf's multi-head Q-network."""
        from ldlf.rl.agents.networks import build_network

        net_args = self._update_features_extractor(self.net_args, features_extractor=None)
        q = QNetwork(**net_args)
        obs_space = self.observation_space["obs"]  # type: ignore[index]
        nvec = self.observation_space["automata"].nvec  # type: ignore[index]
        q.q_net = _HeadQ(  # type: ignore[assignment]
            build_network(
                obs_space,
                self.action_space,
                [int(np.prod(nvec))],
                kind=self.network_kind,
                heads=("q",),
                hidden=self.hidden,
                encoding=self.encoding,
                activation="relu",
                seed=self.network_seed,
            )
        )
        return q.to(self.device)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.pop("features_extractor_class", None)
        data.update(
            network=self.network_kind,
            hidden=self.hidden,
            encoding=self.encoding,
            seed=self.network_seed,
        )
        return data
