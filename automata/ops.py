"""Language operations on DFAs: lazy product (then minimised), shortest accepted trace."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable

from ldlf.automata.bdd import MTBDD
from ldlf.automata.dfa import DFA
from ldlf.automata.minimize import minimize

__all__ = ["product", "product_all", "shortest_accepted", "load_into"]


def load_into(mgr: MTBDD, index: dict[str, int], dfa: DFA) -> list[int]:
    """Import the transition diagrams of ``dfa`` into ``mgr`` (terminals: state numbers)."""
    var_map = tuple(index[a] for a in dfa.atoms)
    return mgr.load(dfa.nodes, dfa.roots, var_map, int)


def product_all(dfas: list[DFA], accept: Callable[[tuple[bool, ...]], bool]) -> DFA:
    """The minimal DFA of the synchronous product of ``dfas``.

    Built on the fly from the initial tuple, over the union of the alphabets; a tuple of
    states accepts iff ``accept`` of the components' acceptance says so.
    """
    atoms = tuple(sorted({a for d in dfas for a in d.atoms}))
    index = {a: i for i, a in enumerate(atoms)}
    mgr = MTBDD(len(atoms))
    comps = [load_into(mgr, index, d) for d in dfas]
    pair_memo: dict[tuple[int, int], int] = {}
    wrap_memo: dict[int, int] = {}

    def pair(x: object, y: object) -> tuple[object, ...]:
        return (*x, y)  # type: ignore[misc]

    def diagram(states: tuple[int, ...]) -> int:
        node = mgr.map_leaves(lambda s: (s,), comps[0][states[0]], wrap_memo)
        for i in range(1, len(states)):
            node = mgr.apply(pair, node, comps[i][states[i]], pair_memo)
        return node

    start = tuple(d.initial for d in dfas)
    number = {start: 0}
    order = [start]
    raw: list[int] = []
    visited: set[int] = set()
    while len(raw) < len(order):
        node = diagram(order[len(raw)])
        raw.append(node)
        for leaf in mgr.new_leaves(node, visited):
            s = mgr.value[leaf]
            if s not in number:
                number[s] = len(order)
                order.append(s)
    memo: dict[int, int] = {}
    roots = tuple(mgr.map_leaves(number.__getitem__, r, memo) for r in raw)
    acc = tuple(
        accept(tuple(q in d.accepting for q, d in zip(s, dfas, strict=True))) for s in order
    )
    return minimize(atoms, mgr, roots, acc, reachable=True)


def product(a: DFA, b: DFA, accept: Callable[[bool, bool], bool]) -> DFA:
    """The minimal DFA of the product of two automata (e.g. ``and`` for intersection)."""
    return product_all([a, b], lambda flags: accept(flags[0], flags[1]))


def shortest_accepted(dfa: DFA) -> list[frozenset[str]] | None:
    """A shortest accepted trace (breadth-first), or None when the language is empty."""
    if dfa.initial in dfa.accepting:
        return []
    parent: dict[int, tuple[int, frozenset[str]]] = {}
    seen = {dfa.initial}
    queue = deque([dfa.initial])
    while queue:
        q = queue.popleft()
        for t in dfa.successors(q):
            if t in seen:
                continue
            seen.add(t)
            parent[t] = (q, dfa.example_letter(q, t))
            if t in dfa.accepting:
                trace: list[frozenset[str]] = []
                while t != dfa.initial:
                    t, letter = parent[t]
                    trace.append(letter)
                return trace[::-1]
            queue.append(t)
    return None
