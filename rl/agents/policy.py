"""Acting without learning: the greedy (or behaviour) policy of a trained agent.

Every trainer that ``ldlf train`` runs offers ``agent.policy(greedy=True, seed=0) ->``
:class:`Policy`: an object that maps a *batch* of product observations (the
``{"obs": [N, ...], "automata": [N, m]}`` of a vector of
:class:`~ldlf.rl.wrapper.TemporalGoalWrapper` environments, or of the batched
:class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper`) to ``N`` actions.  It acts on the
agent's *live* weights or tables (no copy: a policy taken during training follows the
learning) but owns its random generator, so that acting never moves the training's draws:
a run evaluated along the way learns exactly what it learns unevaluated.

``greedy=True`` is the figure the project reports (greedy evaluation success): A2C/PPO
take the most probable action of the current automaton state's head, DQN the action of
the largest Q of the acting head, tabular Q the largest entry of its table (ties broken at
random by the policy's seeded generator, as in training), HRM the greedy option of the
automaton state, then that option's greedy action.  ``greedy=False`` is the behaviour
policy of training: A2C/PPO sample their softmax, the Q-learners act ε-greedily with the
final ε of their schedule.

Policies may remember things within an episode (HRM: the running option), so
:meth:`Policy.act` is told which rows start a new episode (``episode_start``, as
Stable-Baselines3's ``predict`` for recurrent policies).

Example:
    >>> import torch; torch.set_num_threads(1)
    >>> from ldlf.rl.agents.networks import make_network
    >>> net = make_network("shared", obs_dim=2, num_actions=3, nvec=[2], seed=0)
    >>> pi = ActorCriticPolicy(net, lambda o: (torch.as_tensor(o["obs"]).float(),
    ...                                        torch.as_tensor(o["automata"]).long()))
    >>> obs = {"obs": np.zeros((4, 2), np.float32), "automata": np.zeros((4, 1), np.int64)}
    >>> a = pi.act(obs, np.ones(4, bool)); a.shape, bool((a == a[0]).all())
    ((4,), True)
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any, Protocol, runtime_checkable

import numpy as np
import torch
from torch import nn

__all__ = [
    "Policy",
    "ActorCriticPolicy",
    "QNetworkPolicy",
    "QTablePolicy",
    "acting_mode",
    "random_argmax",
]

#: a batch of product observations: ``{"obs": [N, ...], "automata": [N, m]}``
Observation = Mapping[str, Any]


@runtime_checkable
class Policy(Protocol):
    """``act(obs, episode_start) -> actions [N]`` on a batch of product observations.

    Attributes:
        greedy: True for the greedy policy, False for the behaviour policy of training.
    """

    greedy: bool

    def act(self, obs: Observation, episode_start: np.ndarray) -> np.ndarray:
        """The actions of the ``N`` rows of ``obs``.

        Args:
            obs: the batch (``{"obs", "automata"}``, as the product environments give it).
            episode_start: ``[N]`` bool, the rows whose observation is an episode's first.
        """
        ...


@contextmanager
def acting_mode(network: nn.Module) -> Iterator[None]:
    """``network`` in evaluation mode without gradients, its training mode restored after.

    Layers that learn statistics in training mode (e.g. a running observation
    normalisation) leave them untouched while a policy acts.
    """
    was = network.training
    network.eval()
    try:
        with torch.no_grad():
            yield
    finally:
        network.train(was)


def random_argmax(values: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The index of the largest value of each row ``[N, A]``, ties broken uniformly by ``rng``.

    Example:
        >>> rng = np.random.default_rng(0)
        >>> random_argmax(np.array([[0.0, 2.0, 1.0], [1.0, 1.0, 1.0]]), rng)[0]
        np.int64(1)
    """
    v = np.asarray(values, dtype=np.float64)
    best = v == v.max(axis=1, keepdims=True)
    # a uniform key per entry, only the best ones eligible: argmax picks one of them
    key = np.where(best, rng.random(v.shape), -1.0)
    return np.argmax(key, axis=1)


class ActorCriticPolicy:
    """The policy of an :class:`~ldlf.rl.agents.networks.ActorCritic` (A2C, PPO).

    Args:
        network: the actor-critic (its logits per automaton state's head).
        tensors: ``tensors(obs) -> (x, automata)``, the agent's reading of a batch.
        greedy: the most probable action (True) or a sample of the softmax (False).
        seed: seeds the sampling.
    """

    def __init__(
        self,
        network: nn.Module,
        tensors: Callable[[Observation], tuple[torch.Tensor, torch.Tensor]],
        *,
        greedy: bool = True,
        seed: int = 0,
    ) -> None:
        """Keep the network (shared, not copied)."""
        self.network, self.tensors, self.greedy = network, tensors, bool(greedy)
        self.generator = torch.Generator().manual_seed(int(seed))

    def act(self, obs: Observation, episode_start: np.ndarray) -> np.ndarray:
        """Argmax (or a sample) of the logits of each row's automaton-state head."""
        x, q = self.tensors(obs)
        with acting_mode(self.network):
            logits = self.network(x, q)[0]
            if self.greedy:
                return logits.argmax(dim=1).numpy()
            probs = torch.softmax(logits, dim=1)
            return torch.multinomial(probs, 1, generator=self.generator).squeeze(1).numpy()


class QNetworkPolicy:
    """The policy of a multi-head Q-network (DQN): argmax Q of the acting head.

    Args:
        network: ``network(x, heads) -> Q [N, A]``.
        observe: the agent's reading of the base observations ``obs["obs"]`` -> ``[N, d]``.
        heads: the acting head of each row, from ``obs["automata"]`` -> ``[N]``.
        greedy: argmax (True), or ε-greedy with ``epsilon`` (False).
        epsilon: the exploration rate of the behaviour policy.
        seed: seeds the exploration.
    """

    def __init__(
        self,
        network: nn.Module,
        observe: Callable[[np.ndarray], np.ndarray],
        heads: Callable[[np.ndarray], np.ndarray],
        *,
        greedy: bool = True,
        epsilon: float = 0.0,
        seed: int = 0,
    ) -> None:
        """Keep the network (shared, not copied)."""
        self.network, self.observe, self.heads = network, observe, heads
        self.greedy, self.epsilon = bool(greedy), float(epsilon)
        self.rng = np.random.default_rng(int(seed))

    def act(self, obs: Observation, episode_start: np.ndarray) -> np.ndarray:
        """Argmax Q of each row's head (ε-greedy unless greedy)."""
        x = torch.from_numpy(np.ascontiguousarray(self.observe(obs["obs"])))
        h = torch.from_numpy(np.asarray(self.heads(obs["automata"]), dtype=np.int64))
        with acting_mode(self.network):
            q = self.network(x, h)
        best = q.argmax(dim=1).numpy()
        return _explore(best, q.shape[1], 0.0 if self.greedy else self.epsilon, self.rng)


class QTablePolicy:
    """The policy of a Q-table ``Q[s, q, a]`` (tabular Q): the largest entry, ties at random.

    Args:
        table: the live table ``[S, Q, A]`` (shared, not copied).
        observe: the table index of each base observation, ``obs["obs"]`` -> ``[N]``.
        heads: the joint automaton state of each row, ``obs["automata"]`` -> ``[N]``.
        greedy: greedy (True), or ε-greedy with ``epsilon`` (False).
        epsilon: the exploration rate of the behaviour policy.
        seed: seeds the tie-breaking and the exploration.
    """

    def __init__(
        self,
        table: np.ndarray,
        observe: Callable[[np.ndarray], np.ndarray],
        heads: Callable[[np.ndarray], np.ndarray],
        *,
        greedy: bool = True,
        epsilon: float = 0.0,
        seed: int = 0,
    ) -> None:
        """Keep the table (shared, not copied)."""
        self.table, self.observe, self.heads = table, observe, heads
        self.greedy, self.epsilon = bool(greedy), float(epsilon)
        self.rng = np.random.default_rng(int(seed))

    def act(self, obs: Observation, episode_start: np.ndarray) -> np.ndarray:
        """The best action of each row's table entry (ε-greedy unless greedy)."""
        values = self.table[self.observe(obs["obs"]), self.heads(obs["automata"])]
        best = random_argmax(values, self.rng)
        return _explore(best, values.shape[1], 0.0 if self.greedy else self.epsilon, self.rng)


def _explore(
    best: np.ndarray, num_actions: int, epsilon: float, rng: np.random.Generator
) -> np.ndarray:
    if epsilon <= 0.0:
        return np.asarray(best, dtype=np.int64)
    explore = rng.random(len(best)) < epsilon
    return np.where(explore, rng.integers(0, num_actions, size=len(best)), best).astype(np.int64)
