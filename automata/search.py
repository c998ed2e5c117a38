"""Breadth-first discovery of states: the one search behind every construction.

Every automaton the compiler builds is explored from its initial state: the determinisation
of LDLf2NFA, the products, the reachable part handed to minimisation and the canonical
numbering.  Each of them discovers successors while it walks a state's transition diagram
(often while *building* that diagram, so a successor must get its number the moment it is
seen); :class:`Discovery` is that numbering, with the state limit checked at the moment a
new state appears.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterator
from typing import Generic, TypeVar

from ldlf.automata.memory import EVERY, check_memory
from ldlf.errors import AutomatonError

__all__ = ["Discovery", "DenseDiscovery"]

K = TypeVar("K", bound=Hashable)


class Discovery(Generic[K]):
    """States numbered in the order they are first seen; iterating visits them in that order.

    Iteration runs while numbers are handed out, so ``for i, key in discovery`` is a
    breadth-first search when the loop body calls :meth:`number` on the successors.

    Args:
        initial: the initial state (number 0).
        limit: the most states allowed (``None``: no limit).
        exceeded: called when a state beyond ``limit`` is seen; returns the exception
            to raise.

    Example:
        >>> d = Discovery(1)
        >>> for i, q in d:
        ...     for t in (2 * q % 7, 3 * q % 7):
        ...         _ = d.number(t)
        >>> d.order
        [1, 2, 3, 4, 6, 5]
    """

    __slots__ = ("order", "ids", "_limit", "_exceeded")

    def __init__(
        self,
        initial: K,
        limit: int | None = None,
        exceeded: Callable[[], Exception] | None = None,
    ) -> None:
        self.order: list[K] = [initial]
        self.ids: dict[K, int] = {initial: 0}
        self._limit = limit
        self._exceeded = exceeded

    def number(self, key: K) -> int:
        """The number of ``key``, a new one if it was not seen before."""
        i = self.ids.get(key)
        if i is None:
            i = len(self.order)
            if self._limit is not None and i >= self._limit:
                raise (self._exceeded or _default_exceeded(self._limit))()
            if not i & (EVERY - 1):
                check_memory(i)
            self.ids[key] = i
            self.order.append(key)
        return i

    def __len__(self) -> int:
        return len(self.order)

    def __iter__(self) -> Iterator[tuple[int, K]]:
        order = self.order
        i = 0
        while i < len(order):
            yield i, order[i]
            i += 1


class DenseDiscovery(Discovery[int]):
    """:class:`Discovery` of the states ``0..size-1``: ``ids`` is a list (-1: not seen).

    For the hot loops that read ``ids`` and ``order`` directly (a list index is cheaper
    than a dictionary look-up).

    Example:
        >>> d = DenseDiscovery(2, 3)
        >>> d.number(0), d.number(2), d.ids, d.order
        (1, 0, [1, -1, 0], [2, 0])
    """

    __slots__ = ()

    def __init__(
        self,
        initial: int,
        size: int,
        limit: int | None = None,
        exceeded: Callable[[], Exception] | None = None,
    ) -> None:
        super().__init__(initial, limit, exceeded)
        self.ids: list[int] = [-1] * size  # type: ignore[assignment]
        self.ids[initial] = 0

    def number(self, key: int) -> int:
        """The number of state ``key``, a new one if it was not seen before."""
        i = self.ids[key]
        if i < 0:
            i = len(self.order)
            if self._limit is not None and i >= self._limit:
                raise (self._exceeded or _default_exceeded(self._limit))()
            if not i & (EVERY - 1):
                check_memory(i)
            self.ids[key] = i
            self.order.append(key)
        return i


def _default_exceeded(limit: int) -> Callable[[], Exception]:
    return lambda: AutomatonError(f"expected at most {limit} states, actually more")
