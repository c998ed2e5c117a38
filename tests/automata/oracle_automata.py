"""Independent oracles for the automata tests: explicit letters, brute force, reference semantics.

Everything here works on explicit letters (frozensets of atom names) and uses a DFA only
through :meth:`automata.DFA.step`, ``initial`` and ``accepting``, so it checks the compiler
without sharing any of its symbolic machinery (decision diagrams, guards, minimisation).

* :func:`letters` -- every letter over the atoms, in the canonical order of the numbering
  (atoms in sorted order, the first atom most significant, "false" before "true");
* :func:`truth_table` -- the reference semantics (``ldlf.semantics.holds_at``) on every trace
  up to a length, with one evaluation per longest trace (truth at position i of a trace is
  truth on its suffix from i, so the traces of the longest length cover all shorter ones);
* :func:`moore_partition` -- Moore's partition refinement over explicit letters;
* :func:`bfs_numbering` -- the canonical breadth-first numbering, recomputed;
* :func:`residual_classes` -- a lower bound on the size of *any* DFA for a formula, from the
  reference semantics only (distinct residual languages, observed on a finite table).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence

from automata import DFA
from ldlf.formula import Formula
from ldlf.semantics import holds_at

Letter = frozenset[str]
Word = tuple[Letter, ...]

__all__ = ["Letter", "Word", "letters", "words", "truth_table", "dfa_table", "mismatches",
           "moore_partition", "bfs_numbering", "residual_classes", "shortest_accepted_brute"]


def letters(atoms: Sequence[str]) -> list[Letter]:
    """Every letter over ``atoms`` in canonical order: the bit vector (atoms[0] in L, atoms[1]
    in L, ...) in lexicographic order, so {} comes first and the first atom varies slowest."""
    atoms = sorted(atoms)
    out = []
    for bits in itertools.product((False, True), repeat=len(atoms)):
        out.append(frozenset(a for a, b in zip(atoms, bits, strict=True) if b))
    return out


def words(atoms: Sequence[str], max_len: int) -> Iterator[Word]:
    """Every trace over ``atoms`` of length 0..max_len, shortest first."""
    alphabet = letters(atoms)
    for n in range(max_len + 1):
        yield from itertools.product(alphabet, repeat=n)


def truth_table(f: Formula, atoms: Sequence[str], max_len: int) -> dict[Word, bool]:
    """The reference semantics of ``f`` on every trace over ``atoms`` up to ``max_len``."""
    out: dict[Word, bool] = {}
    for w in itertools.product(letters(atoms), repeat=max_len):
        vec = holds_at(f, list(w))
        for i, value in enumerate(vec):
            out.setdefault(w[i:], bool(value))
    return out


def dfa_table(dfa: DFA, atoms: Sequence[str], max_len: int) -> dict[Word, bool]:
    """Acceptance by ``dfa`` of every trace up to ``max_len`` (a walk of the trace tree)."""
    alphabet = letters(atoms)
    out: dict[Word, bool] = {}
    stack: list[tuple[Word, int]] = [((), dfa.initial)]
    while stack:
        w, q = stack.pop()
        out[w] = q in dfa.accepting
        if len(w) < max_len:
            for x in alphabet:
                stack.append(((*w, x), dfa.step(q, x)))
    return out


def mismatches(dfa: DFA, f: Formula, atoms: Sequence[str], max_len: int,
               limit: int = 5) -> list[tuple[list[set[str]], bool, bool]]:
    """Traces where the automaton and the reference semantics disagree:
    ``(trace, automaton says, semantics says)``, shortest first."""
    want = truth_table(f, atoms, max_len)
    got = dfa_table(dfa, atoms, max_len)
    bad = sorted((w for w in want if want[w] != got[w]), key=len)[:limit]
    return [([set(x) for x in w], got[w], want[w]) for w in bad]


def moore_partition(dfa: DFA, alphabet: Sequence[Letter]) -> list[int]:
    """Block numbers of the states of ``dfa`` under language equivalence, by Moore's
    refinement over explicit letters (using ``dfa.step`` only)."""
    block = [int(q in dfa.accepting) for q in dfa.states]
    count = len(set(block))
    while True:
        sigs: dict[tuple[int, ...], int] = {}
        new = []
        for q in dfa.states:
            sig = (block[q], *(block[dfa.step(q, x)] for x in alphabet))
            new.append(sigs.setdefault(sig, len(sigs)))
        block = new
        if len(sigs) == count:
            return block
        count = len(sigs)


def bfs_numbering(dfa: DFA, alphabet: Sequence[Letter]) -> list[int]:
    """The states of ``dfa`` in breadth-first order from the initial state, successors in
    the order of the first letter (of ``alphabet``) leading to them."""
    order = [dfa.initial]
    seen = {dfa.initial}
    i = 0
    while i < len(order):
        for x in alphabet:
            t = dfa.step(order[i], x)
            if t not in seen:
                seen.add(t)
                order.append(t)
        i += 1
    return order


def residual_classes(f: Formula, atoms: Sequence[str], prefix_len: int, suffix_len: int) -> int:
    """The number of distinct residuals ``u⁻¹L(f)`` over prefixes ``u`` up to ``prefix_len``,
    told apart by suffixes up to ``suffix_len`` -- from the reference semantics only.

    Two prefixes with different rows have different residual languages, so every DFA for
    ``f`` has at least this many states; with long enough prefixes and suffixes it is the
    exact size of the minimal DFA.
    """
    table = truth_table(f, atoms, prefix_len + suffix_len)
    suffixes = list(words(atoms, suffix_len))
    rows = {tuple(table[u + v] for v in suffixes) for u in words(atoms, prefix_len)}
    return len(rows)


def shortest_accepted_brute(dfa: DFA, atoms: Sequence[str], max_len: int) -> Word | None:
    """A shortest trace up to ``max_len`` accepted by ``dfa``, by enumeration (None if none)."""
    for w in words(atoms, max_len):
        q = dfa.initial
        for x in w:
            q = dfa.step(q, x)
        if q in dfa.accepting:
            return w
    return None
