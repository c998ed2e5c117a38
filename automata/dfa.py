"""The DFA type: immutable, complete, with symbolic transitions and a fast ``step``.

A DFA's transitions are one flat table of decision-diagram rows ``(atom, low, high)`` (a
:class:`~ldlf.automata.rows.Rows`: packed columns that read as a sequence of triples); the
transition function of state q starts at ``roots[q]``, and a negative entry ``-1 - t`` means
"go to state t".  Automata built by :func:`ldlf.automata.compile` are minimal and numbered
canonically (state 0 is initial).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ldlf.automata.guards import Cube, guard_text, merge_cubes
from ldlf.automata.rows import Rows
from ldlf.errors import AutomatonError

__all__ = ["DFA"]

_TABLE_LIMIT = 20  # at most 2^20 letters per row in a dense table


@dataclass(frozen=True, eq=False)
class DFA:
    """A complete deterministic automaton over sets of atoms.

    Attributes:
        atoms: the alphabet's atoms, sorted; a letter is a set of them.
        nodes: decision-diagram rows ``(atom index, low, high)``: any sequence of triples
            is accepted, and kept as a :class:`~ldlf.automata.rows.Rows`.
        roots: per state, the entry of its transition diagram.
        accepting: the accepting states.
        initial: the initial state (0 for compiled automata).
    """

    atoms: tuple[str, ...]
    nodes: Sequence[tuple[int, int, int]]
    roots: tuple[int, ...]
    accepting: frozenset[int]
    initial: int = 0
    _rows: Rows = field(init=False, repr=False, compare=False)
    _index: dict[str, int] = field(init=False, repr=False, compare=False)
    _cache: dict[tuple[int, int], int] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = len(self.roots)
        if n == 0:
            raise AutomatonError("expected at least one state, actually: none")
        if list(self.atoms) != sorted(set(self.atoms)):
            raise AutomatonError(f"expected sorted, distinct atoms, actually: {self.atoms}")
        if not 0 <= self.initial < n:
            raise AutomatonError(
                f"expected an initial state in 0..{n - 1}, actually: {self.initial}"
            )
        bad = [q for q in self.accepting if not 0 <= q < n]
        if bad:
            raise AutomatonError(f"expected accepting states in 0..{n - 1}, actually: {bad}")
        try:
            rows = Rows.of(self.nodes)
        except (TypeError, ValueError, OverflowError) as exc:
            raise AutomatonError(
                f"expected diagram rows (atom, low, high), actually: {exc}"
            ) from None
        object.__setattr__(self, "nodes", rows)
        object.__setattr__(self, "_rows", rows)
        if rows:  # checked as arrays: compiled automata have millions of rows
            var, low, high = rows.columns()
            index = np.arange(len(rows))
            bad_var = (var < 0) | (var >= len(self.atoms))
            bad_lo = (low >= index) | (low < -n)
            bad_hi = (high >= index) | (high < -n)
            if bad_var.any() or bad_lo.any() or bad_hi.any():
                i = int(np.flatnonzero(bad_var | bad_lo | bad_hi)[0])
                v, lo, hi = rows[i]
                if bad_var[i]:
                    raise AutomatonError(f"expected an atom index in row {i}, actually: {v}")
                child = lo if bad_lo[i] else hi
                raise AutomatonError(
                    f"expected row {i} to point to earlier rows or states, actually: {child}"
                )
        m = len(rows)
        for r in self.roots:
            if r >= m or -1 - r >= n:
                raise AutomatonError(f"expected a diagram entry, actually: {r}")
        object.__setattr__(self, "_index", {a: i for i, a in enumerate(self.atoms)})
        object.__setattr__(self, "_cache", {})

    # -- basic API ------------------------------------------------------------------------
    @property
    def num_states(self) -> int:
        """The number of states (the sink included)."""
        return len(self.roots)

    @property
    def states(self) -> range:
        """The states, ``0 .. num_states - 1``."""
        return range(len(self.roots))

    def letter_mask(self, letter: Iterable[str]) -> int:
        """The bitmask of a letter (bit i = ``atoms[i]``); atoms not in the alphabet are ignored."""
        if isinstance(letter, str):
            raise TypeError(f"expected a letter as a set of atom names, actually: {letter!r}")
        mask = 0
        index = self._index
        for a in letter:
            i = index.get(a)
            if i is not None:
                mask |= 1 << i
        return mask

    def step_mask(self, q: int, mask: int) -> int:
        """The successor of ``q`` on the letter with bitmask ``mask``."""
        key = (q, mask)
        t = self._cache.get(key)
        if t is None:
            n = self.roots[q]
            rows = self._rows
            var, lo, hi = rows.var, rows.lo, rows.hi
            while n >= 0:
                n = hi[n] if (mask >> var[n]) & 1 else lo[n]
            t = -1 - n
            self._cache[key] = t
        return t

    def step(self, q: int, letter: Iterable[str]) -> int:
        """The successor of ``q`` on ``letter`` (a set of true atom names; others ignored)."""
        return self.step_mask(q, self.letter_mask(letter))

    def run(self, trace: Iterable[Iterable[str]]) -> list[int]:
        """The states visited on ``trace``, the initial one included."""
        q = self.initial
        out = [q]
        for letter in trace:
            q = self.step(q, letter)
            out.append(q)
        return out

    def accepts(self, trace: Iterable[Iterable[str]]) -> bool:
        """Whether the automaton accepts the finite trace (a sequence of letters)."""
        q = self.initial
        for letter in trace:
            q = self.step(q, letter)
        return q in self.accepting

    # -- structure ------------------------------------------------------------------------
    def cubes(self, q: int) -> dict[int, list[Cube]]:
        """Per successor of ``q``: the disjoint cubes of the diagram leading to it."""
        out: dict[int, list[Cube]] = {}
        stack: list[tuple[int, tuple[tuple[int, bool], ...]]] = [(self.roots[q], ())]
        while stack:
            n, lits = stack.pop()
            if n < 0:
                out.setdefault(-1 - n, []).append(frozenset(lits))
                continue
            v, lo, hi = self.nodes[n]
            stack.append((hi, (*lits, (v, True))))
            stack.append((lo, (*lits, (v, False))))
        return out

    def successors(self, q: int) -> list[int]:
        """The distinct successors of ``q``, sorted (linear in the diagram, not its paths)."""
        found: set[int] = set()
        seen: set[int] = set()
        stack = [self.roots[q]]
        while stack:
            n = stack.pop()
            if n < 0:
                found.add(-1 - n)
            elif n not in seen:
                seen.add(n)
                _, lo, hi = self.nodes[n]
                stack.append(lo)
                stack.append(hi)
        return sorted(found)

    def transitions(self, q: int) -> list[tuple[str, int]]:
        """Symbolic edges of ``q``: ``(guard in formula syntax, target)``, one per target.

        Guards are sums of prime implicants: every literal that can be dropped without
        letting in a letter that leads elsewhere is dropped.  (Functions with no small sum of
        products, such as the parity of many atoms, get long guards: the diagram itself,
        used by :meth:`step` and :meth:`successors`, stays small.)
        """
        return [(guard_text(cs, self.atoms), t) for t, cs in self.guard_cubes(q)]

    def guard_cubes(self, q: int) -> list[tuple[int, list[Cube]]]:
        """Per successor of ``q`` (sorted): the merged prime cubes of :meth:`transitions`."""
        if self._ordered:
            primes = self._path_primes(q)
        else:
            primes = {t: {self._expand(q, c, t) for c in cs} for t, cs in self.cubes(q).items()}
        return [(t, merge_cubes(ps)) for t, ps in sorted(primes.items())]

    def _expand(self, q: int, cube: Cube, t: int) -> Cube:
        for lit in sorted(cube, reverse=True):
            smaller = cube - {lit}
            if self._only_to(q, dict(smaller), t):
                cube = smaller
        return cube

    def _only_to(self, q: int, assign: dict[int, bool], t: int) -> bool:
        """Do all letters agreeing with ``assign`` lead from ``q`` to ``t``?"""
        stack = [self.roots[q]]
        seen: set[int] = set()
        while stack:
            n = stack.pop()
            if n < 0:
                if -1 - n != t:
                    return False
                continue
            if n in seen:
                continue
            seen.add(n)
            v, lo, hi = self.nodes[n]
            val = assign.get(v)
            if val is None:
                stack.extend((lo, hi))
            else:
                stack.append(hi if val else lo)
        return True

    @cached_property
    def _ordered(self) -> bool:
        """Do the atom indices grow strictly along every diagram edge (compiled diagrams)?"""
        if not self._rows:
            return True
        var, low, high = self._rows.columns()
        for child in (low, high):
            inner = child >= 0
            if (var[child[inner]] <= var[inner]).any():
                return False
        return True

    def _path_primes(self, q: int) -> dict[int, set[Cube]]:
        """:meth:`_expand` of every path of an ordered diagram, without walking from the root.

        A path's literals are dropped from the deepest up, exactly as :meth:`_expand` does;
        in an ordered diagram the letters that agree with the other literals reach the
        path's node of the dropped atom, so only its two children are checked, under the
        literals already decided below it (memoised per path: they do not change).  The
        cost is the sum of the path lengths plus the nodes checked, not a walk per literal.
        """
        lo, hi = self._rows.lo, self._rows.hi
        out: dict[int, set[Cube]] = {}
        path: list[tuple[int, bool]] = []  # (node, branch taken) from the root
        stack: list[tuple[int, int, bool]] = [(self.roots[q], 0, False)]
        while stack:
            n, depth, branch = stack.pop()
            del path[depth:]
            if depth:
                path[depth - 1] = (path[depth - 1][0], branch)
            if n >= 0:
                path.append((n, False))
                stack.append((hi[n], depth + 1, True))
                stack.append((lo[n], depth + 1, False))
                continue
            t = -1 - n
            out.setdefault(t, set()).add(self._prime_of_path(path, t))
        return out

    def _prime_of_path(self, path: list[tuple[int, bool]], t: int) -> Cube:
        """:meth:`_expand` of the path's cube, for an ordered diagram (see :meth:`_path_primes`)."""
        rows = self._rows
        var, lo, hi = rows.var, rows.lo, rows.hi
        single = self._single_targets
        assign: dict[int, bool] = {}
        # per node below the atom being dropped: do all letters agreeing with ``assign``
        # lead from it to t?  (They depend only on literals below it, which are decided.)
        memo: dict[int, bool] = {}
        deepest = -1  # the largest kept atom index (none yet)
        for node, taken in reversed(path):
            todo = [lo[node], hi[node]]
            seen: list[int] = []  # marked True provisionally, unmarked if a path fails
            ok = True
            while todo:
                m = todo.pop()
                if m < 0:
                    if -1 - m != t:
                        ok = False
                        break
                    continue
                r = memo.get(m)
                if r is None and var[m] > deepest:  # no literal below: every path is free
                    r = memo[m] = single[m] == t
                if r is True:
                    continue
                if r is False:
                    ok = False
                    break
                memo[m] = True
                seen.append(m)
                val = assign.get(var[m])
                if val is None:
                    todo.extend((lo[m], hi[m]))
                else:
                    todo.append(hi[m] if val else lo[m])
            if not ok:
                for m in seen:
                    del memo[m]
                assign[var[node]] = taken
                deepest = max(deepest, var[node])
        return frozenset(assign.items())

    @cached_property
    def _single_targets(self) -> list[int]:
        """Per diagram row: the one state all its paths lead to, or -1 if several."""
        rows = self._rows
        lo, hi = rows.lo, rows.hi
        single: list[int] = []
        for i in range(len(rows)):
            a = -1 - lo[i] if lo[i] < 0 else single[lo[i]]
            b = -1 - hi[i] if hi[i] < 0 else single[hi[i]]
            single.append(a if a == b else -1)
        return single

    @property
    def num_transitions(self) -> int:
        """The number of symbolic edges (distinct (source, target) pairs)."""
        return sum(len(self.successors(q)) for q in self.states)

    def is_trap(self, q: int) -> bool:
        """Every letter leads from ``q`` back to ``q``."""
        return self.roots[q] == -1 - q

    @property
    def sinks(self) -> frozenset[int]:
        """Rejecting traps: once there, the trace can never be accepted."""
        return frozenset(q for q in self.states if self.is_trap(q) and q not in self.accepting)

    def table(self) -> np.ndarray:
        """Dense transitions: ``table[q, mask]`` (for ≤ 20 atoms), an int32 array."""
        k = len(self.atoms)
        if k > _TABLE_LIMIT:
            raise AutomatonError(
                f"expected at most {_TABLE_LIMIT} atoms for a dense table, actually: {k}"
            )
        out = np.empty((self.num_states, 1 << k), dtype=np.int32)
        masks = np.arange(1 << k, dtype=np.int64)
        for q in self.states:
            # push the letters down the diagram: each node gets the masks that reach it
            stack: list[tuple[int, np.ndarray]] = [(self.roots[q], masks)]
            while stack:
                n, sel = stack.pop()
                if n < 0:
                    out[q, sel] = -1 - n
                    continue
                v, lo, hi = self.nodes[n]
                bit = ((sel >> v) & 1).astype(bool)
                stack.append((lo, sel[~bit]))
                stack.append((hi, sel[bit]))
        return out

    def example_letter(self, q: int, target: int) -> frozenset[str]:
        """A letter leading from ``q`` to ``target`` (the fewest true atoms on a path)."""
        # shortest-by-true-atoms path to the target, by a fold over the diagram's nodes
        best: dict[int, tuple[int, ...] | None] = {}
        order: list[int] = []
        stack = [self.roots[q]]
        while stack:  # nodes reachable from the root, children after parents
            n = stack.pop()
            if n >= 0 and n not in best:
                best[n] = None
                order.append(n)
                _, lo, hi = self.nodes[n]
                stack.extend((lo, hi))
        for n in sorted(order):  # rows point to earlier rows: increasing order is bottom-up
            v, lo, hi = self.nodes[n]
            low = self._reach(lo, target, best)
            high = self._reach(hi, target, best)
            cands = [c for c in (low, None if high is None else (*high, v)) if c is not None]
            best[n] = min(cands, key=len) if cands else None
        path = self._reach(self.roots[q], target, best)
        if path is None:
            raise AutomatonError(f"expected an edge {q} -> {target}, actually: none")
        return frozenset(self.atoms[v] for v in path)

    @staticmethod
    def _reach(
        n: int, target: int, best: dict[int, tuple[int, ...] | None]
    ) -> tuple[int, ...] | None:
        if n < 0:
            return () if -1 - n == target else None
        return best[n]

    # -- equality -------------------------------------------------------------------------
    def _identity(self) -> tuple[object, ...]:
        return (self.atoms, self.nodes, self.roots, self.accepting, self.initial)

    def __eq__(self, other: object) -> bool:
        """Structural equality (for canonical minimal DFAs: same language, same atoms)."""
        return isinstance(other, DFA) and self._identity() == other._identity()

    def __hash__(self) -> int:
        return hash(self._identity())

    def __getstate__(self) -> dict[str, object]:
        return {
            "atoms": self.atoms,
            "nodes": self.nodes,
            "roots": self.roots,
            "accepting": self.accepting,
            "initial": self.initial,
        }

    def __setstate__(self, state: dict[str, object]) -> None:
        for k, v in state.items():
            object.__setattr__(self, k, v)
        self.__post_init__()

    def __repr__(self) -> str:
        return (
            f"DFA(atoms={self.atoms}, states={self.num_states}, accepting={sorted(self.accepting)})"
        )

    # -- exports and language operations (thin, defined in their own modules) --------------
    def to_dot(self, *, hide_sink: bool = False, name: str = "dfa") -> str:
        """Graphviz DOT text (see :func:`ldlf.automata.export.to_dot`)."""
        from ldlf.automata.export import to_dot

        return to_dot(self, hide_sink=hide_sink, name=name)

    def to_json(self) -> str:
        """JSON text: atoms, initial, accepting, transitions."""
        from ldlf.automata.export import to_json

        return to_json(self)

    @classmethod
    def from_json(
        cls, text: str, *, filename: str | None = None, max_states: int | None = None
    ) -> DFA:
        """Read :meth:`to_json` text back (see :func:`ldlf.automata.edges.from_json`)."""
        from ldlf.automata.edges import from_json
        from ldlf.automata.reading import DEFAULT_MAX_STATES

        limit = DEFAULT_MAX_STATES if max_states is None else max_states
        return from_json(text, filename=filename, max_states=limit)

    def to_mona(self) -> str:
        """MONA's external DFA format (see :func:`ldlf.automata.mona.to_mona`)."""
        from ldlf.automata.mona import to_mona

        return to_mona(self)

    @classmethod
    def from_mona(
        cls,
        text: str,
        *,
        lower: bool = False,
        filename: str | None = None,
        max_states: int | None = None,
    ) -> DFA:
        """Read a DFA that MONA wrote (see :func:`ldlf.automata.mona.from_mona`)."""
        from ldlf.automata.mona import from_mona
        from ldlf.automata.reading import DEFAULT_MAX_STATES

        limit = DEFAULT_MAX_STATES if max_states is None else max_states
        return from_mona(text, lower=lower, filename=filename, max_states=limit)

    def to_rm(self, reward: float = 1.0, *, reward_on: str = "accepting") -> str:
        """Reward-machine text (see :func:`ldlf.automata.reward_machine.to_rm`)."""
        from ldlf.automata.reward_machine import to_rm

        return to_rm(self, reward, reward_on=reward_on)

    def with_atoms(self, atoms: Iterable[str]) -> DFA:
        """The same automaton over a larger alphabet (the new atoms are never read).

        Example:
            >>> from ldlf import automata
            >>> automata.compile("F a").with_atoms(["a", "b"]).atoms
            ('a', 'b')
        """
        new = tuple(sorted(set(atoms)))
        missing = set(self.atoms) - set(new)
        if missing:
            raise AutomatonError(
                f"expected an alphabet containing {sorted(self.atoms)}, "
                f"actually missing: {sorted(missing)}"
            )
        if new == self.atoms:
            return self
        index = {a: i for i, a in enumerate(new)}
        remap = np.array([index[a] for a in self.atoms], dtype=np.int64)  # increasing
        var, lo, hi = self._rows.columns()
        nodes = Rows.from_numpy(remap[var] if len(var) else var, lo, hi)
        return DFA(new, nodes, self.roots, self.accepting, self.initial)

    def complement(self) -> DFA:
        """The automaton of the complement language (same atoms, same numbering)."""
        return DFA(
            self.atoms,
            self.nodes,
            self.roots,
            frozenset(self.states) - self.accepting,
            self.initial,
        )

    def intersection(self, other: DFA, *, max_states: int | None = None) -> DFA:
        """The minimal DFA of the traces both automata accept (at most ``max_states``)."""
        from ldlf.automata.ops import product

        return product(self, other, lambda x, y: x and y, max_states=max_states)

    def union(self, other: DFA, *, max_states: int | None = None) -> DFA:
        """The minimal DFA of the traces either automaton accepts (at most ``max_states``)."""
        from ldlf.automata.ops import product

        return product(self, other, lambda x, y: x or y, max_states=max_states)

    def is_empty(self) -> bool:
        """No trace is accepted."""
        return self.witness() is None

    def witness(self) -> list[frozenset[str]] | None:
        """A shortest accepted trace, or None if the language is empty."""
        from ldlf.automata.ops import shortest_accepted

        return shortest_accepted(self)

    def equivalent(self, other: DFA, *, max_states: int | None = None) -> bool:
        """Same language (over the union of both alphabets)."""
        return self.counterexample(other, max_states=max_states) is None

    def counterexample(
        self, other: DFA, *, max_states: int | None = None
    ) -> list[frozenset[str]] | None:
        """A shortest trace accepted by exactly one of the two automata, or None.

        Raises:
            AutomatonError: the product of the two reached more than ``max_states`` states.
        """
        from ldlf.automata.ops import product, shortest_accepted

        diff = product(self, other, lambda x, y: x != y, max_states=max_states)
        return shortest_accepted(diff)
