"""The building blocks of the multi-head networks: heads chosen by automaton state, towers.

The seed paper ("Policy Network for Non-Markovian Reinforcement Learning", Sec. 3.2 and 4)
keeps one *expert* per automaton state instead of feeding the automaton state to one
network as "just another input".  A :class:`Tower` is one output of a network (a policy, a
value, action values) as an MLP whose layers are per automaton state or not, by ``kind``:

* ``"separate"`` -- every layer per head (:class:`HeadLinear`): one independent expert per
  automaton state; a sample's forward pass and gradient touch only its own head's weights;
* ``"shared"`` -- hidden layers shared by all automaton states, the output layer per head
  (the paper's "unified" networks: all non-output layers shared);
* ``"flat"`` -- no layer per head: one MLP whose input has the one-hot automaton states
  appended (the plain baseline).

:class:`HeadIndexer` maps automaton states ``[B, m]`` to each sample's head (the joint state
of ``head_goals``) and the one-hot of the other goals' states.  Weights use orthogonal
initialisation (:func:`layer_init`, cleanrl's: gain ``sqrt(2)`` for hidden layers; the output
gain is the tower's).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TypeVar

import numpy as np
import torch
from torch import nn

from ldlf.errors import ConfigError

__all__ = ["layer_init", "HeadLinear", "HeadIndexer", "Tower", "ACTIVATIONS"]

L = TypeVar("L", nn.Linear, nn.Conv2d)

#: the hidden-layer activations of a tower
ACTIVATIONS: dict[str, type[nn.Module]] = {"tanh": nn.Tanh, "relu": nn.ReLU}


def layer_init(layer: L, std: float = math.sqrt(2.0), bias: float = 0.0) -> L:
    """Orthogonal weights with gain ``std`` and constant bias (cleanrl's ``layer_init``).

    For ``nn.Linear`` and ``nn.Conv2d``.

    Example:
        >>> lin = layer_init(nn.Linear(3, 2), std=1.0)
        >>> torch.allclose(lin.weight @ lin.weight.T, torch.eye(2), atol=1e-6)
        True
    """
    nn.init.orthogonal_(layer.weight, std)
    if layer.bias is not None:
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


class Tower(nn.Module):
    """One output of a network: hidden layers then an output layer, per head or not by kind.

    Build it with :meth:`hidden_layers` and :meth:`output_layer` (the network decides the
    order in which the layers draw their initial weights).

    Args:
        kind: ``"separate"``, ``"shared"`` or ``"flat"`` (see the module docstring).
        hidden: the hidden layers (``nn.Linear`` or :class:`HeadLinear`).
        out: the output layer.
        activation: ``"tanh"`` or ``"relu"``, after every hidden layer.

    Example:
        >>> kind, sizes = "shared", [4, 8]
        >>> t = Tower(kind, Tower.hidden_layers(kind, sizes, 3),
        ...           Tower.output_layer(kind, 8, 5, 3, std=1.0), "relu")
        >>> t(torch.zeros(2, 4), torch.tensor([0, 2])).shape
        torch.Size([2, 5])
    """

    def __init__(self, kind: str, hidden: nn.ModuleList, out: nn.Module, activation: str) -> None:
        """Keep the layers."""
        super().__init__()
        if activation not in ACTIVATIONS:
            raise ConfigError(
                f"expected an activation in {tuple(ACTIVATIONS)}, actually: {activation!r}"
            )
        self.kind, self.activation = kind, activation
        self.hidden, self.out = hidden, out
        self._act = torch.tanh if activation == "tanh" else torch.relu

    @staticmethod
    def hidden_layers(kind: str, sizes: Sequence[int], num_heads: int) -> nn.ModuleList:
        """The hidden layers ``sizes[0] -> sizes[1] -> ...`` of a tower of ``kind``."""
        pairs = zip(sizes[:-1], sizes[1:], strict=True)
        if kind == "separate":
            return nn.ModuleList(HeadLinear(a, b, num_heads) for a, b in pairs)
        return nn.ModuleList(layer_init(nn.Linear(a, b)) for a, b in pairs)

    @staticmethod
    def output_layer(
        kind: str, in_features: int, out_features: int, num_heads: int, std: float
    ) -> nn.Module:
        """The output layer of a tower of ``kind`` (orthogonal gain ``std``)."""
        if kind == "flat":
            return layer_init(nn.Linear(in_features, out_features), std=std)
        return HeadLinear(in_features, out_features, num_heads, std=std)

    def features(self, x: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
        """The last hidden layer's output ``[B, features]``."""
        for layer in self.hidden:
            x = self._act(layer(x, idx) if isinstance(layer, HeadLinear) else layer(x))
        return x

    def forward(self, x: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
        """The output ``[B, out]`` of each sample's head ``idx [B]``."""
        f = self.features(x, idx)
        return self.out(f, idx) if isinstance(self.out, HeadLinear) else self.out(f)

    def every_head(self, x: torch.Tensor) -> torch.Tensor:
        """A shared tower's output for every head at once, ``[B, num_heads, out]``."""
        if self.kind != "shared" or not isinstance(self.out, HeadLinear):
            raise ConfigError(f"expected a shared tower for every_head, actually: {self.kind}")
        f = self.features(x, torch.zeros(0, dtype=torch.long))
        h, a = self.out.num_heads, self.out.out_features
        w = self.out.weight.reshape(h * a, -1)
        return torch.addmm(self.out.bias.reshape(1, h * a), f, w.T).reshape(-1, h, a)
