"""Guards: the letters of an edge, as a small formula in the project's syntax.

The paths of a decision diagram to one target are disjoint cubes (conjunctions of literals).
They are merged into an irredundant sum of products by repeated consensus on one literal
(``a & b | a & !b`` → ``a``) and absorption, then printed in a fixed order.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from ldlf.printer import atom_text

__all__ = ["Cube", "merge_cubes", "guard_text"]

#: a conjunction of literals: (variable index, polarity) pairs
Cube = frozenset[tuple[int, bool]]


def merge_cubes(cubes: Iterable[Cube]) -> list[Cube]:
    """An equivalent, smaller list of cubes (merging and absorption until nothing changes)."""
    current = set(cubes)
    changed = True
    while changed:
        changed = False
        # two cubes merge only if they test the same atoms: the rests of the others are
        # never formed (a cube of n literals has n rests of n - 1 literals each)
        by_atoms: dict[frozenset[int], list[Cube]] = {}
        for c in current:
            by_atoms.setdefault(frozenset(v for v, _ in c), []).append(c)
        by_rest: dict[tuple[Cube, int], list[Cube]] = {}
        for same in by_atoms.values():
            if len(same) < 2:
                continue
            for c in same:
                for lit in c:
                    by_rest.setdefault((c - {lit}, lit[0]), []).append(c)
        merged: set[Cube] = set()
        used: set[Cube] = set()
        for (rest, _v), group in by_rest.items():
            if len(group) == 2 and group[0] != group[1]:
                merged.add(rest)
                used.update(group)
        if merged:
            current = (current - used) | merged
            changed = True
        kept = _unabsorbed(current)
        if len(kept) != len(current):
            current = kept
            changed = True
    return sorted(current, key=lambda c: (len(c), sorted(c)))


def _unabsorbed(cubes: set[Cube]) -> set[Cube]:
    """The cubes that contain no other one (a cube that contains another adds nothing).

    Only cubes sharing a literal are compared: ``o`` is inside ``c`` when all of its
    literals are among those of ``c``.
    """
    empty: Cube = frozenset()
    if empty in cubes:
        return {empty}
    having: dict[tuple[int, bool], list[Cube]] = {}
    for c in cubes:
        for lit in c:
            having.setdefault(lit, []).append(c)
    kept = set()
    for c in cubes:
        shared: dict[Cube, int] = {}
        for lit in c:
            for o in having[lit]:
                shared[o] = shared.get(o, 0) + 1
        if not any(k == len(o) < len(c) for o, k in shared.items()):
            kept.add(c)
    return kept


def guard_text(cubes: Sequence[Cube], atoms: Sequence[str]) -> str:
    """The guard in formula syntax: ``true``, ``false``, or a sum of products."""
    if not cubes:
        return "false"
    terms = []
    for c in cubes:
        if not c:
            return "true"
        lits = [(atom_text(atoms[v]) if pos else "!" + atom_text(atoms[v])) for v, pos in sorted(c)]
        terms.append(" & ".join(lits))
    return " | ".join(terms)
