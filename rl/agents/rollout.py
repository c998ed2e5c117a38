"""The rollout machinery that A2C and PPO share: collection, records, GAE, the learn loop.

:class:`RolloutAgent` collects ``n_steps`` transitions from every sub-environment with the
current policy (cleanrl's and Stable-Baselines3's loop) into a :class:`Rollout`, and
:meth:`RolloutAgent.learn` alternates :meth:`~RolloutAgent.collect` and the subclass's
:meth:`~RolloutAgent.update` (``rl.agents.A2C``: one gradient step; ``rl.agents.PPO``:
clipped epochs of minibatches).

Vector environments: any ``gymnasium.vector.VectorEnv`` whose single observation space is
the product ``Dict({"obs": Box, "automata": MultiDiscrete})`` of
:class:`~ldlf.rl.wrapper.TemporalGoalWrapper` (a plain ``Box`` space is accepted too, as a
product with one single-state automaton).  Both autoreset modes of gymnasium >= 1.0 that
step on are handled:

* ``NEXT_STEP`` (the default of ``SyncVectorEnv`` and of ``SapientinoVectorEnv``): the step
  that ends an episode returns its *final* observation; the next ``step`` call resets that
  sub-environment and ignores its action.  Those reset calls are not transitions: they are
  masked out of the loss (``valid`` is False) and do not count as environment steps.
* ``SAME_STEP``: the final observation is in ``info["final_obs"]`` and its ``info`` in
  ``info["final_info"]``.

Truncation (a time limit) is bootstrapped as in SB3: a truncated step's target is
``r + γ V(s_final)``; a terminated step's target is ``r``.

Progress is not printed here: :meth:`RolloutAgent.learn` calls ``callback(agent, stats)``
after each update, with the episodes that ended during the rollout.  Every random draw is
seeded: the environments by ``reset(seed=seed)``, the action sampling (and PPO's minibatch
order) by a private ``torch.Generator`` (the weights are seeded by
:func:`~ldlf.rl.agents.networks.build_network`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, NamedTuple, Protocol

import numpy as np
import torch
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from torch import nn

from ldlf.errors import ConfigError
from ldlf.rl.agents.config import ActorCriticConfig
from ldlf.rl.agents.counterfactual_critic import CounterfactualCritic
from ldlf.rl.agents.encoders import flatten, stack
from ldlf.rl.agents.networks import ActorCritic, product_spaces, split_product
from ldlf.rl.agents.policy import ActorCriticPolicy
from ldlf.rl.agents.records import EpisodeRecord, UpdateStats

__all__ = ["RolloutAgent", "Rollout", "compute_gae", "Callback", "Potential"]


class Potential(Protocol):
    """Shaping from automaton states (e.g. :class:`~ldlf.rl.agents.shaping.AutomatonPotential`)."""

    def shaping(
        self, q: torch.Tensor, q_next: torch.Tensor, terminated: torch.Tensor, gamma: float
    ) -> torch.Tensor:
        """The extra reward of the steps ``q [B, m] -> q_next [B, m]``, ``[B]``."""
        ...


class Rollout(NamedTuple):
    """``n_steps`` vector steps, every tensor ``[T, N, ...]`` (T steps, N sub-environments).

    Attributes:
        obs: the observations acted on, ``[T, N, obs_dim]``.
        automata: their automaton states, ``[T, N, m]``.
        actions: the actions taken.
        log_probs: their log-probabilities under the policy that took them.
        rewards: the rewards learned from (shaped when a potential is set; 0 where invalid).
        values: ``V(s_t)`` at collection.
        next_values: ``V`` of the state each step reached (a truncated step: its final state).
        terminated: the step ended its episode in a terminal state (no bootstrap).
        dones: terminated or truncated.
        valid: the step is a transition (False: a NEXT_STEP autoreset call).
        next_obs: the observation each step reached (its final one on an episode's end).
        next_automata: the automaton states each step reached.
        base_rewards: the base environment's share of each reward (``info["base_reward"]``;
            the whole reward for a plain environment).
        letters: each step's letter column (of :class:`ldlf.rl.counterfactual.Counterfactual`),
            ``[T, N]`` int64, when the agent learns from counterfactual transitions (else None).
    """

    obs: torch.Tensor
    automata: torch.Tensor
    actions: torch.Tensor
    log_probs: torch.Tensor
    rewards: torch.Tensor
    values: torch.Tensor
    next_values: torch.Tensor
    terminated: torch.Tensor
    dones: torch.Tensor
    valid: torch.Tensor
    next_obs: torch.Tensor
    next_automata: torch.Tensor
    base_rewards: torch.Tensor
    letters: torch.Tensor | None


#: ``callback(agent, stats)`` after every update; returning ``False`` stops ``learn``
Callback = Callable[[Any, UpdateStats], "bool | None"]


def compute_gae(
    rewards: torch.Tensor,
    values: torch.Tensor,
    next_values: torch.Tensor,
    terminated: torch.Tensor,
    dones: torch.Tensor,
    valid: torch.Tensor,
    gamma: float,
    gae_lambda: float,
) -> tuple[torch.Tensor, torch.Tensor]:
    """GAE(λ) advantages and value targets of a rollout, all tensors ``[T, N]``.

    ``δ_t = r_t + γ (1 - terminated_t) V'_t - V_t`` and
    ``A_t = δ_t + γ λ (1 - done_t) A_{t+1}``, where ``V'_t`` is the value of the state the
    transition reached (for a truncated step, the final state: SB3's bootstrapping) and
    ``A_T = 0`` beyond the rollout.  Steps with ``valid_t`` False (autoreset calls) get
    advantage 0 and do not feed the preceding step (which ended an episode anyway).

    Args:
        rewards: float tensor of rewards.
        values: float tensor of the values of the states the transitions left.
        next_values: float tensor of the values of the states the transitions reached.
        terminated: the episode ended in a terminal state (no bootstrap).
        dones: terminated or truncated (the recursion stops).
        valid: the step is a real transition.
        gamma: the discount.
        gae_lambda: λ (λ = 1: n-step returns).

    Returns:
        ``(advantages, returns)`` with ``returns = advantages + values``.

    Example:
        >>> one = torch.ones(2, 1); no = torch.zeros(2, 1, dtype=torch.bool)
        >>> adv, ret = compute_gae(one, torch.zeros(2, 1), torch.zeros(2, 1), no, no,
        ...                        ~no, gamma=0.5, gae_lambda=1.0)
        >>> ret.squeeze(1).tolist()
        [1.5, 1.0]
    """
    T = rewards.shape[0]
    adv = torch.zeros_like(rewards)
    last = torch.zeros_like(rewards[0])
    for t in reversed(range(T)):
        delta = rewards[t] + gamma * (~terminated[t]).float() * next_values[t] - values[t]
        last = delta + gamma * gae_lambda * (~dones[t]).float() * last
        last = torch.where(valid[t], last, torch.zeros_like(last))
        adv[t] = last
    return adv, adv + values


def _autoreset_mode(envs: VectorEnv) -> AutoresetMode:
    mode = envs.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
    mode = AutoresetMode(mode) if not isinstance(mode, AutoresetMode) else mode
    if mode == AutoresetMode.DISABLED:
        raise ConfigError(
            "expected a vector env with autoreset (NEXT_STEP or SAME_STEP), "
            "actually: AutoresetMode.DISABLED"
        )
    return mode


def _satisfied(info: dict[str, Any], i: int) -> bool | None:
    sat = info.get("satisfied")
    mask = info.get("_satisfied")
    if sat is None or (mask is not None and not mask[i]):
        return None
    return bool(np.all(sat[i]))


class RolloutAgent:
    """On-policy actor-critic over a vector of product MDPs (see the module docstring).

    Subclasses implement :meth:`update`.

    Args:
        envs: the vector environment (product observations, discrete actions).
        network: an :class:`~ldlf.rl.agents.networks.ActorCritic` sized for ``envs``.
        config: hyper-parameters (the subclass's config class).
        seed: seeds the environments' first reset and the agent's random draws.
        potential: optional shaping from the automaton states (a :class:`Potential`, e.g.
            :class:`~ldlf.rl.agents.shaping.AutomatonPotential`); the agent learns from the
            environment's reward plus ``potential.shaping(q, q', terminated, γ)``.  The
            episode returns it records are the environment's.
    """

    config_class: type[ActorCriticConfig] = ActorCriticConfig

    def __init__(
        self,
        envs: VectorEnv,
        network: ActorCritic,
        config: ActorCriticConfig | None = None,
        seed: int = 0,
        potential: Potential | None = None,
    ) -> None:
        """Check the spaces, build the optimiser and reset the environments."""
        self.envs, self.network = envs, network
        self.potential = potential
        self.config = self.config_class() if config is None else config
        if not isinstance(self.config, self.config_class):
            raise ConfigError(
                f"expected a {self.config_class.__name__}, actually: {type(self.config).__name__}"
            )
        self.seed = int(seed)
        self.mode = _autoreset_mode(envs)
        obs_dim, nvec, _, _ = product_spaces(envs.single_observation_space)
        act = envs.single_action_space
        if not isinstance(act, spaces.Discrete):
            raise ConfigError(f"expected a Discrete action space, actually: {act}")
        if (
            obs_dim != network.obs_dim
            or int(act.n) != network.num_actions
            or tuple(nvec.tolist()) != network.indexer.nvec
        ):
            raise ConfigError(
                f"expected a network for obs_dim {obs_dim}, {int(act.n)} actions "
                f"and nvec {nvec.tolist()}, actually: obs_dim {network.obs_dim}, "
                f"{network.num_actions} actions, nvec {list(network.indexer.nvec)}"
            )
        space = envs.single_observation_space
        self._product = isinstance(space, spaces.Dict) and set(space.spaces) >= {"obs", "automata"}
        self._obs_space = split_product(space)[0]
        self.num_envs = int(envs.num_envs)
        c = self.config
        #: the counterfactual critics' transitions (None unless ``config.counterfactual``)
        self.counterfactual: CounterfactualCritic | None = None
        if c.counterfactual:
            self.counterfactual = CounterfactualCritic.of_env(envs, c.gamma, potential)
        params = list(network.parameters())
        if c.optimizer == "adam":
            self.optimizer: torch.optim.Optimizer = torch.optim.Adam(
                params, lr=c.learning_rate, eps=c.eps
            )
        else:
            self.optimizer = torch.optim.RMSprop(params, lr=c.learning_rate, alpha=0.99, eps=c.eps)
        self.generator = torch.Generator().manual_seed(self.seed)
        #: environment steps so far (valid transitions, all sub-environments)
        self.global_step = 0
        self.num_updates = 0
        #: every finished episode, in order
        self.episodes: list[EpisodeRecord] = []
        obs, _ = envs.reset(seed=self.seed)
        self._obs, self._auto = self._tensors(obs)
        self._reset_next = np.zeros(self.num_envs, dtype=bool)  # NEXT_STEP autoreset calls
        self._ep_return = np.zeros(self.num_envs)
        self._ep_length = np.zeros(self.num_envs, dtype=np.int64)

    # -- saving and restoring the run (ldlf train --resume) ---------------------------------
    def get_state(self) -> dict[str, Any]:
        """Everything :meth:`learn` continues from, except the environments' own state.

        The weights, the optimiser's state, the sampling generator, the counters, the
        observations acted on next, the running episode sums and every episode record.
        """
        return {
            "network": self.network.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "generator": self.generator.get_state(),
            "global_step": self.global_step,
            "num_updates": self.num_updates,
            "obs": self._obs.clone(),
            "automata": self._auto.clone(),
            "reset_next": torch.from_numpy(self._reset_next.copy()),
            "ep_return": torch.from_numpy(self._ep_return.copy()),
            "ep_length": torch.from_numpy(self._ep_length.copy()),
            "episodes": [dataclasses.astuple(e) for e in self.episodes],
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Continue from a :meth:`get_state` of an agent built with the same settings.

        Raises:
            ConfigError: a value of the state that does not fit this agent and its
                environments (a shape, an automaton state out of range, a non-finite
                observation, a negative counter), before anything is changed.
        """
        self._check_state(state)
        self.network.load_state_dict(state["network"])
        self.optimizer.load_state_dict(state["optimizer"])
        self.generator.set_state(state["generator"])
        self.global_step = int(state["global_step"])
        self.num_updates = int(state["num_updates"])
        self._obs, self._auto = state["obs"].clone(), state["automata"].clone()
        self._reset_next = state["reset_next"].numpy().astype(bool)
        self._ep_return = state["ep_return"].numpy().astype(np.float64)
        self._ep_length = state["ep_length"].numpy().astype(np.int64)
        self.episodes = [EpisodeRecord(*e) for e in state["episodes"]]

    def _check_state(self, state: dict[str, Any]) -> None:
        """Raise :class:`ConfigError` unless ``state``'s arrays and counters fit this agent."""
        n = self.num_envs
        for name, like in (
            ("obs", self._obs),
            ("automata", self._auto),
            ("reset_next", torch.from_numpy(self._reset_next)),
            ("ep_return", torch.from_numpy(self._ep_return)),
            ("ep_length", torch.from_numpy(self._ep_length)),
        ):
            value = state[name]
            if not isinstance(value, torch.Tensor) or tuple(value.shape) != tuple(like.shape):
                shown = tuple(value.shape) if isinstance(value, torch.Tensor) else type(value)
                raise ConfigError(
                    f"expected {name} of shape {tuple(like.shape)} for {n} environments in the "
                    f"saved state, actually: {shown}"
                )
        if not bool(torch.isfinite(state["obs"].double()).all()):
            raise ConfigError("expected finite observations in the saved state")
        nvec = torch.as_tensor(list(self.network.indexer.nvec)).reshape(1, -1)
        auto = state["automata"].long()
        if bool(((auto < 0) | (auto >= nvec)).any()):
            raise ConfigError(
                f"expected automaton states below {nvec.flatten().tolist()} in the saved state, "
                f"actually: {auto.flatten().tolist()[:8]}"
            )
        for name in ("global_step", "num_updates"):
            if not isinstance(state[name], int) or state[name] < 0:
                raise ConfigError(
                    f"expected {name} a count >= 0 in the saved state, actually: {state[name]!r}"
                )
        if bool((state["ep_length"] < 0).any()):
            raise ConfigError("expected episode lengths >= 0 in the saved state")

    # -- acting ----------------------------------------------------------------------------
    def policy(self, greedy: bool = True, seed: int = 0) -> ActorCriticPolicy:
        """The policy of the live network: its most probable action, or sampled (``greedy=False``).

        See :mod:`ldlf.rl.agents.policy`; its sampling has its own generator (seeded by ``seed``).
        """
        return ActorCriticPolicy(self.network, self._tensors, greedy=greedy, seed=seed)

    # -- observations ----------------------------------------------------------------------
    def _tensors(self, obs: Any) -> tuple[torch.Tensor, torch.Tensor]:
        """Raw flat observations ``[N, obs_dim]`` and automaton states ``[N, m]`` (copies)."""
        if self._product:
            x, q = obs["obs"], obs["automata"]
        else:
            x, q = obs, None
        # copies: vector envs may reuse their observation buffers
        flat = flatten(self._obs_space, x)
        if q is None:
            q = np.zeros((len(flat), 1), dtype=np.int64)
        return torch.tensor(flat), torch.tensor(np.asarray(q, dtype=np.int64))

    def _finals(self, info: dict[str, Any], done: np.ndarray) -> tuple[list[int], Any]:
        """SAME_STEP mode: the finished envs and their final observations, batched."""
        finals = info["final_obs"]
        idx = [int(i) for i in np.flatnonzero(done)]
        batch: Any
        if self._product:
            batch = {
                "obs": stack(self._obs_space, [finals[i]["obs"] for i in idx]),
                "automata": np.stack([finals[i]["automata"] for i in idx]),
            }
        else:
            batch = stack(self._obs_space, [finals[i] for i in idx])
        return idx, batch

    def _shaping(self, nxt: torch.Tensor, term: np.ndarray) -> torch.Tensor:
        """The shaping reward of this step (``self._auto`` is still ``q``)."""
        assert self.potential is not None
        if not self._product:
            return torch.zeros(self.num_envs)
        return self.potential.shaping(self._auto, nxt, torch.from_numpy(term), self.config.gamma)

    # -- rollout, update, loop -------------------------------------------------------------
    def collect(self) -> Rollout:
        """Run ``n_steps`` vector steps with the current policy; return the :class:`Rollout`.

        Finished episodes are appended to :attr:`episodes`.
        """
        T, N = self.config.n_steps, self.num_envs
        obs_b = torch.zeros(T, N, self.network.obs_dim)
        next_obs_b = torch.zeros(T, N, self.network.obs_dim)
        auto_b = torch.zeros(T, N, self._auto.shape[1], dtype=torch.long)
        next_auto_b = torch.zeros_like(auto_b)
        act_b = torch.zeros(T, N, dtype=torch.long)
        logp_b, base_b = torch.zeros(T, N), torch.zeros(T, N)
        rew_b, val_b, next_b = torch.zeros(T, N), torch.zeros(T, N), torch.zeros(T, N)
        term_b = torch.zeros(T, N, dtype=torch.bool)
        done_b = torch.zeros(T, N, dtype=torch.bool)
        valid_b = torch.ones(T, N, dtype=torch.bool)
        letters_b = torch.zeros(T, N, dtype=torch.long) if self.counterfactual else None
        same_step = self.mode == AutoresetMode.SAME_STEP
        finals: list[tuple[list[int], torch.Tensor]] = []
        for t in range(T):
            obs_b[t], auto_b[t] = self._obs, self._auto
            self.network.observe(self._obs)  # running statistics, if the encoder keeps any
            with torch.no_grad():
                action, logp, _, value = self.network.get_action_and_value(
                    self._obs, self._auto, generator=self.generator
                )
            act_b[t], logp_b[t], val_b[t] = action, logp, value
            valid = ~self._reset_next
            valid_b[t] = torch.from_numpy(valid)
            obs, reward, term, trunc, info = self.envs.step(action.numpy())
            reward = np.asarray(reward, dtype=np.float64)
            term, trunc = np.asarray(term, dtype=bool), np.asarray(trunc, dtype=bool)
            done = (term | trunc) & valid
            x, q = self._tensors(obs)
            if same_step and done.any():
                idx, batch = self._finals(info, done)
                fx, fq = self._tensors(batch)
                x, q = x.clone(), q.clone()
                x[idx], q[idx] = fx, fq
                finals.append((idx, self._values(fx, fq)))
            else:
                finals.append(([], torch.zeros(0)))
            next_obs_b[t], next_auto_b[t] = x, q
            rew_b[t] = torch.from_numpy(np.where(valid, reward, 0.0)).float()
            base = info.get("base_reward", reward) if self._product else reward
            base_b[t] = torch.from_numpy(np.where(valid, np.asarray(base, np.float64), 0.0))
            if self.potential is not None:
                rew_b[t] += self._shaping(q, term) * valid_b[t]
            if letters_b is not None and self.counterfactual is not None:
                letters_b[t] = torch.from_numpy(self.counterfactual.letters())
            term_b[t] = torch.from_numpy(term & valid)
            done_b[t] = torch.from_numpy(done)
            self.global_step += int(valid.sum())
            self._record(
                reward, valid, done, term, info.get("final_info", {}) if same_step else info
            )
            self._obs, self._auto = self._tensors(obs)
            if not same_step:
                self._reset_next = done
        next_b[:-1] = val_b[1:]
        next_b[-1] = self._values(self._obs, self._auto)
        for t, (idx, vals) in enumerate(finals):
            if idx:
                next_b[t, idx] = vals
        return Rollout(
            obs_b,
            auto_b,
            act_b,
            logp_b,
            rew_b,
            val_b,
            next_b,
            term_b,
            done_b,
            valid_b,
            next_obs_b,
            next_auto_b,
            base_b,
            letters_b,
        )

    def _values(self, x: torch.Tensor, q: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            return self.network.get_value(x, q)

    def _record(
        self,
        reward: np.ndarray,
        valid: np.ndarray,
        done: np.ndarray,
        term: np.ndarray,
        final_info: dict[str, Any],
    ) -> None:
        self._ep_return += np.where(valid, reward, 0.0)
        self._ep_length += valid
        for i in np.flatnonzero(done).tolist():
            self.episodes.append(
                EpisodeRecord(
                    self.global_step,
                    i,
                    float(self._ep_return[i]),
                    int(self._ep_length[i]),
                    _satisfied(final_info, i),
                    bool(term[i]),
                )
            )
            self._ep_return[i], self._ep_length[i] = 0.0, 0

    def advantages(self, rollout: Rollout) -> tuple[torch.Tensor, torch.Tensor]:
        """GAE advantages and value targets of ``rollout`` (:func:`compute_gae`)."""
        c = self.config
        return compute_gae(
            rollout.rewards,
            rollout.values,
            rollout.next_values,
            rollout.terminated,
            rollout.dones,
            rollout.valid,
            c.gamma,
            c.gae_lambda,
        )

    def _set_lr(self, learning_rate: float | None) -> float:
        lr = self.config.learning_rate if learning_rate is None else learning_rate
        for group in self.optimizer.param_groups:
            group["lr"] = lr
        return lr

    def _step(self, loss: torch.Tensor) -> float:
        """One optimiser step on ``loss`` with the gradient norm clipped; the norm before."""
        self.optimizer.zero_grad()
        loss.backward()
        c = self.config
        max_norm = c.max_grad_norm if c.max_grad_norm > 0 else float("inf")
        grad_norm = nn.utils.clip_grad_norm_(self.network.parameters(), max_norm)
        self.optimizer.step()
        return float(grad_norm)

    def update(self, rollout: Rollout, learning_rate: float | None = None) -> UpdateStats:
        """Learn from one rollout; the statistics (``update``, ``step``, ``episodes`` unset)."""
        raise NotImplementedError

    def learn(self, total_steps: int, callback: Callback | None = None) -> list[UpdateStats]:
        """Train until :attr:`global_step` reaches ``total_steps`` (or the callback stops).

        Args:
            total_steps: the environment-step budget, counted from this agent's creation.
            callback: ``callback(agent, stats)`` after each update; ``False`` stops.

        Returns:
            The statistics of the updates made by this call.
        """
        if total_steps < 0:
            raise ConfigError(f"expected total_steps >= 0, actually: {total_steps}")
        c = self.config
        out: list[UpdateStats] = []
        while self.global_step < total_steps:
            lr = c.learning_rate
            if c.anneal_lr:  # from the agent's creation, so that a resumed run anneals alike
                lr *= max(0.0, 1.0 - self.global_step / max(1, total_steps))
            first = len(self.episodes)
            rollout = self.collect()
            stats = self.update(rollout, learning_rate=lr)
            self.num_updates += 1
            stats = _replace(
                stats,
                update=self.num_updates,
                step=self.global_step,
                episodes=tuple(self.episodes[first:]),
            )
            out.append(stats)
            if callback is not None and callback(self, stats) is False:
                break
        return out


def _replace(stats: UpdateStats, **kw: Any) -> UpdateStats:
    return dataclasses.replace(stats, **kw)
