"""Language operations on DFAs: lazy product (then minimised), shortest accepted trace.

Products work on :class:`~ldlf.automata.flat.Flat` tables: the diagram of a pair of states
is the pointwise combination of the two diagrams, built row by row into a new table whose
terminals are pair numbers handed out on first sight (so the product is explored
breadth-first from the initial pair while its diagrams are built, and stops the moment it
has more states than allowed).  The combination is memoised on pairs of entries for the
whole product: a row of either operand shared by many states is combined once per partner.
"""

from __future__ import annotations

import contextlib
import sys
from collections import defaultdict, deque
from collections.abc import Callable

from ldlf.automata.dfa import DFA
from ldlf.automata.flat import Flat, from_dfa
from ldlf.automata.minimize import canonical, refine
from ldlf.automata.search import Discovery
from ldlf.automata.vector_product import Narrow, vector_combine
from ldlf.errors import StateLimitError

__all__ = ["product", "product_all", "combine", "shortest_accepted"]


def combine(
    a: Flat,
    b: Flat,
    accept: Callable[[bool, bool], bool],
    *,
    absorb: bool = True,
    limit: int | None = None,
    exceeded: Callable[[], Exception] | None = None,
) -> tuple[Flat, list[tuple[int, int]]]:
    """The reachable synchronous product of two automata over one variable numbering.

    Args:
        a: the left operand.
        b: the right operand.
        accept: a pair accepts iff ``accept(a accepts, b accepts)``.
        absorb: a trap of one operand that decides ``accept`` alone (a rejecting sink of a
            conjunction, an accepting one of a disjunction) makes the pair a trap, whatever
            the other component: such pairs are one state, recorded as ``(s, -1)`` or
            ``(-1, t)``.
        limit: the most states the product may have.
        exceeded: the exception to raise beyond ``limit``.

    Returns:
        The product (not minimised; state i is the pair ``pairs[i]``) and the pairs.
    """
    if exceeded is None:
        exceeded = _exceeded(limit)
    cells = (a.num_states + a.num_rows) * (b.num_states + b.num_rows)
    if cells >= VECTOR_CELLS:
        with contextlib.suppress(Narrow):
            return vector_combine(a, b, accept, absorb, limit, exceeded)
    av, al, ah, ar = a.var, a.lo, a.hi, a.roots
    bv, bl, bh, br = b.var, b.lo, b.hi, b.roots
    aacc, bacc = a.accepting, b.accepting
    if absorb:
        a_abs = [a.is_trap(s) and accept(x, True) == accept(x, False) for s, x in enumerate(aacc)]
        b_abs = [b.is_trap(t) and accept(True, y) == accept(False, y) for t, y in enumerate(bacc)]
    else:
        a_abs = [False] * len(ar)
        b_abs = [False] * len(br)
    pairs: Discovery[tuple[int, int]] = Discovery(
        _pair(a.initial, b.initial, a_abs, b_abs), limit, exceeded
    )
    number = pairs.number
    var: list[int] = []
    lo: list[int] = []
    hi: list[int] = []
    nvars = max(max(av, default=-1), max(bv, default=-1)) + 1
    # per variable tested: packed children -> row (a dict: one operand of a conjunction over
    # 10,000 atoms tests one of them, and a list per variable made the products quadratic)
    unique: defaultdict[int, dict[int, int]] = defaultdict(dict)
    memo: dict[int, int] = {}
    na, nb = len(ar), len(br)
    width = len(bv) + nb

    get = memo.get

    # ``rec`` is only called on pairs missing from ``memo`` (callers look first: most
    # children are shared, and a lookup is cheaper than a call)
    def rec(x: int, y: int) -> int:
        key = (x + na) * width + y + nb
        if x < 0:
            if y < 0:
                s, t = ~x, ~y
                if a_abs[s]:
                    t = -1
                elif b_abs[t]:
                    s = -1
                r = memo[key] = ~number((s, t))
                return r
            v = bv[y]
            x0 = x1 = x
            y0 = bl[y]
            y1 = bh[y]
        elif y < 0:
            v = av[x]
            x0 = al[x]
            x1 = ah[x]
            y0 = y1 = y
        else:
            v = av[x]
            vy = bv[y]
            if v == vy:
                x0 = al[x]
                x1 = ah[x]
                y0 = bl[y]
                y1 = bh[y]
            elif v < vy:
                x0 = al[x]
                x1 = ah[x]
                y0 = y1 = y
            else:
                v = vy
                x0 = x1 = x
                y0 = bl[y]
                y1 = bh[y]
        r0 = get((x0 + na) * width + y0 + nb)
        if r0 is None:
            r0 = rec(x0, y0)
        r1 = get((x1 + na) * width + y1 + nb)
        if r1 is None:
            r1 = rec(x1, y1)
        if r0 == r1:
            r = r0
        else:
            u = unique[v]
            k = (r0 + _HALF) << 32 | (r1 + _HALF)
            found = u.get(k)
            if found is None:
                r = u[k] = len(var)
                var.append(v)
                lo.append(r0)
                hi.append(r1)
            else:
                r = found
        memo[key] = r
        return r

    def entry(x: int, y: int) -> int:
        r = get((x + na) * width + y + nb)
        return rec(x, y) if r is None else r

    roots: list[int] = []
    accepting: list[bool] = []
    depth = sys.getrecursionlimit()
    sys.setrecursionlimit(max(depth, 4 * nvars + 200))
    try:
        for i, (s, t) in pairs:
            if s < 0 or t < 0:  # an absorbing trap decides the pair
                roots.append(~i)
                accepting.append(accept(aacc[s], False) if t < 0 else accept(False, bacc[t]))
                continue
            roots.append(entry(ar[s], br[t]))
            accepting.append(accept(aacc[s], bacc[t]))
    finally:
        sys.setrecursionlimit(depth)
    return Flat(var, lo, hi, roots, accepting, 0), pairs.order


#: from this many pairs of entries on, products are built with NumPy (see vector_product)
VECTOR_CELLS = 1 << 14

_HALF = 1 << 31  # entries are packed as two 32-bit halves


def _exceeded(limit: int | None) -> Callable[[], Exception]:
    return lambda: StateLimitError(f"expected at most {limit} states, actually more")


def _pair(s: int, t: int, a_abs: list[bool], b_abs: list[bool]) -> tuple[int, int]:
    if a_abs[s]:
        return (s, -1)
    if b_abs[t]:
        return (-1, t)
    return (s, t)


def product_all(dfas: list[DFA], accept: Callable[[tuple[bool, ...]], bool]) -> DFA:
    """The minimal DFA of the synchronous product of ``dfas``.

    Built on the fly from the initial tuple, over the union of the alphabets; a tuple of
    states accepts iff ``accept`` of the components' acceptance says so.
    """
    atoms = tuple(sorted({a for d in dfas for a in d.atoms}))
    index = {a: i for i, a in enumerate(atoms)}
    acc: Flat = from_dfa(dfas[0], index)
    tuples: list[tuple[int, ...]] = [(q,) for q in dfas[0].states]
    for d in dfas[1:]:
        acc, pairs = combine(acc, from_dfa(d, index), _never, absorb=False)
        tuples = [(*tuples[s], t) for s, t in pairs]
    flags = [
        accept(tuple(q in d.accepting for q, d in zip(tup, dfas, strict=True))) for tup in tuples
    ]
    return canonical(atoms, refine(Flat(acc.var, acc.lo, acc.hi, acc.roots, flags, acc.initial)))


def _never(x: bool, y: bool) -> bool:
    return False


def product(
    a: DFA,
    b: DFA,
    accept: Callable[[bool, bool], bool],
    *,
    max_states: int | None = None,
) -> DFA:
    """The minimal DFA of the product of two automata (e.g. ``and`` for intersection).

    Raises:
        StateLimitError: the product reached more than ``max_states`` states.
    """
    atoms = tuple(sorted(set(a.atoms) | set(b.atoms)))
    index = {x: i for i, x in enumerate(atoms)}
    c, _ = combine(
        from_dfa(a, index),
        from_dfa(b, index),
        accept,
        limit=max_states,
        exceeded=lambda: StateLimitError(
            f"expected at most {max_states} states, but the product of automata with "
            f"{a.num_states} and {b.num_states} states reached more"
        ),
    )
    return canonical(atoms, refine(c))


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
