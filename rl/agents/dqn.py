"""DQN over the product MDP, with or without counterfactual experience (CRM).

A replay buffer, a target network and one Q-head per automaton state.  The loop follows
Mnih et al. (2015) as cleanrl's ``dqn.py`` writes it: ε-greedy actions (ε decays linearly
from ``epsilon_start`` to ``epsilon_end`` over the first ``exploration_steps`` environment
steps, whatever the budget), every vector step's transitions into a replay buffer, from
``learning_starts`` on a gradient step per ``train_freq`` environment steps (counted over
every sub-environment, so the replay ratio does not depend on the number of envs) on a uniform
minibatch, and the target network copied from the online one every ``target_update``
environment steps.  The loss (:func:`dqn_loss`) is the Huber loss between ``Q(s, q, a)``
and ``r + γ (1 - terminated) max_b Q_target(s', q', b)`` (``double``: the online network
picks ``b``, Van Hasselt et al. 2016); truncated steps are bootstrapped.

The buffer stores environment transitions with their letter column and base reward, so
that with ``counterfactual=True`` each sampled transition is replayed in *every* acting
automaton state at training time (:class:`~ldlf.rl.counterfactual.Counterfactual`): a minibatch
of ``B`` transitions is ``B x K`` Q-learning samples, the reward-machine papers' CRM for
deep Q-learning.  The heads are the global joint-state ids of
:class:`~ldlf.rl.agents.offpolicy.ProductTasks`; the networks are the
:class:`~ldlf.rl.agents.networks.QNetwork` of :mod:`ldlf.rl.agents.networks` (shared,
separate, flat), their input encoder chosen from the observation space (``encoding="auto"``,
:mod:`ldlf.rl.agents.encoders`).

The defaults are tuned by measurement on the Sapientino maps
(``examples/train/dqn_crm.py``, README "Learning from the automaton: off-policy").  Three
settings decide whether DQN learns there at all:

* ``gamma = 0.9`` (not 0.99): turning in place costs a factor γ, so with γ = 0.99 the values
  of "turn" and "move" differ by 1 % and approximation error flips the greedy choice into
  loops -- measured: two colours reached 0.9 at 37k steps with 0.99 and collapsed to 0.01
  (99 % of the episodes truncated after 400 steps); with 0.9 it stays at 0.97--1.0;
* the one-hot input of the grid (``encoding="auto"`` on Sapientino's ``GridBox``, or
  ``"onehot"``): the raw scaled ``(x, y)`` never reached 0.9 on two colours;
* ε over a fixed ``exploration_steps`` (a fraction of the budget made a bigger budget learn
  later: 200k steps of near-random play for a 1M budget).

``exploration = "count"`` adds a count bonus over (automaton state, position cell) to every
Q-learning sample's reward, each counterfactual sample reading the count of its own next
automaton state (:mod:`ldlf.rl.agents.exploration`); the default ``"epsilon"`` is ε-greedy alone.

Seeded: the environments' first reset, the buffer sampling and ε draws (one numpy
generator), the weights (:func:`q_network_for` with ``seed``).
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import torch
from gymnasium import spaces
from torch import nn

from ldlf.rl.agents.config import DQNConfig
from ldlf.rl.agents.encoders import flatten
from ldlf.rl.agents.exploration import CountBonus
from ldlf.rl.agents.networks import QNetwork, build_network
from ldlf.rl.agents.offpolicy import ProductLearner, ReplayBuffer, relabel
from ldlf.rl.agents.policy import QNetworkPolicy
from ldlf.rl.agents.records import EpisodeRecord
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

__all__ = [
    "DQNConfig",
    "DQN",
    "DQNProgress",
    "ReplayBuffer",
    "QBatch",
    "dqn_loss",
    "q_network_for",
]


def q_network_for(
    obs_space: spaces.Space[Any],
    num_actions: int,
    num_heads: int,
    config: DQNConfig,
    *,
    kind: str = "shared",
    hidden: Sequence[int] = (64, 64),
    seed: int | None = None,
) -> QNetwork:
    """The Q-network of a DQN: ``num_heads`` heads over ``obs_space`` (the product's ``"obs"``).

    The encoding and normalisation are ``config``'s; the heads are the global joint ids of
    :class:`~ldlf.rl.agents.offpolicy.ProductTasks` (``num_heads = ProductTasks.num_states``).
    ``seed`` seeds the weights without touching the global torch generator.

    Example:
        >>> net = q_network_for(spaces.Box(0, 1, (2,)), 5, 3, DQNConfig(), seed=0)
        >>> net.kind, net.num_heads, net.encoder.describe()
        ('shared', 3, 'scale(2)')
    """
    net = build_network(
        obs_space,
        spaces.Discrete(int(num_actions)),
        [int(num_heads)],
        kind=kind,
        heads=("q",),
        hidden=hidden,
        encoding=config.encoding,
        normalize=config.normalize_obs,
        activation="relu",
        seed=seed,
    )
    assert isinstance(net, QNetwork)
    return net


class QBatch(NamedTuple):
    """A minibatch of Q-learning samples: ``K`` automaton states per transition.

    Attributes:
        obs, next_obs: ``[B, d]`` float tensors.
        actions: ``[B]`` long.
        heads, next_heads: ``[B, K]`` long, the joint state before and after.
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


def dqn_loss(
    online: QNetwork, target: QNetwork, batch: QBatch, gamma: float, double: bool = True
) -> tuple[torch.Tensor, torch.Tensor]:
    """The Huber loss of a batch and the online values ``Q(s, q_k, a)`` ``[B, K]``.

    Example:
        >>> net = q_network_for(spaces.Box(-1, 1, (2,)), 3, 2, DQNConfig(), hidden=(4,), seed=0)
        >>> z = torch.zeros(1, 2)
        >>> b = QBatch(z, z, torch.tensor([1]), torch.tensor([[0]]), torch.tensor([[1]]),
        ...            torch.tensor([[1.0]]), torch.tensor([[True]]))
        >>> loss, q = dqn_loss(net, net, b, 0.9)
        >>> bool(torch.isclose(loss, torch.nn.functional.smooth_l1_loss(q, b.rewards)))
        True
    """
    q_all = online.values(batch.obs, batch.heads)  # [B, K, A]
    k = batch.heads.shape[1]
    act = batch.actions.long().view(-1, 1, 1).expand(-1, k, 1)
    q = q_all.gather(2, act).squeeze(2)
    with torch.no_grad():
        nxt = target.values(batch.next_obs, batch.next_heads)  # [B, K, A]
        if double:
            pick = online.values(batch.next_obs, batch.next_heads).argmax(dim=2, keepdim=True)
            best = nxt.gather(2, pick).squeeze(2)
        else:
            best = nxt.max(dim=2).values
        y = batch.rewards + gamma * (~batch.terminated).float() * best
    return nn.functional.smooth_l1_loss(q, y), q


@dataclass(frozen=True)
class DQNProgress:
    """What :meth:`DQN.learn` reports every ``log_every`` steps.

    Attributes:
        step: environment steps so far.
        episodes: episodes finished so far.
        success_rate: over the last 100 episodes (nan before any).
        epsilon: the current ε.
        loss: the mean loss since the last report (nan before learning starts).
        cpu_seconds: process CPU time spent in ``learn``.
        update: gradient steps so far.
    """

    step: int
    episodes: int
    success_rate: float
    epsilon: float
    loss: float
    cpu_seconds: float
    update: int = 0

    def progress(self) -> str:
        """The learner's part of a progress line."""
        return f"epsilon {self.epsilon:.3f}  loss {self.loss:.4f}"


class DQN(ProductLearner[DQNProgress]):
    """Deep Q-learning over one or several product tasks (see the module docstring).

    Args:
        tasks: one batched product task or several (see
            :class:`~ldlf.rl.agents.offpolicy.ProductTasks`).
        config: the settings.
        network: the Q-network kind, ``"shared"``, ``"separate"`` or ``"flat"``.
        hidden: its hidden layer sizes.
        seed: seeds the first resets, the weights, the buffer sampling and the ε draws.
        start_letters: passed to :class:`~ldlf.rl.agents.offpolicy.ProductTasks`.

    Example:
        >>> import torch; torch.set_num_threads(1)
        >>> from ldlf.rl.envs import SapientinoVectorEnv, order_formula
        >>> from ldlf.rl.labelers import IndexLabeler
        >>> base = SapientinoVectorEnv(4, max_episode_steps=50)
        >>> env = VectorTemporalGoalWrapper(base, [(order_formula(base.colors), 1.0)],
        ...                                 IndexLabeler("beep_color_index", base.map_colors))
        >>> agent = DQN(env, DQNConfig(learning_starts=64, batch_size=8), seed=0)
        >>> agent.learn(400)[-1].step, agent.network.kind, agent.network.num_heads
        (400, 'shared', 4)
    """

    def __init__(
        self,
        tasks: VectorTemporalGoalWrapper | Sequence[VectorTemporalGoalWrapper],
        config: DQNConfig | None = None,
        *,
        network: str = "shared",
        hidden: Sequence[int] = (64, 64),
        seed: int = 0,
        start_letters: Sequence[int] | None = (0,),
    ) -> None:
        """Build the networks, the buffer and reset the tasks."""
        self.config = c = DQNConfig() if config is None else config
        super().__init__(tasks, seed=seed, start_letters=start_letters)
        self._obs_space = self.product.tasks[0].single_observation_space["obs"]  # type: ignore[index]
        self.network = q_network_for(
            self._obs_space,
            self.product.num_actions,
            self.product.num_states,
            c,
            kind=network,
            hidden=hidden,
            seed=self.seed,
        )
        self.target = copy.deepcopy(self.network)
        for p in self.target.parameters():
            p.requires_grad_(False)
        self.optimizer = torch.optim.Adam(self.network.parameters(), lr=c.learning_rate)
        self.buffer = ReplayBuffer(c.buffer_size, self.network.obs_dim)
        self.bonus: CountBonus | None = None
        if c.exploration == "count":
            self.bonus = CountBonus.for_space(
                self._obs_space,
                self.product.num_states,
                beta=c.bonus_beta,
                cell=c.bonus_cell,
            )
        self._since_target = 0
        self._owed = 0  # environment steps not yet paid with gradient steps
        self._losses: list[float] = []
        self.reset_tasks()

    def observe(self, obs: Any) -> np.ndarray:
        """Observations as raw flat float32 rows ``[N, d]`` (see ``encoders.flatten``)."""
        return flatten(self._obs_space, obs)

    @property
    def epsilon(self) -> float:
        """The current ε of the linear schedule."""
        c = self.config
        frac = min(1.0, self.global_step / max(1, c.exploration_steps))
        return c.epsilon_start + frac * (c.epsilon_end - c.epsilon_start)

    def act(self, obs: np.ndarray, heads: np.ndarray, epsilon: float) -> np.ndarray:
        """ε-greedy actions for observations ``[N, d]`` in joint states ``[N]``."""
        x = torch.from_numpy(obs)
        self.network.observe(x)  # running statistics, if the encoder keeps any
        with torch.no_grad():
            q = self.network(x, torch.from_numpy(heads))
        best = q.argmax(dim=1).numpy()
        explore = self.rng.random(len(best)) < epsilon
        return np.where(explore, self.rng.integers(0, q.shape[1], size=len(best)), best)

    def policy(self, greedy: bool = True, seed: int = 0, task: int = 0) -> QNetworkPolicy:
        """The policy of the live network on task ``task``: argmax Q of the acting head.

        ``greedy=False``: ε-greedy with the schedule's final ``epsilon_end``.  See
        :mod:`ldlf.rl.agents.policy`.
        """
        return QNetworkPolicy(
            self.network,
            self.observe,
            lambda automata: self.product.global_ids(task, automata),
            greedy=greedy,
            epsilon=self.config.epsilon_end,
            seed=seed,
        )

    def batch(self, idx: np.ndarray) -> QBatch:
        """The Q-learning samples of stored transitions ``idx`` (all acting states with CRM)."""
        b = self.buffer
        r = relabel(self.product, b, idx, self.config.counterfactual)
        rewards = r.rewards
        if self.bonus is not None:
            rewards = rewards + self.bonus.bonus(r.next_heads, b.next_obs[idx], r.terminated)
        return QBatch(
            torch.from_numpy(b.obs[idx]),
            torch.from_numpy(b.next_obs[idx]),
            torch.from_numpy(b.actions[idx]),
            torch.from_numpy(r.heads),
            torch.from_numpy(r.next_heads),
            torch.from_numpy(rewards),
            torch.from_numpy(r.terminated),
        )

    def train_step(self) -> float:
        """One gradient step on a uniform minibatch; returns the loss."""
        c = self.config
        batch = self.batch(self.buffer.sample(self.rng, c.batch_size))
        loss, _ = dqn_loss(self.network, self.target, batch, c.gamma, c.double)
        self.optimizer.zero_grad()
        loss.backward()
        if c.max_grad_norm > 0:
            nn.utils.clip_grad_norm_(self.network.parameters(), c.max_grad_norm)
        self.optimizer.step()
        self.num_updates += 1
        return float(loss.item())

    def _step(self, ended: list[EpisodeRecord]) -> None:
        """One vector step of every task, into the buffer, then the scheduled updates."""
        c = self.config
        eps = self.epsilon
        for t in range(len(self.product.tasks)):
            x, q, _ = self._state[t]
            st = self.advance(t, self.act(x, q, eps), ended)
            self._since_target += self.buffer.add_step(st)
            if self.bonus is not None and st.valid.any():
                self.bonus.update(st.next_heads[st.valid], st.next_obs[st.valid])
        if self.global_step >= c.learning_starts:
            self._owed += sum(w.num_envs for w in self.product.tasks)
            while self._owed >= c.train_freq:
                self._owed -= c.train_freq
                self._losses.append(self.train_step())
        if self._since_target >= c.target_update:
            self._since_target = 0
            self.target.load_state_dict(self.network.state_dict())

    def report(self, cpu_seconds: float) -> DQNProgress:
        """The progress record of now (the loss: mean since the last report)."""
        loss = float(np.mean(self._losses)) if self._losses else float("nan")
        self._losses = []
        return DQNProgress(
            self.global_step,
            len(self.episodes),
            self.success_rate(),
            self.epsilon,
            loss,
            cpu_seconds,
            self.num_updates,
        )

    def learn(
        self,
        total_steps: int,
        callback: Callable[[Any, DQNProgress], bool | None] | None = None,
        log_every: int | None = None,
    ) -> list[DQNProgress]:
        """Train until :attr:`global_step` reaches ``total_steps``.

        ``callback(agent, progress)`` every ``log_every`` steps (default
        :attr:`report_every`) and at the end (returning False stops).
        """
        return super().learn(total_steps, callback, log_every)
