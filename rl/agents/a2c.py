"""Synchronous advantage actor-critic (A2C) over a vector of product-MDP environments.

The loop follows cleanrl's and Stable-Baselines3's A2C: collect ``n_steps`` transitions from
every sub-environment with the current policy, compute n-step returns or GAE(λ) advantages,
then one gradient step on ``policy_loss + vf_coef * value_loss - ent_coef * entropy`` with
the gradient norm clipped.  With ``gae_lambda = 1`` the advantages are the n-step returns of
the rollout minus the values (SB3's default A2C).

Vector environments: any ``gymnasium.vector.VectorEnv`` whose single observation space is
the product ``Dict({"obs": Box, "automata": MultiDiscrete})`` of
:class:`~rl.wrapper.TemporalGoalWrapper` (a plain ``Box`` space is accepted too, as a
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

Progress is not printed here: :meth:`A2C.learn` calls ``callback(agent, stats)`` after each
update, with the episodes that ended during the rollout.  Every random draw is seeded:
the environments by ``reset(seed=seed)``, the action sampling by a private
``torch.Generator`` (the weights are seeded by :func:`~rl.agents.networks.make_network`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from torch import nn

from ldlf.rl.agents.networks import ActorCritic

__all__ = [
    "A2C",
    "A2CConfig",
    "EpisodeRecord",
    "UpdateStats",
    "compute_gae",
    "product_spaces",
    "Callback",
]


@dataclass(frozen=True)
class A2CConfig:
    """A2C hyper-parameters (defaults: SB3's A2C, with an entropy bonus).

    Attributes:
        n_steps: rollout length per sub-environment and update.
        gamma: discount factor.
        gae_lambda: λ of GAE; 1.0 gives n-step returns (bootstrapped at the rollout's end).
        ent_coef: weight of the entropy bonus.
        vf_coef: weight of the value loss (mean squared error).
        max_grad_norm: clip the global gradient norm to this (``<= 0``: no clipping).
        learning_rate: optimiser step size.
        optimizer: ``"rmsprop"`` (alpha 0.99, eps ``eps``; SB3's A2C) or ``"adam"``.
        eps: the optimiser's epsilon.
        normalize_advantage: standardise the advantages of each rollout.
        anneal_lr: decay the learning rate linearly to 0 over ``learn``'s ``total_steps``.
    """

    n_steps: int = 5
    gamma: float = 0.99
    gae_lambda: float = 1.0
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    learning_rate: float = 7e-4
    optimizer: str = "rmsprop"
    eps: float = 1e-5
    normalize_advantage: bool = False
    anneal_lr: bool = False

    def __post_init__(self) -> None:
        """Validate the values."""
        if self.n_steps < 1:
            raise ValueError(f"expected n_steps >= 1, actually: {self.n_steps}")
        if not 0.0 <= self.gamma <= 1.0 or not 0.0 <= self.gae_lambda <= 1.0:
            raise ValueError(
                f"expected gamma and gae_lambda in [0, 1], actually: "
                f"{self.gamma}, {self.gae_lambda}"
            )
        if not self.learning_rate > 0:
            raise ValueError(f"expected learning_rate > 0, actually: {self.learning_rate}")
        if self.optimizer not in ("rmsprop", "adam"):
            raise ValueError(
                f"expected optimizer 'rmsprop' or 'adam', actually: {self.optimizer!r}"
            )


@dataclass(frozen=True)
class EpisodeRecord:
    """One finished episode.

    Attributes:
        step: the agent's environment-step count when the episode ended.
        env: the sub-environment index.
        ret: the undiscounted return.
        length: the number of transitions.
        success: whether every goal was satisfied at the end (``info["satisfied"]``), or
            None when the environment does not report it.
        terminated: ended by termination (False: truncated).
    """

    step: int
    env: int
    ret: float
    length: int
    success: bool | None
    terminated: bool


@dataclass(frozen=True)
class UpdateStats:
    """What one update did.

    Attributes:
        update: the update number (1-based).
        step: environment steps (valid transitions over all sub-environments) so far.
        policy_loss, value_loss, entropy, loss: the loss terms of the update.
        grad_norm: the gradient norm before clipping.
        learning_rate: the step size used.
        episodes: the episodes that ended during this update's rollout.
    """

    update: int
    step: int
    policy_loss: float
    value_loss: float
    entropy: float
    loss: float
    grad_norm: float
    learning_rate: float
    episodes: tuple[EpisodeRecord, ...]


#: ``callback(agent, stats)`` after every update; returning ``False`` stops ``learn``
Callback = Callable[["A2C", UpdateStats], "bool | None"]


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


def product_spaces(space: spaces.Space[Any]) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """``(obs_dim, nvec, obs_low, obs_high)`` of a single product observation space.

    Args:
        space: ``Dict({"obs": Box, "automata": MultiDiscrete})`` or a plain ``Box``.

    Raises:
        ValueError: another kind of space.

    Example:
        >>> from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
        >>> from ldlf import rl
        >>> base = SapientinoCase()
        >>> env = rl.TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler())
        >>> product_spaces(env.observation_space)[:2]
        (4, array([4]))
    """
    if isinstance(space, spaces.Dict) and set(space.spaces) >= {"obs", "automata"}:
        box, auto = space["obs"], space["automata"]
        if not isinstance(auto, spaces.MultiDiscrete):
            raise ValueError(f"expected the 'automata' space to be MultiDiscrete, actually: {auto}")
        nvec = np.asarray(auto.nvec, dtype=np.int64).ravel()
    elif isinstance(space, spaces.Box):
        box, nvec = space, np.array([1], dtype=np.int64)
    else:
        raise ValueError(
            f"expected a product space Dict(obs=Box, automata=MultiDiscrete) or "
            f"a Box, actually: {space}"
        )
    if not isinstance(box, spaces.Box):
        raise ValueError(f"expected the 'obs' space to be a Box, actually: {box}")
    low = np.asarray(box.low, dtype=np.float64).ravel()
    high = np.asarray(box.high, dtype=np.float64).ravel()
    return int(low.size), nvec, low, high


def _autoreset_mode(envs: VectorEnv) -> AutoresetMode:
    mode = envs.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
    mode = AutoresetMode(mode) if not isinstance(mode, AutoresetMode) else mode
    if mode == AutoresetMode.DISABLED:
        raise ValueError(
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


class A2C:
    """Synchronous A2C (see the module docstring).

    Args:
        envs: the vector environment (product observations, discrete actions).
        network: an :class:`~rl.agents.networks.ActorCritic` sized for ``envs``.
        config: hyper-parameters.
        seed: seeds the environments' first reset and the action sampling.
        potential: optional shaping potential of the automaton states, ``Φ(automata [B, m])
            -> [B]`` (e.g. :class:`~rl.agents.shaping.AutomatonPotential`); the agent then
            learns from ``r + γ Φ(q') - Φ(q)`` (``Φ(q') = 0`` after a terminal step).  The
            episode returns it records are the environment's.

    Example:
        >>> import gymnasium as gym
        >>> from ldlf import rl
        >>> from ldlf.rl.envs import SapientinoLabeler, order_formula
        >>> from ldlf.rl.agents import make_network
        >>> def make():
        ...     base = gym.make("ldlf/SapientinoCase-v0")
        ...     return rl.TemporalGoalWrapper(base, [(order_formula(["red", "green"]), 1.0)],
        ...                                   SapientinoLabeler())
        >>> envs = gym.vector.SyncVectorEnv([make, make])
        >>> net = make_network("shared", 4, 5, [4], seed=0)
        >>> agent = A2C(envs, net, A2CConfig(n_steps=4), seed=0)
        >>> [s.step for s in agent.learn(16)]
        [8, 16]
    """

    def __init__(
        self,
        envs: VectorEnv,
        network: ActorCritic,
        config: A2CConfig | None = None,
        seed: int = 0,
        potential: Callable[[torch.Tensor], torch.Tensor] | None = None,
    ) -> None:
        """Check the spaces, build the optimiser and reset the environments."""
        self.envs, self.network = envs, network
        self.potential = potential
        self.config = A2CConfig() if config is None else config
        self.seed = int(seed)
        self.mode = _autoreset_mode(envs)
        obs_dim, nvec, _, _ = product_spaces(envs.single_observation_space)
        act = envs.single_action_space
        if not isinstance(act, spaces.Discrete):
            raise ValueError(f"expected a Discrete action space, actually: {act}")
        if (
            obs_dim != network.obs_dim
            or int(act.n) != network.num_actions
            or tuple(nvec.tolist()) != network.indexer.nvec
        ):
            raise ValueError(
                f"expected a network for obs_dim {obs_dim}, {int(act.n)} actions "
                f"and nvec {nvec.tolist()}, actually: obs_dim {network.obs_dim}, "
                f"{network.num_actions} actions, nvec {list(network.indexer.nvec)}"
            )
        self._product = isinstance(envs.single_observation_space, spaces.Dict)
        self.num_envs = int(envs.num_envs)
        c = self.config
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

    # -- observations ----------------------------------------------------------------------
    def _tensors(self, obs: Any) -> tuple[torch.Tensor, torch.Tensor]:
        if self._product:
            x, q = obs["obs"], obs["automata"]
        else:
            x = obs
            q = np.zeros((np.asarray(obs).shape[0], 1), dtype=np.int64)
        # copies: vector envs may reuse their observation buffers
        x = torch.tensor(np.asarray(x, dtype=np.float32)).reshape(len(x), -1)
        return x, torch.tensor(np.asarray(q, dtype=np.int64))

    def _final_values(self, info: dict[str, Any], done: np.ndarray) -> dict[int, float]:
        """SAME_STEP mode: the values of the final observations of the finished envs."""
        finals = info["final_obs"]
        idx = [int(i) for i in np.flatnonzero(done)]
        if self._product:
            batch: Any = {
                "obs": np.stack([finals[i]["obs"] for i in idx]),
                "automata": np.stack([finals[i]["automata"] for i in idx]),
            }
        else:
            batch = np.stack([finals[i] for i in idx])
        x, q = self._tensors(batch)
        with torch.no_grad():
            v = self.network.get_value(x, q)
        return dict(zip(idx, v.tolist(), strict=True))

    def _shaping(
        self, obs: Any, info: dict[str, Any], term: np.ndarray, done: np.ndarray, same_step: bool
    ) -> torch.Tensor:
        """``γ Φ(q') (1 - terminated) - Φ(q)`` of this step (``self._auto`` is still ``q``)."""
        assert self.potential is not None
        if not self._product:
            return torch.zeros(self.num_envs)
        nxt = torch.tensor(np.asarray(obs["automata"], dtype=np.int64))
        if same_step:
            for i in np.flatnonzero(done):
                nxt[int(i)] = torch.as_tensor(info["final_obs"][int(i)]["automata"])
        keep = torch.from_numpy(~term).float()
        return self.config.gamma * keep * self.potential(nxt) - self.potential(self._auto)

    # -- rollout and update ----------------------------------------------------------------
    def collect(self) -> dict[str, torch.Tensor]:
        """Run ``n_steps`` vector steps with the current policy; return the rollout tensors.

        Keys: ``obs [T, N, d]``, ``automata [T, N, m]``, ``actions``, ``rewards``,
        ``values``, ``next_values``, ``terminated``, ``dones``, ``valid`` (all ``[T, N]``).
        Finished episodes are appended to :attr:`episodes`.
        """
        T, N = self.config.n_steps, self.num_envs
        obs_b = torch.zeros(T, N, self.network.obs_dim)
        auto_b = torch.zeros(T, N, self._auto.shape[1], dtype=torch.long)
        act_b = torch.zeros(T, N, dtype=torch.long)
        rew_b, val_b, next_b = torch.zeros(T, N), torch.zeros(T, N), torch.zeros(T, N)
        term_b = torch.zeros(T, N, dtype=torch.bool)
        done_b = torch.zeros(T, N, dtype=torch.bool)
        valid_b = torch.ones(T, N, dtype=torch.bool)
        same_step = self.mode == AutoresetMode.SAME_STEP
        finals: list[dict[int, float]] = []
        for t in range(T):
            obs_b[t], auto_b[t] = self._obs, self._auto
            with torch.no_grad():
                action, _, _, value = self.network.get_action_and_value(
                    self._obs, self._auto, generator=self.generator
                )
            act_b[t], val_b[t] = action, value
            valid = ~self._reset_next
            valid_b[t] = torch.from_numpy(valid)
            obs, reward, term, trunc, info = self.envs.step(action.numpy())
            reward = np.asarray(reward, dtype=np.float64)
            term, trunc = np.asarray(term, dtype=bool), np.asarray(trunc, dtype=bool)
            done = (term | trunc) & valid
            rew_b[t] = torch.from_numpy(np.where(valid, reward, 0.0)).float()
            if self.potential is not None:
                rew_b[t] += self._shaping(obs, info, term, done, same_step) * valid_b[t]
            term_b[t] = torch.from_numpy(term & valid)
            done_b[t] = torch.from_numpy(done)
            self.global_step += int(valid.sum())
            self._ep_return += np.where(valid, reward, 0.0)
            self._ep_length += valid
            final_info = info.get("final_info", {}) if same_step else info
            for i in np.flatnonzero(done):
                i = int(i)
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
            finals.append(self._final_values(info, done) if same_step and done.any() else {})
            self._obs, self._auto = self._tensors(obs)
            if not same_step:
                self._reset_next = done
        with torch.no_grad():
            last_value = self.network.get_value(self._obs, self._auto)
        next_b[:-1], next_b[-1] = val_b[1:], last_value
        for t, vals in enumerate(finals):
            for i, v in vals.items():
                next_b[t, i] = v
        return {
            "obs": obs_b,
            "automata": auto_b,
            "actions": act_b,
            "rewards": rew_b,
            "values": val_b,
            "next_values": next_b,
            "terminated": term_b,
            "dones": done_b,
            "valid": valid_b,
        }

    def update(
        self,
        rollout: dict[str, torch.Tensor],
        learning_rate: float | None = None,
    ) -> dict[str, float]:
        """One gradient step on a rollout of :meth:`collect`; returns the loss terms."""
        c = self.config
        adv, returns = compute_gae(
            rollout["rewards"],
            rollout["values"],
            rollout["next_values"],
            rollout["terminated"],
            rollout["dones"],
            rollout["valid"],
            c.gamma,
            c.gae_lambda,
        )
        valid = rollout["valid"].reshape(-1)
        obs = rollout["obs"].reshape(-1, self.network.obs_dim)[valid]
        auto = rollout["automata"].reshape(-1, rollout["automata"].shape[-1])[valid]
        actions = rollout["actions"].reshape(-1)[valid]
        adv, returns = adv.reshape(-1)[valid], returns.reshape(-1)[valid]
        if c.normalize_advantage and adv.numel() > 1:
            adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        lr = c.learning_rate if learning_rate is None else learning_rate
        for group in self.optimizer.param_groups:
            group["lr"] = lr
        _, logp, entropy, value = self.network.get_action_and_value(obs, auto, actions)
        policy_loss = -(adv * logp).mean()
        value_loss = ((returns - value) ** 2).mean()
        ent = entropy.mean()
        loss = policy_loss + c.vf_coef * value_loss - c.ent_coef * ent
        self.optimizer.zero_grad()
        loss.backward()
        max_norm = c.max_grad_norm if c.max_grad_norm > 0 else float("inf")
        grad_norm = nn.utils.clip_grad_norm_(self.network.parameters(), max_norm)
        self.optimizer.step()
        return {
            "policy_loss": policy_loss.item(),
            "value_loss": value_loss.item(),
            "entropy": ent.item(),
            "loss": loss.item(),
            "grad_norm": float(grad_norm),
            "learning_rate": lr,
        }

    def learn(self, total_steps: int, callback: Callback | None = None) -> list[UpdateStats]:
        """Train until :attr:`global_step` reaches ``total_steps`` (or the callback stops).

        Args:
            total_steps: the environment-step budget, counted from this agent's creation.
            callback: ``callback(agent, stats)`` after each update; ``False`` stops.

        Returns:
            The statistics of the updates made by this call.
        """
        if total_steps < 0:
            raise ValueError(f"expected total_steps >= 0, actually: {total_steps}")
        c = self.config
        out: list[UpdateStats] = []
        start = self.global_step
        while self.global_step < total_steps:
            lr = c.learning_rate
            if c.anneal_lr:
                lr *= max(0.0, 1.0 - (self.global_step - start) / max(1, total_steps - start))
            first = len(self.episodes)
            rollout = self.collect()
            losses = self.update(rollout, learning_rate=lr)
            self.num_updates += 1
            stats = UpdateStats(
                self.num_updates, self.global_step, episodes=tuple(self.episodes[first:]), **losses
            )
            out.append(stats)
            if callback is not None and callback(self, stats) is False:
                break
        return out
