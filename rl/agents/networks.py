"""Actor-critic networks over the product observation ``{"obs": x, "automata": q}``.

The seed paper ("Policy Network for Non-Markovian Reinforcement Learning", Sec. 3.2 and 4)
keeps one *expert* per automaton state instead of feeding the automaton state to one
network as "just another input".  Three kinds are built here, all with the same interface
(:class:`ActorCritic`):

* ``"separate"`` -- :class:`SeparateExperts`: one independent MLP actor and one independent
  MLP critic per head (the paper's baseline); a sample's forward pass and gradient touch only
  the weights of its own head.
* ``"shared"`` -- :class:`SharedTrunk`: an actor trunk and a critic trunk shared by all
  automaton states, ending in one linear actor head and one linear critic head per head
  (the paper's "unified" networks: all non-output layers shared).
* ``"flat"`` -- :class:`FlatActorCritic`: the plain baseline, one actor and one critic MLP
  whose input is the observation concatenated with the one-hot automaton states.

Heads: by default one per *joint* automaton state, ``joint_index(q, nvec)`` in
``0..prod(nvec)-1`` (for one goal, one per state of its DFA).  ``head_goals`` restricts the
head index to the joint state of some goals; the others' states are then one-hot
concatenated to the input, so the networks still see the whole product state.  Per-sample
heads are chosen with a gather of the head weights (:class:`HeadLinear`), batched.

Inputs: ``obs`` is a float tensor ``[B, obs_dim]`` (the flattened base observation), scaled
to ``[-1, 1]`` per coordinate when the observation space has finite bounds; ``automata`` is
an integer tensor ``[B, m]``.  Weights use orthogonal initialisation (:func:`layer_init`,
cleanrl's: gain ``sqrt(2)`` for hidden layers, 0.01 for the policy output, 1 for the value).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, Literal

import numpy as np
import torch
from torch import nn
from torch.distributions import Categorical

from ldlf.errors import ConfigError
from ldlf.rl.agents.config import NETWORK_KINDS  # the accepted ``kind`` values of make_network

__all__ = [
    "ActorCritic",
    "SeparateExperts",
    "SharedTrunk",
    "FlatActorCritic",
    "HeadLinear",
    "HeadIndexer",
    "layer_init",
    "make_network",
    "NETWORK_KINDS",
    "NetworkKind",
]

NetworkKind = Literal["separate", "shared", "flat"]


def layer_init(layer: nn.Linear, std: float = math.sqrt(2.0), bias: float = 0.0) -> nn.Linear:
    """Orthogonal weights with gain ``std`` and constant bias (cleanrl's ``layer_init``).

    Example:
        >>> lin = layer_init(nn.Linear(3, 2), std=1.0)
        >>> torch.allclose(lin.weight @ lin.weight.T, torch.eye(2), atol=1e-6)
        True
    """
    nn.init.orthogonal_(layer.weight, std)
    nn.init.constant_(layer.bias, bias)
    return layer


class HeadLinear(nn.Module):
    """``num_heads`` independent linear layers; sample ``b`` goes through head ``idx[b]``.

    Two batched strategies, chosen by size, with the same result: when the heads are small
    together (``num_heads * out_features <= all_heads_limit``) one matrix product computes
    every head for every sample and ``gather`` picks each sample's slice (a few dense
    kernels, fast for the automata of a handful of states); otherwise each sample's head
    weights are gathered (``weight[idx]``) and applied with one batched product, so memory
    and time do not grow with ``num_heads``.  Either way the gradient of a sample reaches
    only its own head (the unselected slices get zero gradient).  Each head is initialised
    like :func:`layer_init` (orthogonal with gain ``std``).

    Args:
        in_features: input size.
        out_features: output size.
        num_heads: number of heads (>= 1).
        std: orthogonal-init gain of every head.
        all_heads_limit: compute all heads at once up to this many outputs in total.

    Example:
        >>> lin = HeadLinear(3, 2, num_heads=4)
        >>> lin(torch.ones(5, 3), torch.tensor([0, 1, 2, 3, 0])).shape
        torch.Size([5, 2])
    """

    def __init__(
        self,
        in_features: int,
        out_features: int,
        num_heads: int,
        std: float = math.sqrt(2.0),
        all_heads_limit: int = 4096,
    ) -> None:
        """Create the heads (see the class docstring)."""
        super().__init__()
        if num_heads < 1:
            raise ConfigError(f"expected num_heads >= 1, actually: {num_heads}")
        self.in_features, self.out_features, self.num_heads = in_features, out_features, num_heads
        self.weight = nn.Parameter(torch.empty(num_heads, out_features, in_features))
        self.bias = nn.Parameter(torch.zeros(num_heads, out_features))
        self.all_heads = num_heads * out_features <= all_heads_limit
        for k in range(num_heads):
            nn.init.orthogonal_(self.weight.data[k], std)

    def forward(self, x: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
        """``x``: ``[B, in]``; ``idx``: ``[B]`` head indices; returns ``[B, out]``."""
        k, o = self.num_heads, self.out_features
        if self.all_heads:
            every = torch.addmm(
                self.bias.reshape(1, k * o), x, self.weight.reshape(k * o, self.in_features).T
            )
            pick = (idx.unsqueeze(1) * o + torch.arange(o, device=x.device)).long()
            return every.gather(1, pick)  # [B, out]
        w = self.weight.index_select(0, idx)  # [B, out, in]
        return torch.baddbmm(
            self.bias.index_select(0, idx).unsqueeze(-1), w, x.unsqueeze(-1)
        ).squeeze(-1)

    def extra_repr(self) -> str:
        """Sizes, for ``print(module)``."""
        return (
            f"in_features={self.in_features}, out_features={self.out_features}, "
            f"num_heads={self.num_heads}"
        )


class HeadIndexer(nn.Module):
    """Maps automaton states ``[B, m]`` to a head index and the one-hot of the other goals.

    Args:
        nvec: the number of states of each goal's DFA (the ``"automata"`` space's ``nvec``).
        head_goals: the goals whose joint state picks the head (default: all of them); the
            states of the remaining goals are one-hot encoded as extra network input.

    Example:
        >>> ix = HeadIndexer([3, 2])
        >>> ix.num_heads, ix.heads(torch.tensor([[1, 0], [2, 1]])).tolist()
        (6, [2, 5])
        >>> HeadIndexer([3, 2], head_goals=[1]).extra(torch.tensor([[1, 0]])).tolist()
        [[0.0, 1.0, 0.0]]
    """

    # buffers (registered in __init__), declared for the type checker
    _head_cols: torch.Tensor
    _strides: torch.Tensor
    _extra_cols: torch.Tensor
    _offsets: torch.Tensor

    def __init__(
        self, nvec: Sequence[int] | np.ndarray, head_goals: Sequence[int] | None = None
    ) -> None:
        """Precompute strides and offsets (see the class docstring)."""
        super().__init__()
        n = [int(x) for x in np.asarray(nvec).ravel()]
        if not n or min(n) < 1:
            raise ConfigError(f"expected nvec with at least one positive size, actually: {n}")
        goals = list(range(len(n))) if head_goals is None else [int(g) for g in head_goals]
        if len(set(goals)) != len(goals) or any(not 0 <= g < len(n) for g in goals):
            raise ConfigError(
                f"expected distinct head_goals in 0..{len(n) - 1}, actually: "
                f"{list(head_goals or [])}"
            )
        rest = [g for g in range(len(n)) if g not in goals]
        self.nvec = tuple(n)
        self.head_goals, self.extra_goals = tuple(goals), tuple(rest)
        sizes = [n[g] for g in goals]
        self.num_heads = int(np.prod(sizes)) if sizes else 1
        strides = [int(np.prod(sizes[i + 1 :])) for i in range(len(sizes))]
        self.extra_dim = sum(n[g] for g in rest)
        offsets = np.concatenate(([0], np.cumsum([n[g] for g in rest])[:-1])).astype(np.int64)
        self.register_buffer("_head_cols", torch.tensor(goals, dtype=torch.long), persistent=False)
        self.register_buffer("_strides", torch.tensor(strides, dtype=torch.long), persistent=False)
        self.register_buffer("_extra_cols", torch.tensor(rest, dtype=torch.long), persistent=False)
        self.register_buffer(
            "_offsets", torch.tensor(offsets[: len(rest)], dtype=torch.long), persistent=False
        )

    def heads(self, automata: torch.Tensor) -> torch.Tensor:
        """The head index of each sample, ``[B]`` (row-major joint index of ``head_goals``)."""
        a = automata.long()
        if not self.head_goals:
            return torch.zeros(a.shape[0], dtype=torch.long, device=a.device)
        return (a.index_select(1, self._head_cols) * self._strides).sum(1)

    def extra(self, automata: torch.Tensor) -> torch.Tensor:
        """The one-hot states of the goals not in ``head_goals``, ``[B, extra_dim]``."""
        a = automata.long()
        out = torch.zeros(a.shape[0], self.extra_dim, device=a.device)
        if self.extra_dim:
            out.scatter_(1, a.index_select(1, self._extra_cols) + self._offsets, 1.0)
        return out

    def one_hot(self, automata: torch.Tensor) -> torch.Tensor:
        """The one-hot states of *all* goals, ``[B, sum(nvec)]`` (as ``rl.one_hot_automata``)."""
        a = automata.long()
        offsets = torch.tensor(
            np.concatenate(([0], np.cumsum(self.nvec)[:-1])), dtype=torch.long, device=a.device
        )
        out = torch.zeros(a.shape[0], sum(self.nvec), device=a.device)
        return out.scatter_(1, a + offsets, 1.0)


class ActorCritic(nn.Module):
    """Common interface: ``forward(obs, automata) -> (logits [B, A], value [B])``.

    Subclasses implement :meth:`forward`; this class holds the observation scaling and the
    action helpers (cleanrl's ``get_value`` / ``get_action_and_value``).

    Args:
        obs_dim: size of the flattened base observation.
        num_actions: number of discrete actions.
        nvec: the automaton sizes (see :class:`HeadIndexer`).
        obs_low, obs_high: the observation bounds; coordinates with finite bounds are
            scaled to ``[-1, 1]``, the others are left as they are.
        head_goals: see :class:`HeadIndexer`.
    """

    kind: str = ""
    # buffers (registered in __init__), declared for the type checker
    obs_center: torch.Tensor
    obs_scale: torch.Tensor

    def __init__(
        self,
        obs_dim: int,
        num_actions: int,
        nvec: Sequence[int] | np.ndarray,
        *,
        obs_low: np.ndarray | None = None,
        obs_high: np.ndarray | None = None,
        head_goals: Sequence[int] | None = None,
    ) -> None:
        """Set up the scaling and the head indexer."""
        super().__init__()
        if obs_dim < 1 or num_actions < 1:
            raise ConfigError(
                f"expected obs_dim >= 1 and num_actions >= 1, actually: {obs_dim}, {num_actions}"
            )
        self.obs_dim, self.num_actions = int(obs_dim), int(num_actions)
        self.indexer = HeadIndexer(nvec, head_goals)
        low = np.full(obs_dim, -np.inf) if obs_low is None else np.asarray(obs_low, float)
        high = np.full(obs_dim, np.inf) if obs_high is None else np.asarray(obs_high, float)
        low, high = low.reshape(-1), high.reshape(-1)
        if low.shape != (obs_dim,) or high.shape != (obs_dim,):
            raise ConfigError(
                f"expected obs_low and obs_high of size {obs_dim}, actually: "
                f"{low.shape}, {high.shape}"
            )
        finite = np.isfinite(low) & np.isfinite(high) & (high > low)
        center = np.zeros(obs_dim)
        scale = np.ones(obs_dim)
        center[finite] = (low[finite] + high[finite]) / 2.0
        scale[finite] = (high[finite] - low[finite]) / 2.0
        self.register_buffer("obs_center", torch.tensor(center, dtype=torch.float32))
        self.register_buffer("obs_scale", torch.tensor(scale, dtype=torch.float32))

    @property
    def num_heads(self) -> int:
        """The number of heads (automaton states that select an expert)."""
        return self.indexer.num_heads

    def scale(self, obs: torch.Tensor) -> torch.Tensor:
        """The observation scaled to ``[-1, 1]`` where its bounds are finite."""
        return (obs.float().reshape(obs.shape[0], -1) - self.obs_center) / self.obs_scale

    def forward(
        self, obs: torch.Tensor, automata: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Policy logits ``[B, num_actions]`` and state values ``[B]``."""
        raise NotImplementedError

    def get_value(self, obs: torch.Tensor, automata: torch.Tensor) -> torch.Tensor:
        """State values ``[B]``."""
        return self.forward(obs, automata)[1]

    def get_action_and_value(
        self,
        obs: torch.Tensor,
        automata: torch.Tensor,
        action: torch.Tensor | None = None,
        generator: torch.Generator | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """Sample (or evaluate) actions: ``(action, log_prob, entropy, value)``, each ``[B]``.

        Args:
            obs: ``[B, obs_dim]``.
            automata: ``[B, m]``.
            action: actions to evaluate; sampled from the policy when None.
            generator: the random generator of the sampling (for seeded rollouts).
        """
        logits, value = self.forward(obs, automata)
        dist = Categorical(logits=logits)
        if action is None:
            action = torch.multinomial(dist.probs, 1, generator=generator).squeeze(-1)
        return action, dist.log_prob(action), dist.entropy(), value


def _mlp(sizes: Sequence[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-1], sizes[1:], strict=True):
        layers += [layer_init(nn.Linear(a, b)), nn.Tanh()]
    return nn.Sequential(*layers)


class _HeadMLP(nn.Module):
    """An MLP per head: ``HeadLinear`` layers with tanh between them, no final activation."""

    def __init__(self, sizes: Sequence[int], num_heads: int, out_std: float) -> None:
        super().__init__()
        stds = [math.sqrt(2.0)] * (len(sizes) - 2) + [out_std]
        self.layers = nn.ModuleList(
            HeadLinear(a, b, num_heads, std=s)
            for a, b, s in zip(sizes[:-1], sizes[1:], stds, strict=True)
        )

    def forward(self, x: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
        for i, layer in enumerate(self.layers):
            x = layer(x, idx)
            if i < len(self.layers) - 1:
                x = torch.tanh(x)
        return x


class SeparateExperts(ActorCritic):
    """One independent actor MLP and one critic MLP per head (the paper's baseline).

    Args:
        hidden: hidden layer sizes of every expert.
        **kwargs: see :class:`ActorCritic` (``obs_dim``, ``num_actions``, ``nvec``, ...).

    Example:
        >>> net = SeparateExperts(4, 5, [4], hidden=(8,))
        >>> logits, value = net(torch.zeros(3, 4), torch.tensor([[0], [1], [3]]))
        >>> logits.shape, value.shape, net.num_heads
        (torch.Size([3, 5]), torch.Size([3]), 4)
    """

    kind = "separate"

    def __init__(
        self,
        obs_dim: int,
        num_actions: int,
        nvec: Sequence[int] | np.ndarray,
        *,
        hidden: Sequence[int] = (64, 64),
        **kwargs: Any,
    ) -> None:
        """Build the experts (see the class docstring)."""
        super().__init__(obs_dim, num_actions, nvec, **kwargs)
        sizes = [obs_dim + self.indexer.extra_dim, *hidden]
        self.actor = _HeadMLP([*sizes, num_actions], self.num_heads, out_std=0.01)
        self.critic = _HeadMLP([*sizes, 1], self.num_heads, out_std=1.0)

    def forward(
        self, obs: torch.Tensor, automata: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Run each sample through the experts of its head."""
        x = self.scale(obs)
        if self.indexer.extra_dim:
            x = torch.cat([x, self.indexer.extra(automata)], dim=1)
        idx = self.indexer.heads(automata)
        return self.actor(x, idx), self.critic(x, idx).squeeze(-1)


class SharedTrunk(ActorCritic):
    """Shared actor and critic trunks, one linear actor and critic head per automaton state.

    Args:
        hidden: hidden layer sizes of each trunk; the last is the feature size that the
            heads read (the paper used 32 features).
        **kwargs: see :class:`ActorCritic`.

    Example:
        >>> net = SharedTrunk(4, 5, [4], hidden=(16, 8))
        >>> net(torch.zeros(2, 4), torch.tensor([[0], [2]]))[0].shape
        torch.Size([2, 5])
    """

    kind = "shared"

    def __init__(
        self,
        obs_dim: int,
        num_actions: int,
        nvec: Sequence[int] | np.ndarray,
        *,
        hidden: Sequence[int] = (64, 64),
        **kwargs: Any,
    ) -> None:
        """Build the trunks and heads (see the class docstring)."""
        super().__init__(obs_dim, num_actions, nvec, **kwargs)
        if not hidden:
            raise ConfigError("expected at least one hidden layer for a shared trunk")
        sizes = [obs_dim + self.indexer.extra_dim, *hidden]
        self.actor_trunk, self.critic_trunk = _mlp(sizes), _mlp(sizes)
        self.actor_head = HeadLinear(sizes[-1], num_actions, self.num_heads, std=0.01)
        self.critic_head = HeadLinear(sizes[-1], 1, self.num_heads, std=1.0)

    def forward(
        self, obs: torch.Tensor, automata: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Shared features, then the heads of each sample's automaton state."""
        x = self.scale(obs)
        if self.indexer.extra_dim:
            x = torch.cat([x, self.indexer.extra(automata)], dim=1)
        idx = self.indexer.heads(automata)
        logits = self.actor_head(self.actor_trunk(x), idx)
        return logits, self.critic_head(self.critic_trunk(x), idx).squeeze(-1)


class FlatActorCritic(ActorCritic):
    """One actor and one critic MLP over ``[obs, one_hot(automata)]`` (the plain baseline).

    Args:
        hidden: hidden layer sizes of each MLP.
        **kwargs: see :class:`ActorCritic` (``head_goals`` is ignored: there are no heads).

    Example:
        >>> net = FlatActorCritic(4, 5, [4, 3], hidden=(8,))
        >>> net(torch.zeros(2, 4), torch.tensor([[0, 2], [3, 1]]))[1].shape
        torch.Size([2])
    """

    kind = "flat"

    def __init__(
        self,
        obs_dim: int,
        num_actions: int,
        nvec: Sequence[int] | np.ndarray,
        *,
        hidden: Sequence[int] = (64, 64),
        **kwargs: Any,
    ) -> None:
        """Build the two MLPs (see the class docstring)."""
        kwargs.pop("head_goals", None)
        super().__init__(obs_dim, num_actions, nvec, **kwargs)
        sizes = [obs_dim + sum(self.indexer.nvec), *hidden]
        self.actor = nn.Sequential(
            _mlp(sizes), layer_init(nn.Linear(sizes[-1], num_actions), std=0.01)
        )
        self.critic = nn.Sequential(_mlp(sizes), layer_init(nn.Linear(sizes[-1], 1), std=1.0))

    def forward(
        self, obs: torch.Tensor, automata: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Both MLPs on the observation with the one-hot automaton states appended."""
        x = torch.cat([self.scale(obs), self.indexer.one_hot(automata)], dim=1)
        return self.actor(x), self.critic(x).squeeze(-1)


_KINDS: dict[str, Callable[..., ActorCritic]] = {
    "separate": SeparateExperts,
    "shared": SharedTrunk,
    "flat": FlatActorCritic,
}


def make_network(
    kind: str,
    obs_dim: int,
    num_actions: int,
    nvec: Sequence[int] | np.ndarray,
    *,
    hidden: Sequence[int] = (64, 64),
    obs_low: np.ndarray | None = None,
    obs_high: np.ndarray | None = None,
    head_goals: Sequence[int] | None = None,
    seed: int | None = None,
) -> ActorCritic:
    """Build a network of ``kind`` (``"separate"``, ``"shared"`` or ``"flat"``).

    Args:
        kind: one of :data:`NETWORK_KINDS`.
        obs_dim: see :class:`ActorCritic`.
        num_actions: see :class:`ActorCritic`.
        nvec: see :class:`ActorCritic`.
        obs_low: see :class:`ActorCritic`.
        obs_high: see :class:`ActorCritic`.
        head_goals: see :class:`ActorCritic`.
        hidden: hidden layer sizes.
        seed: seeds the weight initialisation (without touching the global torch generator);
            None uses the global generator.

    Raises:
        ValueError: an unknown kind or bad sizes.

    Example:
        >>> a = make_network("shared", 4, 5, [4], seed=0)
        >>> b = make_network("shared", 4, 5, [4], seed=0)
        >>> all(torch.equal(x, y) for x, y in zip(a.parameters(), b.parameters()))
        True
    """
    cls = _KINDS.get(kind)
    if cls is None:
        raise ConfigError(f"expected a network kind in {NETWORK_KINDS}, actually: {kind!r}")
    hidden = tuple(int(h) for h in hidden)
    if any(h < 1 for h in hidden):
        raise ConfigError(f"expected positive hidden sizes, actually: {list(hidden)}")

    def build() -> ActorCritic:
        return cls(
            obs_dim,
            num_actions,
            nvec,
            hidden=hidden,
            obs_low=obs_low,
            obs_high=obs_high,
            head_goals=head_goals,
        )

    if seed is None:
        return build()
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        return build()
