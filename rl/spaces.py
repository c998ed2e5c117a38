"""Observation spaces that say what their values are, for the encoders that read them.

A float ``Box`` does not say whether its coordinates are continuous (a point in the unit
square, a pendulum's ``cos θ``) or integer cells of a grid stored as floats (Sapientino's
``(x, y, cos, sin)`` with four headings, the office world's ``(x, y)``): the bounds alone
cannot tell ``Box(-1, 1)`` of a pendulum from a heading in ``{-1, 0, 1}``.  An environment
whose coordinates take integer values declares its observation space a :class:`GridBox`;
the network encoders (:mod:`ldlf.rl.agents.encoders`) then one-hot encode each coordinate
(as for ``MultiDiscrete``) instead of scaling it.  Every other part of gymnasium sees an
ordinary ``Box``.

Example:
    >>> import numpy as np
    >>> space = GridBox(np.array([-0.5, -1.0], np.float32), np.array([9.5, 1.0], np.float32))
    >>> isinstance(space, spaces.Box), grid_values(space).tolist()
    (True, [10, 3])
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

__all__ = ["GridBox", "is_grid", "grid_values"]


class GridBox(spaces.Box):
    """A ``Box`` whose every coordinate takes integer values (float storage allowed).

    The bounds may be the integers themselves or the cells around them (``[-0.5, w - 0.5]``
    for columns ``0..w-1``); :func:`grid_values` rounds them outwards as the tabular index
    does.  Built like a ``Box``; it must be bounded.
    """

    def __init__(self, low: Any, high: Any, *args: Any, **kwargs: Any) -> None:
        """A ``Box(low, high, ...)`` declared integer-valued."""
        super().__init__(low, high, *args, **kwargs)
        if not self.is_bounded():
            raise ValueError(f"expected finite bounds for a GridBox, actually: {low}, {high}")


def is_grid(space: spaces.Space[Any]) -> bool:
    """Whether ``space`` is a ``Box`` of integer values: a :class:`GridBox` or an integer dtype."""
    return isinstance(space, spaces.Box) and (
        isinstance(space, GridBox) or np.issubdtype(space.dtype, np.integer)
    )


def grid_values(space: spaces.Box) -> np.ndarray:
    """The number of integer values of each coordinate of a bounded ``Box``, flattened."""
    low = np.floor(np.asarray(space.low, dtype=np.float64).ravel() + 0.5)
    high = np.ceil(np.asarray(space.high, dtype=np.float64).ravel() - 0.5)
    return np.maximum(high - low + 1, 1).astype(np.int64)
