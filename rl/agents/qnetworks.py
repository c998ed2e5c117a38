"""Multi-head Q-networks over the product: one head per joint automaton state.

The three kinds of :mod:`ldlf.rl.agents.networks`, for action values instead of a policy and a
value:

* ``"shared"`` -- :class:`SharedQ`: one trunk shared by all automaton states, one linear
  output head per state (the seed paper's "unified" network);
* ``"separate"`` -- :class:`SeparateQ`: one independent MLP per automaton state (experts);
* ``"flat"`` -- :class:`FlatQ`: one MLP over the observation and the one-hot state.

Heads are indexed by an integer ``head`` per sample: the off-policy learners use the global
joint-state ids of :class:`~ldlf.rl.agents.offpolicy.ProductTasks` (only states that exist, across
all goals and tasks).  :meth:`QNetwork.values` evaluates several heads per sample
(``[B, K]`` heads -> ``[B, K, A]``), the counterfactual batch: the shared network computes its
trunk once and every head in one matrix product; the others repeat the observation.

Two input encodings (``encoding``):

* ``"scale"`` -- the observation scaled to ``[-1, 1]`` where the observation space is bounded
  (as the actor-critic networks);
* ``"onehot"`` -- every coordinate rounded to the integer grid of a bounded space and one-hot
  encoded, the codes concatenated (*factored*: ``sum`` of the coordinate ranges, not their
  product; Sapientino's ``(x, y, cos, sin)`` on a 10 x 7 map is 10 + 7 + 3 + 3 = 23 inputs).
  The network still has to learn how the coordinates combine, but a cell is no longer a
  point on a line that a few ReLUs must carve out: the reward-machine papers' DQN reads the
  grid worlds' positions one-hot as well.  It is the tuned default of
  :class:`~ldlf.rl.agents.dqn.DQNConfig`.

Hidden layers use ReLU, weights the orthogonal :func:`~ldlf.rl.agents.layer_init`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
from torch import nn

from ldlf.errors import ConfigError
from ldlf.rl.agents.networks import NETWORK_KINDS, HeadLinear, layer_init

__all__ = ["QNetwork", "SharedQ", "SeparateQ", "FlatQ", "make_q_network", "ENCODINGS"]

#: the input encodings (see the module docstring)
ENCODINGS = ("scale", "onehot")


def _mlp(sizes: Sequence[int]) -> nn.Sequential:
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-1], sizes[1:], strict=True):
        layers += [layer_init(nn.Linear(a, b)), nn.ReLU()]
    return nn.Sequential(*layers)


class QNetwork(nn.Module):
    """Common interface: ``forward(obs [B, d], head [B]) -> Q [B, A]``.

    Args:
        obs_dim: size of the flattened base observation.
        num_actions: number of discrete actions.
        num_heads: number of automaton states (heads).
        obs_low, obs_high: observation bounds (finite coordinates are scaled to ``[-1, 1]``).
        encoding: ``"scale"`` or ``"onehot"`` (every bound finite; see the module docstring).

    Attributes:
        in_features: the size of the encoded input (what the first layer reads).
    """

    kind = ""
    obs_center: torch.Tensor
    obs_scale: torch.Tensor
    grid_low: torch.Tensor
    grid_offset: torch.Tensor
    grid_size: torch.Tensor

    def __init__(
        self,
        obs_dim: int,
        num_actions: int,
        num_heads: int,
        *,
        obs_low: np.ndarray | None = None,
        obs_high: np.ndarray | None = None,
        encoding: str = "scale",
    ) -> None:
        """Set up the scaling or the one-hot grid."""
        super().__init__()
        if obs_dim < 1 or num_actions < 1 or num_heads < 1:
            raise ConfigError(
                f"expected obs_dim, num_actions and num_heads >= 1, actually: "
                f"{obs_dim}, {num_actions}, {num_heads}"
            )
        self.obs_dim, self.num_actions, self.num_heads = obs_dim, num_actions, num_heads
        low = np.full(obs_dim, -np.inf) if obs_low is None else np.asarray(obs_low, float)
        high = np.full(obs_dim, np.inf) if obs_high is None else np.asarray(obs_high, float)
        low, high = low.reshape(-1), high.reshape(-1)
        if low.shape != (obs_dim,) or high.shape != (obs_dim,):
            raise ConfigError(
                f"expected obs_low and obs_high of size {obs_dim}, actually: "
                f"{low.shape}, {high.shape}"
            )
        finite = np.isfinite(low) & np.isfinite(high) & (high > low)
        center, scale = np.zeros(obs_dim), np.ones(obs_dim)
        center[finite] = (low[finite] + high[finite]) / 2.0
        scale[finite] = (high[finite] - low[finite]) / 2.0
        self.register_buffer("obs_center", torch.tensor(center, dtype=torch.float32))
        self.register_buffer("obs_scale", torch.tensor(scale, dtype=torch.float32))
        if encoding not in ENCODINGS:
            raise ConfigError(f"expected an encoding in {ENCODINGS}, actually: {encoding!r}")
        self.encoding = encoding
        self.in_features = obs_dim
        glow, gsize = np.zeros(obs_dim), np.ones(obs_dim)
        if encoding == "onehot":
            if not (np.isfinite(low).all() and np.isfinite(high).all()):
                raise ConfigError(
                    f"expected finite observation bounds for the onehot encoding, actually: "
                    f"{low.tolist()}, {high.tolist()}"
                )
            # the integer grid of the bounds, rounded outwards (as the tabular index)
            glow, ghigh = np.floor(low + 0.5), np.ceil(high - 0.5)
            gsize = np.maximum(ghigh - glow + 1, 1)
            self.in_features = int(gsize.sum())
        offset = np.concatenate(([0.0], np.cumsum(gsize)[:-1]))
        self.register_buffer("grid_low", torch.tensor(glow, dtype=torch.float32))
        self.register_buffer("grid_size", torch.tensor(gsize, dtype=torch.int64))
        self.register_buffer("grid_offset", torch.tensor(offset, dtype=torch.int64))

    def scale(self, obs: torch.Tensor) -> torch.Tensor:
        """The encoded observation ``[B, in_features]`` (scaled, or one-hot per coordinate).

        One-hot: each coordinate is rounded to its grid and clamped into its range.
        """
        x = obs.float().reshape(obs.shape[0], -1)
        if self.encoding == "scale":
            return (x - self.obs_center) / self.obs_scale
        k = torch.round(x - self.grid_low).long()
        k = torch.minimum(k.clamp(min=0), self.grid_size - 1) + self.grid_offset
        out = torch.zeros(x.shape[0], self.in_features, dtype=torch.float32, device=x.device)
        return out.scatter_(1, k, 1.0)

    def forward(self, obs: torch.Tensor, head: torch.Tensor) -> torch.Tensor:
        """Action values ``[B, A]`` of each sample's head."""
        raise NotImplementedError

    def values(self, obs: torch.Tensor, heads: torch.Tensor) -> torch.Tensor:
        """Action values ``[B, K, A]`` of the heads ``[B, K]`` of each sample."""
        b, k = heads.shape
        rep = obs.repeat_interleave(k, dim=0)
        return self.forward(rep, heads.reshape(-1)).reshape(b, k, self.num_actions)


class SharedQ(QNetwork):
    """A shared ReLU trunk and one linear head per automaton state.

    Example:
        >>> net = SharedQ(4, 5, 3, hidden=(8,))
        >>> net(torch.zeros(2, 4), torch.tensor([0, 2])).shape
        torch.Size([2, 5])
        >>> heads = torch.tensor([[0, 1, 2], [2, 2, 0]])
        >>> torch.allclose(net.values(torch.ones(2, 4), heads)[1, 2],
        ...                net(torch.ones(1, 4), torch.tensor([0]))[0])
        True
    """

    kind = "shared"

    def __init__(
        self,
        obs_dim: int,
        num_actions: int,
        num_heads: int,
        *,
        hidden: Sequence[int] = (64, 64),
        **kwargs: Any,
    ) -> None:
        """Build the trunk and the heads."""
        super().__init__(obs_dim, num_actions, num_heads, **kwargs)
        if not hidden:
            raise ConfigError("expected at least one hidden layer for a shared trunk")
        self.trunk = _mlp([self.in_features, *hidden])
        self.head = HeadLinear(hidden[-1], num_actions, num_heads, std=1.0)

    def forward(self, obs: torch.Tensor, head: torch.Tensor) -> torch.Tensor:
        """Shared features, then each sample's head."""
        return self.head(self.trunk(self.scale(obs)), head.long())

    def values(self, obs: torch.Tensor, heads: torch.Tensor) -> torch.Tensor:
        """The trunk once, every head in one product, then the requested heads."""
        f = self.trunk(self.scale(obs))
        h, a = self.num_heads, self.num_actions
        w = self.head.weight.reshape(h * a, -1)
        every = torch.addmm(self.head.bias.reshape(1, h * a), f, w.T).reshape(-1, h, a)
        idx = heads.long().unsqueeze(-1).expand(-1, -1, a)
        return every.gather(1, idx)


class SeparateQ(QNetwork):
    """One independent ReLU MLP per automaton state.

    Example:
        >>> SeparateQ(4, 5, 3, hidden=(8,))(torch.zeros(2, 4), torch.tensor([0, 2])).shape
        torch.Size([2, 5])
    """

    kind = "separate"

    def __init__(
        self,
        obs_dim: int,
        num_actions: int,
        num_heads: int,
        *,
        hidden: Sequence[int] = (64, 64),
        **kwargs: Any,
    ) -> None:
        """Build the experts."""
        super().__init__(obs_dim, num_actions, num_heads, **kwargs)
        sizes = [self.in_features, *hidden, num_actions]
        stds = [float(np.sqrt(2.0))] * len(hidden) + [1.0]
        self.layers = nn.ModuleList(
            HeadLinear(a, b, num_heads, std=s)
            for a, b, s in zip(sizes[:-1], sizes[1:], stds, strict=True)
        )

    def forward(self, obs: torch.Tensor, head: torch.Tensor) -> torch.Tensor:
        """Each sample through its own expert."""
        x, idx = self.scale(obs), head.long()
        for i, layer in enumerate(self.layers):
            x = layer(x, idx)
            if i < len(self.layers) - 1:
                x = torch.relu(x)
        return x


class FlatQ(QNetwork):
    """One ReLU MLP over ``[obs, one_hot(head)]`` (the plain baseline).

    Example:
        >>> FlatQ(4, 5, 3, hidden=(8,))(torch.zeros(2, 4), torch.tensor([0, 2])).shape
        torch.Size([2, 5])
    """

    kind = "flat"

    def __init__(
        self,
        obs_dim: int,
        num_actions: int,
        num_heads: int,
        *,
        hidden: Sequence[int] = (64, 64),
        **kwargs: Any,
    ) -> None:
        """Build the MLP."""
        super().__init__(obs_dim, num_actions, num_heads, **kwargs)
        sizes = [self.in_features + num_heads, *hidden]
        self.body = _mlp(sizes)
        self.out = layer_init(nn.Linear(sizes[-1], num_actions), std=1.0)

    def forward(self, obs: torch.Tensor, head: torch.Tensor) -> torch.Tensor:
        """The MLP on the observation with the one-hot head appended."""
        one_hot = torch.nn.functional.one_hot(head.long(), self.num_heads).float()
        return self.out(self.body(torch.cat([self.scale(obs), one_hot], dim=1)))


_KINDS: dict[str, type[SharedQ] | type[SeparateQ] | type[FlatQ]] = {
    "shared": SharedQ,
    "separate": SeparateQ,
    "flat": FlatQ,
}


def make_q_network(
    kind: str,
    obs_dim: int,
    num_actions: int,
    num_heads: int,
    *,
    hidden: Sequence[int] = (64, 64),
    obs_low: np.ndarray | None = None,
    obs_high: np.ndarray | None = None,
    encoding: str = "scale",
    seed: int | None = None,
) -> QNetwork:
    """A Q-network of ``kind`` (one of :data:`~ldlf.rl.agents.networks.NETWORK_KINDS`).

    ``seed`` seeds the weights without touching the global torch generator.

    Example:
        >>> a = make_q_network("separate", 4, 5, 3, seed=0)
        >>> b = make_q_network("separate", 4, 5, 3, seed=0)
        >>> all(torch.equal(x, y) for x, y in zip(a.parameters(), b.parameters()))
        True
    """
    cls = _KINDS.get(kind)
    if cls is None:
        raise ConfigError(f"expected a network kind in {NETWORK_KINDS}, actually: {kind!r}")
    hidden = tuple(int(h) for h in hidden)
    if any(h < 1 for h in hidden):
        raise ConfigError(f"expected positive hidden sizes, actually: {list(hidden)}")

    def build() -> QNetwork:
        return cls(
            obs_dim,
            num_actions,
            num_heads,
            hidden=hidden,
            obs_low=obs_low,
            obs_high=obs_high,
            encoding=encoding,
        )

    if seed is None:
        return build()
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        return build()
