"""Minimisation by partition refinement on symbolic transitions, and canonical numbering.

Two states are equivalent iff they agree on acceptance and, on every letter, go to
equivalent states.  With transitions as reduced ordered MTBDDs this is a test of node
identity: relabel each state's diagram with the current block numbers (terminals become
blocks, equal branches merge) and the pair (block, relabelled diagram) is the state's
signature.  Refining until the number of blocks is stable (Moore's algorithm, on diagrams
instead of letters) yields the coarsest congruence: the minimal DFA.  Guards are never
expanded to letters.

Numbering is canonical: breadth-first from the initial state, successors in the order of
their first appearance in the diagram (atoms in sorted order, the false branch first), so
the same language over the same atoms always gets the same numbers.
"""

from __future__ import annotations

from ldlf.automata.bdd import MTBDD
from ldlf.automata.dfa import DFA

__all__ = ["minimize", "canonical_dfa"]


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
    reach = list(range(len(roots))) if reachable else _reachable(mgr, roots, initial)
    block = {q: int(accepting[q]) for q in reach}
    count = len(set(block.values()))
    while True:
        memo: dict[int, int] = {}
        sig: dict[tuple[int, int], int] = {}
        new: dict[int, int] = {}
        for q in reach:
            d = mgr.map_leaves(block.__getitem__, roots[q], memo)
            new[q] = sig.setdefault((block[q], d), len(sig))
        block = new
        if len(sig) == count:
            break
        count = len(sig)
    rep: dict[int, int] = {}
    for q in reach:
        rep.setdefault(block[q], q)
    memo = {}
    block_roots = {b: mgr.map_leaves(block.__getitem__, roots[q], memo) for b, q in rep.items()}
    return canonical_dfa(
        atoms, mgr, block_roots, {b: accepting[q] for b, q in rep.items()}, block[initial]
    )


def canonical_dfa(
    atoms: tuple[str, ...],
    mgr: MTBDD,
    roots: dict[int, int],
    accepting: dict[int, bool],
    initial: int,
) -> DFA:
    """Renumber states breadth-first in diagram order and freeze them into a :class:`DFA`."""
    number = {initial: 0}
    order = [initial]
    visited: set[int] = set()
    i = 0
    while i < len(order):
        for leaf in mgr.new_leaves(roots[order[i]], visited):
            s = mgr.value[leaf]
            if s not in number:
                number[s] = len(order)
                order.append(s)
        i += 1
    nodes: list[tuple[int, int, int]] = []
    memo: dict[int, int] = {}
    flat = tuple(mgr.export(roots[s], number.__getitem__, nodes, memo) for s in order)
    return DFA(
        atoms=atoms,
        nodes=tuple(nodes),
        roots=flat,
        accepting=frozenset(number[s] for s in order if accepting[s]),
    )


def _reachable(mgr: MTBDD, roots: tuple[int, ...], initial: int) -> list[int]:
    seen = {initial}
    order = [initial]
    visited: set[int] = set()
    i = 0
    while i < len(order):
        for leaf in mgr.new_leaves(roots[order[i]], visited):
            s = mgr.value[leaf]
            if s not in seen:
                seen.add(s)
                order.append(s)
        i += 1
    return order
