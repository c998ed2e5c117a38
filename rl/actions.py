"""Discrete actions as gymnasium has them: an integer of the action space, nothing else.

``int(action)`` would take ``2.5`` (as 2), ``"2"`` and ``True``; gymnasium's
``Discrete.contains`` takes Python and NumPy integers only, so :func:`discrete_action` and
:func:`discrete_actions` do the same (and refuse ``bool``, which Python counts as an ``int``
but no policy means as an action index).
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["discrete_action", "discrete_actions"]


def discrete_action(action: Any, n: int) -> int:
    """``action`` as an int if it is an integer in ``[0, n)``.

    Raises:
        ValueError: a float, a string, a bool, an array that is not one integer, or an
            integer out of range ("expected ..., actually: ...").

    Example:
        >>> discrete_action(np.int64(3), 5)
        3
        >>> discrete_action(2.5, 5)
        Traceback (most recent call last):
        ...
        ValueError: expected an action in 0..4 (an integer of the action space), actually: 2.5
    """
    value = action
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    ok = isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)
    if not ok or not 0 <= int(value) < n:
        raise ValueError(
            f"expected an action in 0..{n - 1} (an integer of the action space), actually: "
            f"{action!r}"
        )
    return int(value)


def discrete_actions(actions: Any, num_envs: int, n: int) -> np.ndarray:
    """``actions`` as an integer array of shape ``(num_envs,)`` with values in ``[0, n)``.

    Raises:
        ValueError: another shape, a non-integer dtype (floats, strings, bools), or a value
            out of range.
    """
    a = np.asarray(actions)
    if a.shape != (num_envs,):
        raise ValueError(f"expected actions of shape ({num_envs},), actually: {a.shape}")
    if a.dtype.kind not in "iu":
        raise ValueError(
            f"expected integer actions (of the action space), actually: dtype {a.dtype}"
        )
    if a.size and (a.min() < 0 or a.max() >= n):
        raise ValueError(f"expected actions in 0..{n - 1}, actually: min {a.min()}, max {a.max()}")
    return a
