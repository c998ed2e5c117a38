"""The product of two flat automata with NumPy, one breadth-first layer at a time.

Same result as the recursive product of :func:`ldlf.automata.ops.combine` (the same pairs
become states, the same diagrams their transitions) up to the numbering of states and
rows, computed with array operations instead of one Python call per pair of diagram
entries.  A layer is every state found by the previous one; its diagrams are built
together:

1. *Top down*, the pairs of entries that the layer's roots lead to, level by level, are
   collected (a pair's children are the pairs of the cofactors on the smaller of its two
   variables), skipping pairs that earlier layers resolved.
2. *Bottom up* by variable, deepest first -- a pair's children always test a later
   variable -- every pair gets its entry: a pair of states becomes a product state
   (numbered on first sight, the state limit checked there), a pair whose children got
   the same entry takes it (the diagram stays reduced), the others become rows (distinct
   children pairs of one level share one row).

The memo of resolved pairs and the numbering of state pairs are dense arrays indexed by the
pair, so the method is used only while ``(entries of a) × (entries of b)`` stays below
:data:`MAX_CELLS`.  Rows are not hash-consed (two pairs with the same children give two
rows): minimisation merges them anyway.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ldlf.automata.flat import Flat

__all__ = ["vector_combine", "MAX_CELLS"]

#: the largest pair table (entries of a × entries of b) handled here: 64 MB of int64
MAX_CELLS = 1 << 23

_UNSET = np.iinfo(np.int64).min
_PENDING = _UNSET + 1


def _distinct(keys: np.ndarray, scratch: np.ndarray) -> np.ndarray:
    """The distinct values of ``keys``, in order of first occurrence, without sorting.

    ``scratch`` is an array indexed by the keys whose entries at ``keys`` are all equal
    (``_UNSET``) and are left so: each key's slot briefly holds the position of one of its
    occurrences.
    """
    if keys.size <= 1:
        return keys
    pos = np.arange(len(keys), dtype=np.int64)
    scratch[keys[::-1]] = pos[::-1]  # the first occurrence is written last
    first = scratch[keys] == pos
    scratch[keys] = _UNSET
    return keys[first]


def vector_combine(
    a: Flat,
    b: Flat,
    accept: Callable[[bool, bool], bool],
    a_abs: list[bool],
    b_abs: list[bool],
    limit: int | None,
    exceeded: Callable[[], Exception],
) -> tuple[Flat, list[tuple[int, int]]]:
    """The product (see :func:`ldlf.automata.ops.combine`, whose checks it shares)."""
    na, nb = len(a.roots), len(b.roots)
    ka, kb = na + len(a.var), nb + len(b.var)
    big = max(max(a.var, default=-1), max(b.var, default=-1)) + 1  # "variable" of a leaf
    # per shifted entry (entry + number of states): its variable and cofactors
    var_a = np.concatenate([np.full(na, big, np.int64), np.asarray(a.var, np.int64)])
    lo_a = np.concatenate([np.arange(na, dtype=np.int64), np.asarray(a.lo, np.int64) + na])
    hi_a = np.concatenate([np.arange(na, dtype=np.int64), np.asarray(a.hi, np.int64) + na])
    var_b = np.concatenate([np.full(nb, big, np.int64), np.asarray(b.var, np.int64)])
    lo_b = np.concatenate([np.arange(nb, dtype=np.int64), np.asarray(b.lo, np.int64) + nb])
    hi_b = np.concatenate([np.arange(nb, dtype=np.int64), np.asarray(b.hi, np.int64) + nb])
    root_a = np.asarray(a.roots, np.int64) + na
    root_b = np.asarray(b.roots, np.int64) + nb
    abs_a = np.asarray(a_abs, dtype=bool)
    abs_b = np.asarray(b_abs, dtype=bool)
    acc_a = np.asarray(a.accepting, dtype=np.int64)
    acc_b = np.asarray(b.accepting, dtype=np.int64)
    table = np.array([accept(x, y) for x in (False, True) for y in (False, True)])

    memo = np.full(ka * kb, _UNSET, dtype=np.int64)  # pair of entries -> product entry
    ids = np.full((na + 1) * (nb + 1), _UNSET, dtype=np.int64)  # (s + 1, t + 1) -> state
    state_s: list[np.ndarray] = []
    state_t: list[np.ndarray] = []
    count = 0

    def number(s: np.ndarray, t: np.ndarray) -> np.ndarray:
        """State numbers of the pairs (s, t) (-1: absorbed), new ones handed out in order."""
        nonlocal count
        key = (s + 1) * (nb + 1) + (t + 1)
        got = ids[key]
        fresh = got == _UNSET
        if fresh.any():
            new_keys = _distinct(key[fresh], ids)
            if limit is not None and count + len(new_keys) > limit:
                raise exceeded()
            ids[new_keys] = np.arange(count, count + len(new_keys))
            state_s.append(new_keys // (nb + 1) - 1)
            state_t.append(new_keys % (nb + 1) - 1)
            count += len(new_keys)
            got = ids[key]
        return got

    def absorbed(s: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        sa = abs_a[s]
        tb = abs_b[t] & ~sa
        return np.where(tb, -1, s), np.where(sa, -1, t)

    s0, t0 = absorbed(np.array([a.initial]), np.array([b.initial]))
    number(s0, t0)
    var: list[int] = []
    lo: list[int] = []
    hi: list[int] = []
    roots: list[np.ndarray] = []
    done = 0
    pieces = 0
    while done < count:
        s = np.concatenate(state_s[pieces:])
        t = np.concatenate(state_t[pieces:])
        pieces = len(state_s)
        first = done
        done = count
        layer_roots = np.arange(first, count, dtype=np.int64)
        layer_roots = ~layer_roots  # absorbed pairs are traps
        live = (s >= 0) & (t >= 0)
        keys = root_a[s[live]] * kb + root_b[t[live]]
        # 1. top down: the unresolved pairs under the layer's roots
        found: list[np.ndarray] = []
        cur = keys[memo[keys] == _UNSET]
        cur = _distinct(cur, memo)
        while cur.size:
            memo[cur] = _PENDING
            found.append(cur)
            xa, xb = np.divmod(cur, kb)
            va, vb = var_a[xa], var_b[xb]
            v = np.minimum(va, vb)
            inner = v < big
            xa, xb, va, vb, v = xa[inner], xb[inner], va[inner], vb[inner], v[inner]
            split_a, split_b = va == v, vb == v
            k0 = np.where(split_a, lo_a[xa], xa) * kb + np.where(split_b, lo_b[xb], xb)
            k1 = np.where(split_a, hi_a[xa], xa) * kb + np.where(split_b, hi_b[xb], xb)
            nxt = np.concatenate([k0, k1])
            cur = _distinct(nxt[memo[nxt] == _UNSET], memo)
        if found:
            # 2. bottom up, deepest variable first
            todo = np.concatenate(found)
            xa, xb = np.divmod(todo, kb)
            va, vb = var_a[xa], var_b[xb]
            v = np.minimum(va, vb)
            order = np.argsort(-v, kind="stable")
            todo, xa, xb, va, vb, v = (arr[order] for arr in (todo, xa, xb, va, vb, v))
            cuts = np.flatnonzero(np.diff(v)) + 1
            for part in np.split(np.arange(len(todo)), cuts):
                level = int(v[part[0]])
                pk, pa, pb = todo[part], xa[part], xb[part]
                if level == big:  # pairs of states
                    ls, lt = absorbed(na - 1 - pa, nb - 1 - pb)
                    memo[pk] = ~number(ls, lt)
                    continue
                split_a, split_b = va[part] == level, vb[part] == level
                r0 = memo[np.where(split_a, lo_a[pa], pa) * kb + np.where(split_b, lo_b[pb], pb)]
                r1 = memo[np.where(split_a, hi_a[pa], pa) * kb + np.where(split_b, hi_b[pb], pb)]
                out = r0.copy()
                differ = r0 != r1
                if differ.any():
                    d0, d1 = r0[differ], r1[differ]
                    out[differ] = np.arange(len(var), len(var) + len(d0))
                    var += [level] * len(d0)
                    lo += d0.tolist()
                    hi += d1.tolist()
                memo[pk] = out
        layer_roots[live] = memo[keys]
        roots.append(layer_roots)
    ss = np.concatenate(state_s)
    tt = np.concatenate(state_t)
    sa = np.where(ss >= 0, acc_a[np.maximum(ss, 0)], 0)
    tb = np.where(tt >= 0, acc_b[np.maximum(tt, 0)], 0)
    accepting = table[sa * 2 + tb]
    pairs = list(zip(ss.tolist(), tt.tolist(), strict=True))
    flat_roots = np.concatenate(roots).tolist()
    return Flat(var, lo, hi, flat_roots, accepting.tolist(), 0), pairs
