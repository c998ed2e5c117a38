"""Minimisation by partition refinement on symbolic transitions, and canonical numbering.

Two states are equivalent iff they agree on acceptance and, on every letter, go to
equivalent states.  With transitions as reduced ordered decision diagrams this is a test of
identity: relabel each state's diagram with the current block numbers (terminals become
blocks, equal branches merge) and the pair (block, relabelled diagram) is the state's
signature.  Refining until the number of blocks is stable (Moore's algorithm, on diagrams
instead of letters) yields the coarsest congruence: the minimal DFA.  Guards are never
expanded to letters.

The automaton is a :class:`~ldlf.automata.flat.Flat` table whose rows come children first,
so one round is a single pass over the rows in index order: each row's class is looked up
from its children's classes in a table local to the round (integer keys, no hash-consing in
a shared manager).  The round in which nothing splits *is* the quotient: its class table is
the minimal automaton's diagram table.  Rounds are cheap on (nearly) minimal input -- on an
already minimal product the first round usually separates every state and the second
confirms it.

Numbering is canonical: breadth-first from the initial state, successors in the order of
their first appearance in the diagram (atoms in sorted order, the false branch first), so
the same language over the same atoms always gets the same numbers, rows and
:class:`~ldlf.automata.dfa.DFA`.
"""

from __future__ import annotations

import sys

from ldlf.automata.bdd import MTBDD
from ldlf.automata.dfa import DFA
from ldlf.automata.flat import Flat, from_diagrams
from ldlf.automata.search import Discovery

__all__ = ["minimize", "canonical_dfa", "refine", "canonical", "reachable_part"]


def refine(aut: Flat) -> Flat:
    """The minimal automaton of ``aut``, every state of which must be reachable.

    States of the result are numbered by block (not canonically); its rows are the classes
    of the stable round, children first.
    """
    var, lo, hi, roots = aut.var, aut.lo, aut.hi, aut.roots
    acc = aut.accepting
    n = len(roots)
    kinds = sorted(set(acc))
    block = [kinds.index(a) for a in acc] if len(kinds) > 1 else [0] * n
    count = len(kinds)
    nrows = len(var)
    while True:
        cls = [0] * nrows
        # a row's class is keyed by (variable, low class, high class) packed into one int
        w = nrows + count + 1
        table: dict[int, int] = {}
        get = table.get
        for i in range(nrows):
            x = lo[i]
            y = hi[i]
            x = cls[x] if x >= 0 else ~block[~x]
            y = cls[y] if y >= 0 else ~block[~y]
            if x == y:
                cls[i] = x
                continue
            key = (var[i] * w + x + count) * w + y + count
            c = get(key)
            if c is None:
                c = table[key] = len(table)
            cls[i] = c
        entry = [cls[r] if r >= 0 else ~block[~r] for r in roots]
        sig: dict[tuple[int, int], int] = {}
        new = [sig.setdefault((b, e), len(sig)) for b, e in zip(block, entry, strict=True)]
        if len(sig) == count:
            break
        block, count = new, len(sig)
    # stable: states of one block share their relabelled diagram (in terms of ``block``)
    out_roots = [0] * count
    out_acc = [False] * count
    for q in range(n):
        b = block[q]
        out_roots[b] = entry[q]
        out_acc[b] = acc[q]
    out_var: list[int] = []
    out_lo: list[int] = []
    out_hi: list[int] = []
    for key in table:  # in order of creation: children first
        rest, y = divmod(key, w)
        v, x = divmod(rest, w)
        out_var.append(v)
        out_lo.append(x - count)
        out_hi.append(y - count)
    return Flat(out_var, out_lo, out_hi, out_roots, out_acc, block[aut.initial])


def reachable_part(aut: Flat) -> Flat:
    """The states reachable from the initial one, renumbered in breadth-first order."""
    lo, hi, roots = aut.lo, aut.hi, aut.roots
    found = Discovery(aut.initial)
    seen: set[int] = set()
    for _, q in found:
        stack = [roots[q]]
        while stack:
            e = stack.pop()
            if e < 0:
                found.number(~e)
            elif e not in seen:
                seen.add(e)
                stack.append(hi[e])
                stack.append(lo[e])
    if len(found) == len(roots):
        return aut
    ids = found.ids
    keep = sorted(seen)  # index order keeps children before parents
    row = {e: i for i, e in enumerate(keep)}

    def move(e: int) -> int:
        return ~ids[~e] if e < 0 else row[e]

    return Flat(
        [aut.var[e] for e in keep],
        [move(lo[e]) for e in keep],
        [move(hi[e]) for e in keep],
        [move(roots[q]) for q in found.order],
        [aut.accepting[q] for q in found.order],
        0,
    )


def canonical(atoms: tuple[str, ...], aut: Flat) -> DFA:
    """Renumber ``aut`` breadth-first in diagram order and freeze it into a :class:`DFA`.

    ``aut`` must be reduced and hash-consed (as :func:`refine` leaves it): then the rows
    and numbers depend only on the language.
    """
    var, lo, hi, roots = aut.var, aut.lo, aut.hi, aut.roots
    found = Discovery(aut.initial)
    number = found.number
    nodes: list[tuple[int, int, int]] = []
    append = nodes.append
    memo: dict[int, int] = {}

    # one low-first walk per state, in breadth-first order, over rows not yet walked: it
    # numbers successors in order of first appearance and emits each row after its
    # children (post-order), so rows only point to earlier rows
    def walk(e: int) -> int:
        if e < 0:
            return ~number(~e)
        r = memo.get(e)
        if r is None:
            x = walk(lo[e])
            y = walk(hi[e])
            r = memo[e] = len(nodes)
            append((var[e], x, y))
        return r

    depth = sys.getrecursionlimit()
    sys.setrecursionlimit(max(depth, 2 * len(atoms) + 200))
    try:
        out_roots = [walk(roots[q]) for _, q in found]
    finally:
        sys.setrecursionlimit(depth)
    return DFA(
        atoms=atoms,
        nodes=tuple(nodes),
        roots=tuple(out_roots),
        accepting=frozenset(i for i, q in enumerate(found.order) if aut.accepting[q]),
    )


def minimize(
    atoms: tuple[str, ...],
    mgr: MTBDD,
    roots: tuple[int, ...],
    accepting: tuple[bool, ...],
    initial: int = 0,
    *,
    reachable: bool = False,
) -> DFA:
    """The minimal, canonically numbered DFA of a complete symbolic automaton.

    Args:
        atoms: the alphabet, sorted; variable i of ``mgr`` is ``atoms[i]``.
        mgr: the manager holding the diagrams.
        roots: per state, its transition diagram (terminals are state numbers).
        accepting: per state, whether it accepts.
        initial: the initial state.
        reachable: every state is known to be reachable from ``initial`` (as after an
            on-the-fly construction), so no search is needed.
    """
    aut = from_diagrams(mgr, roots, accepting, initial)
    if not reachable:
        aut = reachable_part(aut)
    return canonical(atoms, refine(aut))


def canonical_dfa(
    atoms: tuple[str, ...],
    mgr: MTBDD,
    roots: dict[int, int],
    accepting: dict[int, bool],
    initial: int,
) -> DFA:
    """Renumber states breadth-first in diagram order and freeze them into a :class:`DFA`.

    ``roots`` and ``accepting`` are keyed by state (any ints); the diagrams must describe
    a minimal automaton.
    """
    keys = list(roots)
    pos = {k: i for i, k in enumerate(keys)}
    aut = from_diagrams(
        mgr, [roots[k] for k in keys], [accepting[k] for k in keys], pos[initial], pos.__getitem__
    )
    return canonical(atoms, aut)
