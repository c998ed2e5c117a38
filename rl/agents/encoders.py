"""Observation encoders chosen from the observation space: what a network's first layer reads.

An encoder reads the *raw flat* observation (:func:`flatten`: every leaf of the space, Dict
keys in the space's order, each value as it is -- a ``Discrete`` is one column holding its
index, not a one-hot) as a float tensor ``[B, D]`` and returns features ``[B, F]``.  The
learners store the raw flat observations (rollouts, replay buffers): a one-hot or an image
is expanded inside the network only, so storage stays small.  The automaton part of a
product observation is not encoded here: it selects the heads (:mod:`~ldlf.rl.agents.heads`).

:func:`make_encoder` with ``encoding="auto"`` chooses by space kind:

========================================  =================================================
space                                      encoder
========================================  =================================================
``Discrete``, ``MultiDiscrete``            :class:`OneHotEncoder`, one-hot per coordinate
                                           (exact: value ``start + k`` sets bit ``k``)
an integer ``Box``                         :class:`OneHotEncoder` per coordinate on the
(:func:`~ldlf.rl.spaces.is_grid`: a        integer grid of its bounds (Sapientino's
``GridBox`` or an integer dtype)           ``(x, y, cos, sin)``: 10 + 7 + 3 + 3 inputs on a
                                           10 x 7 map) -- *factored*, the sum of the ranges,
                                           not their product; scaled instead when that sum
                                           exceeds ``max_inputs`` (MiniGrid's flat
                                           ``Box(0, 255, (2835,), uint8)``)
an image: ``uint8`` ``Box`` of shape       :class:`ImageEncoder`: a CNN (below)
``(H, W, C)`` with ``C <= 4``, ``(C, H,
W)`` (stacked frames) or ``(H, W)``, with
``H, W >= 7``
any other ``Box`` (and ``MultiBinary``)    :class:`ScaleEncoder`: flattened, each bounded
                                           coordinate scaled to ``[-1, 1]``, unbounded ones
                                           as they are; ``normalize=True`` adds a running
                                           mean/variance normalisation (:class:`RunningNorm`)
``Dict``                                   :class:`DictEncoder`: each key encoded by these
                                           rules, the features concatenated in key order
========================================  =================================================

Explicit encodings apply to every ``Box`` leaf (``Discrete``/``MultiDiscrete`` leaves are
one-hot whatever is asked): ``"scale"``, ``"onehot"`` (every bound finite) or ``"cnn"``
(2- or 3-dimensional ``Box``).  The CNNs: images with ``min(H, W) >= 36`` (pixels, e.g.
Atari's 84 x 84) get the Nature DQN's (Mnih et al. 2015: 32 8x8/4, 64 4x4/2, 64 3x3/1,
a 512 linear layer, ReLU) on values scaled to ``[0, 1]``; smaller ones (MiniGrid's 7 x 7 x 3
symbolic view of object, colour and state indices) get the MiniGrid baselines' three 2x2
convolutions (16, 32, 64, a 2x2 max-pool after the first when the image allows) on the raw
values, as rl-starter-files and the BabyAI baselines feed that grid.

An encoding whose input would exceed ``max_inputs`` (default :data:`MAX_INPUTS`, 100,000:
e.g. a one-hot of 725,760 values, or a 100,000-pixel image flattened into an MLP) is a
:class:`~ldlf.errors.ConfigError` that names the space and the way out.

Example:
    >>> from gymnasium import spaces
    >>> enc = make_encoder(spaces.Dict({"pos": spaces.Discrete(3), "v": spaces.Box(-2, 2, (2,))}))
    >>> enc.describe(), enc.out_features
    ('dict(pos: onehot(3), v: scale(2))', 5)
    >>> enc(torch.tensor([[2.0, 1.0, -2.0]])).tolist()
    [[0.0, 0.0, 1.0, 0.5, -1.0]]
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from torch import nn

from ldlf.errors import ConfigError
from ldlf.rl.agents.config import ENCODINGS
from ldlf.rl.agents.heads import layer_init
from ldlf.rl.spaces import grid_values, is_grid

__all__ = [
    "ENCODINGS",
    "MAX_INPUTS",
    "Encoder",
    "ScaleEncoder",
    "OneHotEncoder",
    "ImageEncoder",
    "DictEncoder",
    "RunningNorm",
    "make_encoder",
    "flatten",
    "flat_size",
    "stack",
    "image_layout",
]

#: the largest input an encoding may give the first dense layer
MAX_INPUTS = 100_000
#: images at least this wide and high get the Nature DQN's CNN, smaller ones the MiniGrid one
LARGE_IMAGE = 36
#: the smallest side of a space that ``"auto"`` reads as an image
MIN_IMAGE = 7


# -- the raw flat layout -------------------------------------------------------------------
def flat_size(space: spaces.Space[Any]) -> int:
    """The number of raw flat columns of one observation of ``space`` (see :func:`flatten`).

    Raises:
        ConfigError: a space kind without an encoder (Tuple, Text, Graph, Sequence).

    Example:
        >>> flat_size(spaces.Dict({"a": spaces.Discrete(5), "b": spaces.Box(0, 1, (2, 3))}))
        7
    """
    if isinstance(space, spaces.Dict):
        return sum(flat_size(s) for s in space.spaces.values())
    if isinstance(space, spaces.Discrete):
        return 1
    if isinstance(space, spaces.MultiDiscrete | spaces.MultiBinary | spaces.Box):
        return int(np.prod(space.shape))
    raise ConfigError(
        "expected an observation space of Box, Discrete, MultiDiscrete, MultiBinary or Dict of "
        f"them, actually: {space}"
    )


def flatten(space: spaces.Space[Any], obs: Any) -> np.ndarray:
    """A batch of observations of ``space`` as raw flat float32 rows ``[N, flat_size]``.

    ``obs`` is batched as a gymnasium vector env returns it (arrays with a leading ``N``; a
    dict of such arrays for a ``Dict``).  Values are kept as they are (float32 holds every
    integer below 2**24 exactly).

    Example:
        >>> space = spaces.Dict({"a": spaces.Discrete(5), "b": spaces.Box(0, 1, (2,))})
        >>> flatten(space, {"b": np.ones((2, 2)), "a": np.array([4, 0])}).tolist()
        [[4.0, 1.0, 1.0], [0.0, 1.0, 1.0]]
    """
    if isinstance(space, spaces.Dict):
        parts = [flatten(s, obs[k]) for k, s in space.spaces.items()]
        return np.concatenate(parts, axis=1)
    x = np.asarray(obs, dtype=np.float32)
    return x.reshape(len(x), -1)


def stack(space: spaces.Space[Any], items: Sequence[Any]) -> Any:
    """Single observations of ``space`` batched as a vector env batches them.

    Example:
        >>> space = spaces.Dict({"a": spaces.Discrete(5), "b": spaces.Box(0, 1, (2,))})
        >>> stack(space, [space.sample(), space.sample()])["b"].shape
        (2, 2)
    """
    if isinstance(space, spaces.Dict):
        return {k: stack(s, [o[k] for o in items]) for k, s in space.spaces.items()}
    return np.stack([np.asarray(o) for o in items])


# -- encoders ------------------------------------------------------------------------------
class Encoder(nn.Module):
    """An observation encoder: raw flat ``[B, in_features]`` -> features ``[B, out_features]``.

    Attributes:
        in_features: the raw flat columns read (:func:`flat_size` of the space).
        out_features: the feature size.
    """

    in_features: int
    out_features: int

    def describe(self) -> str:
        """What the encoder is, e.g. ``'onehot(23)'``."""
        raise NotImplementedError

    def observe(self, x: torch.Tensor) -> None:
        """Update running statistics from observations ``[B, in_features]`` (default: none)."""

    def extra_repr(self) -> str:
        """The description, for ``print(module)``."""
        return self.describe()


class RunningNorm(nn.Module):
    """Running mean and variance normalisation, clipped to ``[-clip, clip]``.

    The statistics change only in :meth:`update` (the learner calls it on the observations it
    acts on, once each), not in :meth:`forward`: replayed or re-evaluated samples do not count
    twice.  They are buffers, so a saved model keeps them.

    Example:
        >>> norm = RunningNorm(1)
        >>> norm.update(torch.tensor([[1.0], [3.0]]))
        >>> round(norm(torch.tensor([[3.0]])).item(), 3)
        1.0
    """

    mean: torch.Tensor
    var: torch.Tensor
    count: torch.Tensor

    def __init__(self, size: int, clip: float = 10.0, eps: float = 1e-8) -> None:
        """Zero mean, unit variance, no observations yet."""
        super().__init__()
        self.clip, self.eps = float(clip), float(eps)
        self.register_buffer("mean", torch.zeros(size, dtype=torch.float64))
        self.register_buffer("var", torch.ones(size, dtype=torch.float64))
        self.register_buffer("count", torch.zeros((), dtype=torch.float64))

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        """Merge the mean and variance of the batch ``x [B, size]`` (Chan et al.'s rule)."""
        x = x.detach().double().reshape(x.shape[0], -1)
        n = x.shape[0]
        if n == 0:
            return
        mean, var = x.mean(0), x.var(0, unbiased=False)
        total = self.count + n
        delta = mean - self.mean
        m2 = self.var * self.count + var * n + delta**2 * self.count * n / total
        self.mean += delta * n / total
        self.var.copy_(m2 / total)
        self.count.copy_(total)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``(x - mean) / sqrt(var + eps)``, clipped."""
        y = (x - self.mean.float()) / torch.sqrt(self.var.float() + self.eps)
        return y.clamp(-self.clip, self.clip)


class ScaleEncoder(Encoder):
    """A ``Box`` flattened, each bounded coordinate scaled to ``[-1, 1]`` (optionally normalised).

    Args:
        low, high: the flattened bounds (infinite: that coordinate is left as it is).
        normalize: add a :class:`RunningNorm` after the scaling.
    """

    center: torch.Tensor
    scale: torch.Tensor

    def __init__(self, low: np.ndarray, high: np.ndarray, normalize: bool = False) -> None:
        """Precompute the centre and half-range of every bounded coordinate."""
        super().__init__()
        low = np.asarray(low, dtype=np.float64).ravel()
        high = np.asarray(high, dtype=np.float64).ravel()
        finite = np.isfinite(low) & np.isfinite(high) & (high > low)
        center, scale = np.zeros(low.size), np.ones(low.size)
        center[finite] = (low[finite] + high[finite]) / 2.0
        scale[finite] = (high[finite] - low[finite]) / 2.0
        self.in_features = self.out_features = int(low.size)
        self.register_buffer("center", torch.tensor(center, dtype=torch.float32))
        self.register_buffer("scale", torch.tensor(scale, dtype=torch.float32))
        self.norm = RunningNorm(self.in_features) if normalize else None

    def _scaled(self, x: torch.Tensor) -> torch.Tensor:
        return (x.float().reshape(x.shape[0], -1) - self.center) / self.scale

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The scaled (and normalised) observation."""
        y = self._scaled(x)
        return y if self.norm is None else self.norm(y)

    def observe(self, x: torch.Tensor) -> None:
        """Update the running normalisation, if any."""
        if self.norm is not None:
            self.norm.update(self._scaled(x))

    def describe(self) -> str:
        """``'scale(4)'`` or ``'scale+norm(4)'``."""
        return f"scale{'+norm' if self.norm is not None else ''}({self.out_features})"


class OneHotEncoder(Encoder):
    """Each coordinate rounded onto its integer range and one-hot encoded, codes concatenated.

    Coordinate ``i`` takes ``sizes[i]`` values ``low[i], low[i] + 1, ...``; a value is
    rounded to the nearest and clamped into the range (a float's ``6e-17`` is a ``0``).

    Args:
        low: the smallest value of each coordinate.
        sizes: the number of values of each coordinate.
    """

    low: torch.Tensor
    sizes: torch.Tensor
    offsets: torch.Tensor

    def __init__(
        self, low: Sequence[float] | np.ndarray, sizes: Sequence[int] | np.ndarray
    ) -> None:
        """Precompute the offsets of the codes."""
        super().__init__()
        lo = np.asarray(low, dtype=np.float64).ravel()
        n = np.maximum(np.asarray(sizes, dtype=np.int64).ravel(), 1)
        self.in_features, self.out_features = int(lo.size), int(n.sum())
        offsets = np.concatenate(([0], np.cumsum(n)[:-1]))
        self.register_buffer("low", torch.tensor(lo, dtype=torch.float32))
        self.register_buffer("sizes", torch.tensor(n, dtype=torch.int64))
        self.register_buffer("offsets", torch.tensor(offsets, dtype=torch.int64))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The concatenated one-hot codes ``[B, sum(sizes)]``."""
        x = x.float().reshape(x.shape[0], -1)
        k = torch.round(x - self.low).long()
        k = torch.minimum(k.clamp(min=0), self.sizes - 1) + self.offsets
        out = torch.zeros(x.shape[0], self.out_features, dtype=torch.float32, device=x.device)
        return out.scatter_(1, k, 1.0)

    def describe(self) -> str:
        """``'onehot(23)'``."""
        return f"onehot({self.out_features})"


def image_layout(shape: Sequence[int]) -> tuple[int, int, int, bool] | None:
    """``(height, width, channels, channels_last)`` of an image shape, or None.

    ``(H, W)`` is one channel, ``(H, W, C)`` with ``C <= 4`` channels last, ``(C, H, W)``
    with ``C <= 4`` channels first (stacked frames).

    Example:
        >>> image_layout((7, 7, 3)), image_layout((4, 84, 84)), image_layout((2835,))
        ((7, 7, 3, True), (84, 84, 4, False), None)
    """
    s = tuple(int(v) for v in shape)
    if len(s) == 2:
        return s[0], s[1], 1, True
    if len(s) == 3 and s[2] <= 4:
        return s[0], s[1], s[2], True
    if len(s) == 3 and s[0] <= 4:
        return s[1], s[2], s[0], False
    return None


class ImageEncoder(Encoder):
    """A CNN over an image ``Box`` (see the module docstring for which one).

    Args:
        shape: the space's shape (see :func:`image_layout`).
        low, high: the space's bounds (used to scale large images to ``[0, 1]``).

    Example:
        >>> enc = ImageEncoder((7, 7, 3), 0, 255)
        >>> enc.describe(), enc(torch.zeros(2, 147)).shape
        ('cnn-minigrid(7x7x3)', torch.Size([2, 64]))
    """

    def __init__(self, shape: Sequence[int], low: Any, high: Any) -> None:
        """Build the convolutions and measure their output size."""
        super().__init__()
        layout = image_layout(shape)
        if layout is None:
            raise ConfigError(
                f"expected an image shape (H, W), (H, W, C) or (C, H, W) with C <= 4, "
                f"actually: {tuple(shape)}"
            )
        h, w, c, self.channels_last = layout
        if min(h, w) < 4:
            raise ConfigError(f"expected an image of at least 4 x 4 for a CNN, actually: {h} x {w}")
        self.shape, self.hwc = tuple(int(v) for v in shape), (h, w, c)
        self.in_features = int(np.prod(self.shape))
        self.large = min(h, w) >= LARGE_IMAGE
        lo = float(np.min(low))
        hi = float(np.max(high))
        scalable = self.large and np.isfinite(lo) and np.isfinite(hi) and hi > lo
        self.offset, self.divisor = (lo, hi - lo) if scalable else (0.0, 1.0)
        layers: list[nn.Module]
        if self.large:
            layers = [
                layer_init(nn.Conv2d(c, 32, 8, stride=4)),
                nn.ReLU(),
                layer_init(nn.Conv2d(32, 64, 4, stride=2)),
                nn.ReLU(),
                layer_init(nn.Conv2d(64, 64, 3, stride=1)),
                nn.ReLU(),
                nn.Flatten(),
            ]
        else:
            layers = [layer_init(nn.Conv2d(c, 16, 2)), nn.ReLU()]
            if min(h, w) - 1 >= 6:  # the pool leaves room for the two 2x2 convolutions
                layers.append(nn.MaxPool2d(2))
            layers += [
                layer_init(nn.Conv2d(16, 32, 2)),
                nn.ReLU(),
                layer_init(nn.Conv2d(32, 64, 2)),
                nn.ReLU(),
                nn.Flatten(),
            ]
        conv = nn.Sequential(*layers)
        with torch.no_grad():
            size = int(conv(torch.zeros(1, c, h, w)).shape[1])
        if self.large:
            conv.append(layer_init(nn.Linear(size, 512)))
            conv.append(nn.ReLU())
            size = 512
        self.conv, self.out_features = conv, size

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The CNN features of flat images ``[B, H*W*C]``."""
        img = x.float().reshape(x.shape[0], *self.shape)
        if len(self.shape) == 2:
            img = img.unsqueeze(1)
        elif self.channels_last:
            img = img.permute(0, 3, 1, 2)
        if self.divisor != 1.0 or self.offset != 0.0:
            img = (img - self.offset) / self.divisor
        return self.conv(img)

    def describe(self) -> str:
        """``'cnn-nature(84x84x4)'`` or ``'cnn-minigrid(7x7x3)'``."""
        h, w, c = self.hwc
        return f"cnn-{'nature' if self.large else 'minigrid'}({h}x{w}x{c})"


class DictEncoder(Encoder):
    """Each key of a ``Dict`` encoded by its own encoder, features concatenated in key order.

    Args:
        encoders: ``(key, encoder)`` pairs in the space's key order (the raw flat order).
    """

    def __init__(self, encoders: Sequence[tuple[str, Encoder]]) -> None:
        """Keep the encoders and their column ranges."""
        super().__init__()
        self.keys = tuple(k for k, _ in encoders)
        self.parts = nn.ModuleList(e for _, e in encoders)
        self.widths = [e.in_features for _, e in encoders]
        self.in_features = sum(self.widths)
        self.out_features = sum(e.out_features for _, e in encoders)

    def _split(self, x: torch.Tensor) -> tuple[torch.Tensor, ...]:
        return torch.split(x.reshape(x.shape[0], -1), self.widths, dim=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Every key's features, concatenated."""
        return torch.cat([e(p) for e, p in zip(self.parts, self._split(x), strict=True)], dim=1)

    def observe(self, x: torch.Tensor) -> None:
        """Each key's encoder observes its columns."""
        for e, p in zip(self.parts, self._split(x), strict=True):
            e.observe(p)  # type: ignore[operator]

    def describe(self) -> str:
        """``'dict(a: onehot(3), b: scale(2))'``."""
        inner = ", ".join(
            f"{k}: {e.describe()}"  # type: ignore[operator]
            for k, e in zip(self.keys, self.parts, strict=True)
        )
        return f"dict({inner})"


# -- the choice ----------------------------------------------------------------------------
def _too_large(space: spaces.Space[Any], what: str, size: int, hint: str) -> ConfigError:
    return ConfigError(
        f"expected an encoded observation of at most {MAX_INPUTS:,} inputs, actually: {what} of "
        f"{space} would have {size:,}; {hint}"
    )


def _is_image(space: spaces.Box) -> bool:
    layout = image_layout(space.shape)
    return (
        layout is not None
        and space.dtype == np.uint8
        and min(layout[0], layout[1]) >= MIN_IMAGE
        and not (len(space.shape) == 2 and min(space.shape) < LARGE_IMAGE)
    )


def _box(space: spaces.Box, encoding: str, normalize: bool, max_inputs: int) -> Encoder:
    if encoding == "auto":
        if _is_image(space):
            encoding = "cnn"
        elif is_grid(space) and int(grid_values(space).sum()) <= max_inputs:
            encoding = "onehot"
        else:
            encoding = "scale"
    if encoding == "cnn":
        return ImageEncoder(space.shape, space.low, space.high)
    if encoding == "onehot":
        if not space.is_bounded():
            raise ConfigError(
                f"expected finite observation bounds for the onehot encoding, actually: {space}"
            )
        sizes = grid_values(space)
        if int(sizes.sum()) > max_inputs:
            raise _too_large(
                space, "the one-hot encoding", int(sizes.sum()), "use encoding 'scale' or 'auto'"
            )
        return OneHotEncoder(np.floor(np.asarray(space.low, np.float64).ravel() + 0.5), sizes)
    size = int(np.prod(space.shape))
    if size > max_inputs:
        raise _too_large(space, "the flattened observation", size, "use encoding 'cnn' for images")
    return ScaleEncoder(space.low, space.high, normalize)


def make_encoder(
    space: spaces.Space[Any],
    encoding: str = "auto",
    *,
    normalize: bool = False,
    max_inputs: int = MAX_INPUTS,
) -> Encoder:
    """The encoder of ``space`` (see the module docstring for the rules).

    Args:
        space: the base observation space (the product's ``"obs"`` part).
        encoding: one of :data:`ENCODINGS`.
        normalize: running normalisation of the scaled ``Box`` vectors.
        max_inputs: the largest encoded input allowed.

    Raises:
        ConfigError: an unknown encoding, a space kind without an encoder, an encoding the
            space cannot take, or an input larger than ``max_inputs``.

    Example:
        >>> make_encoder(spaces.Box(0, 255, (7, 7, 3), np.uint8)).describe()
        'cnn-minigrid(7x7x3)'
        >>> make_encoder(spaces.Box(0, 1, (2,))).describe()
        'scale(2)'
    """
    if encoding not in ENCODINGS:
        raise ConfigError(f"expected an encoding in {ENCODINGS}, actually: {encoding!r}")
    if isinstance(space, spaces.Dict):
        if not space.spaces:
            raise ConfigError(f"expected a Dict observation space with keys, actually: {space}")
        parts = [
            (str(k), make_encoder(s, encoding, normalize=normalize, max_inputs=max_inputs))
            for k, s in space.spaces.items()
        ]
        enc: Encoder = DictEncoder(parts)
    elif isinstance(space, spaces.Discrete):
        if int(space.n) > max_inputs:
            raise _too_large(space, "the one-hot encoding", int(space.n), "use a smaller space")
        enc = OneHotEncoder([int(space.start)], [int(space.n)])
    elif isinstance(space, spaces.MultiDiscrete):
        nvec = np.asarray(space.nvec, dtype=np.int64).ravel()
        if int(nvec.sum()) > max_inputs:
            raise _too_large(space, "the one-hot encoding", int(nvec.sum()), "use a smaller space")
        enc = OneHotEncoder(np.asarray(space.start, dtype=np.float64).ravel(), nvec)
    elif isinstance(space, spaces.MultiBinary):
        n = int(np.prod(space.shape))
        enc = ScaleEncoder(np.zeros(n), np.ones(n), normalize)
    elif isinstance(space, spaces.Box):
        enc = _box(space, encoding, normalize, max_inputs)
    else:
        flat_size(space)  # raises the sentence for unsupported kinds
        raise AssertionError("unreachable")  # pragma: no cover
    if enc.out_features > max_inputs:
        raise _too_large(space, f"the {enc.describe()} encoding", enc.out_features, "")
    return enc
