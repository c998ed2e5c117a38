"""Multi-terminal BDDs over the atoms of a formula: the symbolic alphabet of the compiler.

A node is an int.  Internal nodes test one variable (an atom, by its index in the sorted atom
tuple) and have a low (atom false) and a high (atom true) child; terminal nodes carry a
value (a DNF of successor formulas while compiling, a state or block number afterwards).
Nodes are hash-consed in one :class:`MTBDD` manager, so equal functions are equal ints and
``apply`` is memoised on node pairs.  A manager belongs to one construction; it holds no
global state.

Variable order is the sorted atom order, so a diagram only ever splits on the atoms a state
actually reads: ``G(a0 | … | a29)`` has 31 nodes, not 2^30 letters.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterator, Sequence
from typing import Any

__all__ = ["MTBDD"]


class MTBDD:
    """A manager of hash-consed multi-terminal decision diagrams.

    Args:
        nvars: the number of variables (atoms); variable i is tested before i + 1.

    Example:
        >>> m = MTBDD(2)
        >>> a = m.node(0, m.leaf(False), m.leaf(True))
        >>> b = m.node(1, m.leaf(False), m.leaf(True))
        >>> f = m.apply(lambda x, y: x and y, a, b, {})
        >>> m.evaluate(f, 0b11), m.evaluate(f, 0b01)
        (True, False)
    """

    def __init__(self, nvars: int) -> None:
        self.nvars = nvars
        self.var: list[int] = []
        self.lo: list[int] = []
        self.hi: list[int] = []
        self.value: list[Any] = []
        self._unique: dict[tuple[int, int, int], int] = {}
        self._leaves: dict[Hashable, int] = {}

    def __len__(self) -> int:
        return len(self.var)

    def leaf(self, value: Hashable) -> int:
        """The terminal node carrying ``value``."""
        n = self._leaves.get(value)
        if n is None:
            n = len(self.var)
            self.var.append(self.nvars)
            self.lo.append(-1)
            self.hi.append(-1)
            self.value.append(value)
            self._leaves[value] = n
        return n

    def node(self, v: int, lo: int, hi: int) -> int:
        """The node testing variable ``v`` (reduced: equal children give the child)."""
        if lo == hi:
            return lo
        key = (v, lo, hi)
        n = self._unique.get(key)
        if n is None:
            n = len(self.var)
            self.var.append(v)
            self.lo.append(lo)
            self.hi.append(hi)
            self.value.append(None)
            self._unique[key] = n
        return n

    def is_leaf(self, n: int) -> bool:
        """Whether node ``n`` is a terminal."""
        return self.var[n] == self.nvars

    def apply(
        self, fn: Callable[[Any, Any], Hashable], a: int, b: int, memo: dict[tuple[int, int], int]
    ) -> int:
        """Combine two diagrams pointwise with ``fn`` on their terminal values.

        ``memo`` must be kept by the caller per ``fn`` (it is the operation's cache).
        """
        var, lo, hi, nv = self.var, self.lo, self.hi, self.nvars
        # iterative post-order: diagrams are shallow, but this also keeps Python frames flat
        stack: list[tuple[int, int, int]] = [(a, b, 0)]
        out: list[int] = []
        while stack:
            x, y, phase = stack.pop()
            if phase == 0:
                r = memo.get((x, y))
                if r is not None:
                    out.append(r)
                    continue
                vx, vy = var[x], var[y]
                if vx == nv and vy == nv:
                    r = self.leaf(fn(self.value[x], self.value[y]))
                    memo[(x, y)] = r
                    out.append(r)
                    continue
                v = vx if vx < vy else vy
                x0, x1 = (lo[x], hi[x]) if vx == v else (x, x)
                y0, y1 = (lo[y], hi[y]) if vy == v else (y, y)
                stack.append((x, y, 1))
                stack.append((x1, y1, 0))
                stack.append((x0, y0, 0))
            else:
                r1 = out.pop()
                r0 = out.pop()
                v = min(var[x], var[y])
                r = self.node(v, r0, r1)
                memo[(x, y)] = r
                out.append(r)
        return out[0]

    def apply_all(self, fn: Callable[[tuple[Any, ...]], Hashable], parts: Sequence[int]) -> int:
        """Combine any number of diagrams pointwise: ``fn`` of the tuple of their values.

        One walk over the joint cofactors, so it costs ``len(parts)`` per node of the
        result -- where folding :meth:`apply` over the parts one at a time builds (and
        keeps as terminals) every partial tuple, quadratic in ``len(parts)``.

        Example:
            >>> m = MTBDD(1)
            >>> a = m.node(0, m.leaf(False), m.leaf(True))
            >>> f = m.apply_all(tuple, [a, m.leaf(7), a])
            >>> m.evaluate(f, 0), m.evaluate(f, 1)
            ((False, 7, False), (True, 7, True))
        """
        var, lo, hi, nv, value = self.var, self.lo, self.hi, self.nvars, self.value
        memo: dict[tuple[int, ...], int] = {}
        stack: list[tuple[tuple[int, ...], bool]] = [(tuple(parts), False)]
        while stack:
            key, expanded = stack.pop()
            if key in memo:
                continue
            v = min((var[x] for x in key), default=nv)
            if v == nv:
                memo[key] = self.leaf(fn(tuple(value[x] for x in key)))
                continue
            k0 = tuple(lo[x] if var[x] == v else x for x in key)
            k1 = tuple(hi[x] if var[x] == v else x for x in key)
            if expanded:
                memo[key] = self.node(v, memo[k0], memo[k1])
                continue
            stack.append((key, True))
            stack.append((k1, False))
            stack.append((k0, False))
        return memo[tuple(parts)]

    def map_leaves(self, fn: Callable[[Any], Hashable], a: int, memo: dict[int, int]) -> int:
        """The diagram ``a`` with every terminal value ``x`` replaced by ``fn(x)``."""
        return self._rebuild(a, memo, lambda n: self.leaf(fn(self.value[n])))

    def _rebuild(self, a: int, memo: dict[int, int], at_leaf: Callable[[int], int]) -> int:
        return self._post_order(a, memo, at_leaf, self.node)

    def _post_order(
        self,
        a: int,
        memo: dict[int, int],
        at_leaf: Callable[[int], int],
        at_node: Callable[[int, int, int], int],
    ) -> int:
        """Fold a diagram bottom-up: ``at_leaf(terminal)``, ``at_node(var, low, high)``.

        Iterative (diagrams may be as deep as there are atoms); ``memo`` maps visited nodes
        to their results, so shared sub-diagrams are folded once.
        """
        var, lo, hi, nv = self.var, self.lo, self.hi, self.nvars
        stack = [a]
        while stack:
            n = stack[-1]
            if n in memo:
                stack.pop()
                continue
            if var[n] == nv:
                memo[n] = at_leaf(n)
                stack.pop()
                continue
            r0 = memo.get(lo[n])
            r1 = memo.get(hi[n])
            if r0 is None or r1 is None:
                if r1 is None:
                    stack.append(hi[n])
                if r0 is None:
                    stack.append(lo[n])
                continue
            memo[n] = at_node(var[n], r0, r1)
            stack.pop()
        return memo[a]

    def leaves(self, a: int) -> list[int]:
        """Terminal nodes reachable from ``a``, in a fixed order (low branch first)."""
        seen: set[int] = set()
        return self.new_leaves(a, seen)

    def new_leaves(self, a: int, visited: set[int]) -> list[int]:
        """The terminals of ``a`` not under a node in ``visited``, low branch first.

        ``visited`` is updated.  In a breadth-first construction every terminal under an
        already visited node has already been discovered, so passing one set for the whole
        search makes it cost the number of distinct nodes, not the sum of diagram sizes --
        and keeps the discovery order of a plain search.
        """
        if a in visited:
            return []
        var, lo, hi, nv = self.var, self.lo, self.hi, self.nvars
        order: list[int] = []
        stack = [a]
        while stack:
            n = stack.pop()
            if n in visited:
                continue
            visited.add(n)
            if var[n] == nv:
                order.append(n)
            else:
                stack.append(hi[n])
                stack.append(lo[n])
        return order

    def evaluate(self, a: int, mask: int) -> Any:
        """The terminal value of ``a`` at the letter whose atom i is true iff bit i is set."""
        var, nv = self.var, self.nvars
        while var[a] != nv:
            a = self.hi[a] if (mask >> var[a]) & 1 else self.lo[a]
        return self.value[a]

    def paths(self, a: int) -> Iterator[tuple[dict[int, bool], Any]]:
        """Every path of ``a`` as (partial assignment, terminal value), low branch first."""
        stack: list[tuple[int, dict[int, bool]]] = [(a, {})]
        while stack:
            n, cube = stack.pop()
            if self.var[n] == self.nvars:
                yield cube, self.value[n]
                continue
            v = self.var[n]
            stack.append((self.hi[n], {**cube, v: True}))
            stack.append((self.lo[n], {**cube, v: False}))

    def export(
        self,
        a: int,
        leaf_code: Callable[[Any], int],
        nodes: list[tuple[int, int, int]],
        memo: dict[int, int],
    ) -> int:
        """Copy ``a`` into a flat table ``nodes`` of ``(var, lo, hi)`` rows.

        Terminals become negative codes ``-1 - leaf_code(value)``; internal nodes their row
        index (children always before parents).  Shared sub-diagrams are exported once.
        """

        def row(v: int, r0: int, r1: int) -> int:
            nodes.append((v, r0, r1))
            return len(nodes) - 1

        return self._post_order(a, memo, lambda n: -1 - leaf_code(self.value[n]), row)

    def load(
        self,
        nodes: tuple[tuple[int, int, int], ...],
        roots: tuple[int, ...],
        var_map: tuple[int, ...],
        leaf: Callable[[int], Hashable],
    ) -> list[int]:
        """Import a flat table (see :meth:`export`) into this manager.

        Args:
            nodes: the table (rows only point to earlier rows or to terminals).
            roots: the entries to import.
            var_map: the variable of this manager for each variable of the table
                (must be increasing, so the order is kept).
            leaf: the terminal value for each leaf code.

        Returns:
            The node of each entry of ``roots``.
        """
        rows: list[int] = []

        def entry(r: int) -> int:
            return self.leaf(leaf(-1 - r)) if r < 0 else rows[r]

        for v, r0, r1 in nodes:  # one pass in row order: children are already loaded
            rows.append(self.node(var_map[v], entry(r0), entry(r1)))
        return [entry(r) for r in roots]
