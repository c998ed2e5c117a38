"""Soft actor-critic (SAC) over the product MDP for Box actions, with counterfactual experience.

Haarnoja et al. (2018, "Soft Actor-Critic Algorithms and Applications"): a squashed Gaussian
actor, twin critics with soft (Polyak) target copies, the critic target
``r + γ (1 - terminated) (min_i Q_target_i(s', a', q') - α log π(a' | s', q'))`` with
``a' ~ π(· | s', q')`` (truncated steps are bootstrapped), the actor loss
``α log π(a | s, q) - min_i Q_i(s, a, q)`` and, with ``autotune``, the temperature loss
``-log α (log π + target entropy)`` (target entropy ``-dim(A)``).

Over the product, the actor and both critics have one head per joint automaton state (the
global ids of :class:`~ldlf.rl.agents.offpolicy.ProductTasks`), built from the multi-head networks
of :mod:`ldlf.rl.agents.networks` (``shared``, ``separate``, ``flat``): the actor's heads output
the mean and log standard deviation of each action coordinate, the critics read the
observation and the action and output one value per head.  Counterfactual experience (CRM,
``counterfactual=True``) replays each stored transition in every acting automaton state
(:func:`~ldlf.rl.agents.offpolicy.relabel`, the same rule as DQN's): a minibatch of ``B``
transitions trains every critic head and every actor head on ``B x K`` samples.

Actions: the actor's ``tanh`` output lies in ``[-1, 1]``; it is stored in the replay buffer
as is and rescaled to the Box's bounds ``low + (a + 1) (high - low) / 2`` for the
environment (every bound must be finite).  Before ``learning_starts`` the actions are
uniform in the Box.  :meth:`SAC.act` with ``deterministic=True`` is the greedy policy: the
squashed mean; :meth:`SAC.policy` the same as a :class:`~ldlf.rl.agents.policy.Policy` over
product observations (``ldlf evaluate``, the evaluations of ``ldlf train``).

Seeded: the environments' first reset, the buffer sampling and the uniform warm-up actions
(one numpy generator), the weights and the policy's noise (torch generators).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import torch
from gymnasium import spaces
from torch import nn

from ldlf.errors import ConfigError
from ldlf.rl.agents.config import SACConfig
from ldlf.rl.agents.networks import QNetwork, build_network
from ldlf.rl.agents.offpolicy import ProductLearner, ReplayBuffer, relabel
from ldlf.rl.agents.policy import Observation, acting_mode
from ldlf.rl.agents.records import EpisodeRecord
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

__all__ = [
    "SAC",
    "SACConfig",
    "SACBatch",
    "SACNetwork",
    "SACProgress",
    "SACPolicy",
    "squashed_sample",
    "critic_target",
    "critic_loss",
    "actor_loss",
    "temperature_loss",
    "to_bounds",
]

#: the range of the actor's log standard deviation (cleanrl's and SB3's choice)
LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0


class SACBatch(NamedTuple):
    """A minibatch of SAC samples: ``K`` automaton states per transition.

    Attributes:
        obs, next_obs: ``[B, d]`` float tensors.
        actions: ``[B, n]`` the stored actions, in ``[-1, 1]``.
        heads, next_heads: ``[B, K]`` long, the joint states before and after.
        rewards: ``[B, K]`` float.
        terminated: ``[B, K]`` bool (no bootstrap).
    """

    obs: torch.Tensor
    next_obs: torch.Tensor
    actions: torch.Tensor
    heads: torch.Tensor
    next_heads: torch.Tensor
    rewards: torch.Tensor
    terminated: torch.Tensor


def squashed_sample(
    mean: torch.Tensor, log_std: torch.Tensor, noise: torch.Tensor
) -> tuple[torch.Tensor, torch.Tensor]:
    """``a = tanh(mean + exp(log_std) noise)`` and ``log π(a)``, summed over coordinates.

    The density of the squashed Gaussian: the Gaussian's at ``u`` minus
    ``log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u))`` (numerically stable form).

    Example:
        >>> a, logp = squashed_sample(torch.zeros(1, 1), torch.zeros(1, 1), torch.zeros(1, 1))
        >>> a.item(), round(logp.item(), 4)   # the standard normal's density at 0
        (0.0, -0.9189)
    """
    std = log_std.exp()
    u = mean + std * noise
    gauss = -0.5 * noise.pow(2) - log_std - 0.5 * math.log(2.0 * math.pi)
    correction = 2.0 * (math.log(2.0) - u - nn.functional.softplus(-2.0 * u))
    return torch.tanh(u), (gauss - correction).sum(dim=-1)


def critic_target(
    rewards: torch.Tensor,
    terminated: torch.Tensor,
    next_q1: torch.Tensor,
    next_q2: torch.Tensor,
    next_log_prob: torch.Tensor,
    gamma: float,
    alpha: float | torch.Tensor,
) -> torch.Tensor:
    """``r + γ (1 - terminated) (min(Q1', Q2') - α log π(a' | s'))`` (elementwise).

    Example:
        >>> t = torch.tensor
        >>> y = critic_target(t([1.0]), t([False]), t([2.0]), t([3.0]), t([-1.0]), 0.5, 0.1)
        >>> round(y.item(), 4)   # 1 + 0.5 (2 + 0.1)
        2.05
    """
    soft = torch.minimum(next_q1, next_q2) - alpha * next_log_prob
    return rewards + gamma * (~terminated).float() * soft


def critic_loss(q1: torch.Tensor, q2: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """The sum of both critics' mean squared errors to the (fixed) target."""
    return nn.functional.mse_loss(q1, target) + nn.functional.mse_loss(q2, target)


def actor_loss(
    q1: torch.Tensor, q2: torch.Tensor, log_prob: torch.Tensor, alpha: float | torch.Tensor
) -> torch.Tensor:
    """The mean of ``α log π(a | s) - min(Q1, Q2)(s, a)`` over the actor's samples ``a``."""
    return (alpha * log_prob - torch.minimum(q1, q2)).mean()


def temperature_loss(
    log_alpha: torch.Tensor, log_prob: torch.Tensor, target_entropy: float
) -> torch.Tensor:
    """``-log α (log π + target entropy)``, averaged (``log_prob`` is not differentiated).

    Its gradient raises α while the policy's entropy ``-log π`` is below the target.
    """
    return -(log_alpha * (log_prob.detach() + target_entropy)).mean()


def to_bounds(actions: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Actions in ``[-1, 1]`` rescaled into the Box ``[low, high]`` (-1 is ``low``, 1 ``high``).

    Example:
        >>> to_bounds(np.array([[-1.0, 0.0, 1.0]]), np.array([0, -2, 5]), np.array([1, 2, 9]))
        array([[0., 0., 9.]])
    """
    a = np.asarray(actions, dtype=np.float64)
    # a weighted mean of the bounds: exactly a bound at +-1, whatever the rounding
    out = low * (0.5 - 0.5 * a) + high * (0.5 + 0.5 * a)
    return np.clip(out, low, high)


def _heads_network(
    kind: str,
    low: np.ndarray,
    high: np.ndarray,
    outputs: int,
    num_heads: int,
    hidden: Sequence[int],
    seed: int,
) -> QNetwork:
    """``outputs`` values per automaton-state head over a vector in ``[low, high]`` (scaled)."""
    space = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
    net = build_network(
        space,
        spaces.Discrete(int(outputs)),
        [int(num_heads)],
        kind=kind,
        heads=("q",),
        hidden=hidden,
        encoding="scale",
        activation="relu",
        seed=seed,
    )
    assert isinstance(net, QNetwork)
    return net


class SACNetwork(nn.Module):
    """The multi-head actor and the twin critics (``model.pt`` is this module's state).

    Args:
        kind: the network kind of :func:`~ldlf.rl.agents.networks.build_network`.
        obs_dim, act_dim: the flattened observation and action sizes.
        num_heads: the joint automaton states.
        hidden: the hidden layer sizes of each network.
        obs_low, obs_high: the observation bounds (finite ones are scaled to ``[-1, 1]``).
        seed: seeds the weights (actor ``seed``, critics ``seed + 1`` and ``seed + 2``).

    Example:
        >>> net = SACNetwork("shared", 3, 2, 4, hidden=(8,), seed=0)
        >>> mean, log_std = net.policy(torch.zeros(5, 3), torch.tensor([0, 1, 2, 3, 0]))
        >>> mean.shape, bool((log_std >= LOG_STD_MIN).all() and (log_std <= LOG_STD_MAX).all())
        (torch.Size([5, 2]), True)
    """

    def __init__(
        self,
        kind: str,
        obs_dim: int,
        act_dim: int,
        num_heads: int,
        *,
        hidden: Sequence[int] = (64, 64),
        obs_low: np.ndarray | None = None,
        obs_high: np.ndarray | None = None,
        seed: int = 0,
    ) -> None:
        """Build the three networks (see the class docstring)."""
        super().__init__()
        self.kind, self.act_dim = kind, int(act_dim)
        low = np.full(obs_dim, -np.inf) if obs_low is None else np.asarray(obs_low, float)
        high = np.full(obs_dim, np.inf) if obs_high is None else np.asarray(obs_high, float)
        self.actor = _heads_network(kind, low, high, 2 * act_dim, num_heads, hidden, seed)
        # the critics read [observation, action]; the stored actions are already in [-1, 1]
        clow = np.concatenate([low.ravel(), -np.ones(act_dim)])
        chigh = np.concatenate([high.ravel(), np.ones(act_dim)])
        self.critic1, self.critic2 = (
            _heads_network(kind, clow, chigh, 1, num_heads, hidden, seed + i) for i in (1, 2)
        )

    @property
    def critics(self) -> tuple[QNetwork, QNetwork]:
        """The twin critics."""
        return self.critic1, self.critic2

    def policy(self, obs: torch.Tensor, head: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The mean and log standard deviation ``[B, n]`` of each sample's head."""
        out = self.actor(obs, head)
        mean, raw = out[:, : self.act_dim], out[:, self.act_dim :]
        # squash the log std smoothly into its range (no dead gradient at a clamp)
        log_std = LOG_STD_MIN + 0.5 * (LOG_STD_MAX - LOG_STD_MIN) * (torch.tanh(raw) + 1.0)
        return mean, log_std

    @staticmethod
    def value(
        critic: QNetwork, obs: torch.Tensor, actions: torch.Tensor, head: torch.Tensor
    ) -> torch.Tensor:
        """``critic``'s value ``[B]`` of ``(obs, actions)`` in each sample's head."""
        return critic(torch.cat([obs, actions], dim=1), head).squeeze(1)


class SACPolicy:
    """The policy of a live :class:`SACNetwork`: the squashed mean (greedy) or a sample.

    Args:
        network: the networks (shared, not copied).
        observe: the agent's reading of the base observations ``obs["obs"]`` -> ``[N, d]``.
        heads: the acting head of each row, from ``obs["automata"]`` -> ``[N]``.
        low, high: the Box's bounds (actions are rescaled into them).
        shape: the shape of one action.
        greedy: ``tanh`` of the mean (True), or a sample of the squashed Gaussian (False).
        seed: seeds the sampling (its own generator: acting never moves the training's).
    """

    def __init__(
        self,
        network: SACNetwork,
        observe: Callable[[np.ndarray], np.ndarray],
        heads: Callable[[np.ndarray], np.ndarray],
        low: np.ndarray,
        high: np.ndarray,
        shape: tuple[int, ...],
        *,
        greedy: bool = True,
        seed: int = 0,
    ) -> None:
        """Keep the network (see the class docstring)."""
        self.network, self.observe, self.heads = network, observe, heads
        self.low, self.high, self.shape = low, high, shape
        self.greedy = bool(greedy)
        self.generator = torch.Generator().manual_seed(int(seed))

    def act(self, obs: Observation, episode_start: np.ndarray) -> np.ndarray:
        """Actions ``[N, *shape]`` inside the Box for the rows of ``obs``."""
        x = torch.as_tensor(self.observe(obs["obs"]), dtype=torch.float32)
        h = torch.as_tensor(np.asarray(self.heads(obs["automata"]), dtype=np.int64))
        with acting_mode(self.network):
            mean, log_std = self.network.policy(x, h)
            if self.greedy:
                unit = torch.tanh(mean)
            else:
                noise = torch.randn(mean.shape, generator=self.generator)
                unit = squashed_sample(mean, log_std, noise)[0]
        out = to_bounds(unit.numpy(), self.low, self.high)
        return out.reshape((len(out), *self.shape)).astype(np.float32)


@dataclass(frozen=True)
class SACProgress:
    """What :meth:`SAC.learn` reports every ``log_every`` steps.

    Attributes:
        step: environment steps so far.
        episodes: episodes finished so far.
        success_rate: over the last 100 training episodes (nan before any).
        alpha: the current temperature.
        critic_loss, actor_loss: their means since the last report (nan before learning).
        cpu_seconds: process CPU time spent in ``learn``.
        update: gradient steps so far.
    """

    step: int
    episodes: int
    success_rate: float
    alpha: float
    critic_loss: float
    actor_loss: float
    cpu_seconds: float
    update: int = 0

    def progress(self) -> str:
        """The learner's part of a progress line."""
        return f"alpha {self.alpha:.3f}  critic {self.critic_loss:.4f}  actor {self.actor_loss:.4f}"


class SAC(ProductLearner[SACProgress]):
    """Soft actor-critic over one or several product tasks with Box actions (module docstring).

    Args:
        tasks: one batched product task or several (see
            :class:`~ldlf.rl.agents.offpolicy.ProductTasks`), with a bounded Box action space.
        config: the settings.
        network: the network kind, ``"shared"``, ``"separate"`` or ``"flat"``.
        hidden: the hidden layer sizes of the actor and of each critic.
        seed: seeds the first resets, the weights, the buffer sampling and the policy noise.
        start_letters: passed to :class:`~ldlf.rl.agents.offpolicy.ProductTasks`.

    Raises:
        ConfigError: a task without a Box action space, or with an unbounded one.
    """

    def __init__(
        self,
        tasks: VectorTemporalGoalWrapper | Sequence[VectorTemporalGoalWrapper],
        config: SACConfig | None = None,
        *,
        network: str = "shared",
        hidden: Sequence[int] = (64, 64),
        seed: int = 0,
        start_letters: Sequence[int] | None = None,
    ) -> None:
        """Build the networks, the optimisers, the buffer and reset the tasks."""
        self.config = c = SACConfig() if config is None else config
        super().__init__(tasks, seed=seed, start_letters=start_letters, action_kind=spaces.Box)
        box = self.product.action_space
        assert isinstance(box, spaces.Box)  # ProductTasks checked it
        self.low = np.asarray(box.low, dtype=np.float64).ravel()
        self.high = np.asarray(box.high, dtype=np.float64).ravel()
        if not (np.isfinite(self.low).all() and np.isfinite(self.high).all()):
            raise ConfigError(
                f"expected a Box action space with finite bounds, actually: low {self.low.tolist()}"
                f", high {self.high.tolist()}"
            )
        self.action_shape = tuple(box.shape)
        act_dim = len(self.low)
        space = self.product.tasks[0].single_observation_space["obs"]  # type: ignore[index]
        obs_dim = int(np.prod(space.shape))
        self.network = SACNetwork(
            network,
            obs_dim,
            act_dim,
            self.product.num_states,
            hidden=tuple(hidden),
            obs_low=np.asarray(space.low, float).ravel(),
            obs_high=np.asarray(space.high, float).ravel(),
            seed=self.seed,
        )
        self.targets = tuple(copy.deepcopy(q) for q in self.network.critics)
        for t in self.targets:
            t.requires_grad_(False)
        net = self.network
        self.actor_optimizer = torch.optim.Adam(net.actor.parameters(), lr=c.learning_rate)
        critic_params = [*net.critic1.parameters(), *net.critic2.parameters()]
        self.critic_optimizer = torch.optim.Adam(critic_params, lr=c.learning_rate)
        self.log_alpha = torch.tensor(math.log(c.init_alpha), requires_grad=c.autotune)
        self.alpha_optimizer = torch.optim.Adam([self.log_alpha], lr=c.learning_rate)
        self.target_entropy = -float(act_dim) if c.target_entropy is None else c.target_entropy
        self.generator = torch.Generator().manual_seed(self.seed)
        self.buffer = ReplayBuffer(c.buffer_size, obs_dim, (act_dim,), np.float32)
        self._owed = 0  # environment steps not yet paid with gradient steps
        self._losses: list[tuple[float, float]] = []
        self.reset_tasks()

    @property
    def alpha(self) -> float:
        """The current temperature."""
        return float(self.log_alpha.exp().item())

    def observe(self, obs: np.ndarray) -> np.ndarray:
        """Observations as float32 rows ``[N, d]``."""
        obs = np.asarray(obs, np.float32)
        return obs.reshape(len(obs), -1)

    def _noise(self, shape: tuple[int, ...]) -> torch.Tensor:
        return torch.randn(shape, generator=self.generator)

    def sample(self, obs: torch.Tensor, heads: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Actions in ``[-1, 1]`` sampled from each sample's head, with their log density."""
        mean, log_std = self.network.policy(obs, heads)
        return squashed_sample(mean, log_std, self._noise(tuple(mean.shape)))

    def act(self, obs: np.ndarray, heads: np.ndarray, deterministic: bool = False) -> np.ndarray:
        """Actions in the Box's bounds for observations ``[N, d]`` in joint states ``[N]``.

        ``deterministic``: the greedy policy, the squashed mean of each head.
        """
        return (
            to_bounds(self.act_unit(obs, heads, deterministic), self.low, self.high)
            .reshape((len(heads), *self.action_shape))
            .astype(np.float32)
        )

    def policy(self, greedy: bool = True, seed: int = 0, task: int = 0) -> SACPolicy:
        """The policy of the live networks on task ``task`` (see :mod:`ldlf.rl.agents.policy`).

        ``greedy=True``: the squashed mean of the acting head (the figure reported);
        ``False``: a sample of it, as in training.
        """
        return SACPolicy(
            self.network,
            self.observe,
            lambda automata: self.product.global_ids(task, automata),
            self.low,
            self.high,
            self.action_shape,
            greedy=greedy,
            seed=seed,
        )

    def act_unit(self, obs: np.ndarray, heads: np.ndarray, deterministic: bool) -> np.ndarray:
        """The policy's actions in ``[-1, 1]`` ``[N, n]`` (before rescaling to the Box)."""
        with torch.no_grad():
            x, h = torch.as_tensor(obs, dtype=torch.float32), torch.as_tensor(heads)
            if deterministic:
                return torch.tanh(self.network.policy(x, h)[0]).numpy()
            return self.sample(x, h)[0].numpy()

    def batch(self, idx: np.ndarray) -> SACBatch:
        """The SAC samples of stored transitions ``idx`` (all acting states with CRM)."""
        b = self.buffer
        r = relabel(self.product, b, idx, self.config.counterfactual)
        return SACBatch(
            torch.from_numpy(b.obs[idx]),
            torch.from_numpy(b.next_obs[idx]),
            torch.from_numpy(b.actions[idx]),
            torch.from_numpy(r.heads),
            torch.from_numpy(r.next_heads),
            torch.from_numpy(r.rewards),
            torch.from_numpy(r.terminated),
        )

    def critic_losses(self, batch: SACBatch) -> torch.Tensor:
        """The twin critics' loss on a batch (one draw of the next actions).

        The target is taken in every head of the batch (``[B, K]``): observation rows are
        repeated ``K`` times.
        """
        net, c = self.network, self.config
        bsz, k = batch.heads.shape
        alpha = self.log_alpha.exp().detach()
        heads, next_heads = batch.heads.reshape(-1), batch.next_heads.reshape(-1)
        with torch.no_grad():
            nxt = batch.next_obs.repeat_interleave(k, dim=0)
            a2, logp2 = self.sample(nxt, next_heads)
            t1, t2 = (net.value(t, nxt, a2, next_heads).view(bsz, k) for t in self.targets)
            y = critic_target(
                batch.rewards, batch.terminated, t1, t2, logp2.view(bsz, k), c.gamma, alpha
            )
        obs = batch.obs.repeat_interleave(k, dim=0)
        act = batch.actions.repeat_interleave(k, dim=0)
        q1, q2 = (net.value(q, obs, act, heads).view(bsz, k) for q in net.critics)
        return critic_loss(q1, q2, y)

    def policy_losses(self, batch: SACBatch) -> tuple[torch.Tensor, torch.Tensor]:
        """The actor's and the temperature's loss on a batch (one draw of the actions).

        The actor acts in every head of the batch (``[B, K]``).
        """
        net = self.network
        k = batch.heads.shape[1]
        heads = batch.heads.reshape(-1)
        obs = batch.obs.repeat_interleave(k, dim=0)
        a, logp = self.sample(obs, heads)
        p1, p2 = (net.value(q, obs, a, heads) for q in net.critics)
        aloss = actor_loss(p1, p2, logp, self.log_alpha.exp().detach())
        return aloss, temperature_loss(self.log_alpha, logp, self.target_entropy)

    def train_step(self) -> tuple[float, float]:
        """One gradient step of the critics, then of the actor and the temperature.

        Returns the critic's and the actor's loss.
        """
        c = self.config
        batch = self.batch(self.buffer.sample(self.rng, c.batch_size))
        closs = self.critic_losses(batch)
        self.critic_optimizer.zero_grad()
        closs.backward()
        self.critic_optimizer.step()
        # after the critics' step: the actor climbs the updated critics (its loss also
        # leaves gradients on the critics' weights; their next zero_grad drops them)
        aloss, tloss = self.policy_losses(batch)
        self.actor_optimizer.zero_grad()
        aloss.backward()
        self.actor_optimizer.step()
        if c.autotune:
            self.alpha_optimizer.zero_grad()
            tloss.backward()
            self.alpha_optimizer.step()
        with torch.no_grad():
            for online, target in zip(self.network.critics, self.targets, strict=True):
                for p, tp in zip(online.parameters(), target.parameters(), strict=True):
                    tp.lerp_(p, c.tau)
        self.num_updates += 1
        return float(closs.item()), float(aloss.item())

    def _step(self, ended: list[EpisodeRecord]) -> None:
        """One vector step of every task, into the buffer, then the scheduled updates."""
        c = self.config
        for t in range(len(self.product.tasks)):
            x, q, _ = self._state[t]
            if self.global_step < c.learning_starts:
                unit = self.rng.uniform(-1.0, 1.0, size=(len(q), len(self.low)))
            else:
                unit = self.act_unit(x, q, deterministic=False)
            unit = unit.astype(np.float32)
            env_actions = to_bounds(unit, self.low, self.high).astype(np.float32)
            st = self.advance(t, env_actions.reshape((len(q), *self.action_shape)), ended)
            self.buffer.add_step(st, actions=unit)
        if self.global_step >= c.learning_starts and self.buffer.size > 0:
            self._owed += sum(w.num_envs for w in self.product.tasks)
            while self._owed >= c.train_freq:
                self._owed -= c.train_freq
                self._losses.append(self.train_step())

    def report(self, cpu_seconds: float) -> SACProgress:
        """The progress record of now (the losses: means since the last report)."""
        cl, al = np.mean(self._losses, axis=0) if self._losses else (float("nan"),) * 2
        self._losses = []
        return SACProgress(
            self.global_step,
            len(self.episodes),
            self.success_rate(),
            self.alpha,
            float(cl),
            float(al),
            cpu_seconds,
            self.num_updates,
        )
