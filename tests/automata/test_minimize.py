"""Minimisation on random explicit automata: minimal, same language, canonical numbering.

Random complete automata over two atoms are given to :func:`ldlf.automata.minimize.minimize`
as decision diagrams; the result is checked against brute force on explicit letters: its
size is the number of Moore classes of the reachable states, it accepts the same language
(breadth-first search of the explicit product), and it does not depend on how the input
automaton was numbered.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracle_automata import bfs_numbering, letters

from ldlf import automata
from ldlf.automata import DFA
from ldlf.automata import minimize as minimize_module
from ldlf.automata.bdd import MTBDD
from ldlf.automata.minimize import canonical_dfa, minimize

ATOMS = ("a", "b")
ALPHABET = letters(ATOMS)  # masks: {} = 0, {b} = 2, {a} = 1, {a, b} = 3
SETTINGS = settings(max_examples=150, deadline=None, derandomize=True, database=None)


@dataclass(frozen=True)
class Explicit:
    """An explicit DFA over ATOMS: ``delta[q][mask]``, accepting flags, initial state."""

    delta: tuple[tuple[int, ...], ...]
    accepting: tuple[bool, ...]
    initial: int

    def step(self, q: int, letter: frozenset[str]) -> int:
        mask = sum(1 << i for i, a in enumerate(ATOMS) if a in letter)
        return self.delta[q][mask]


@st.composite
def explicit_dfas(draw: st.DrawFn, max_states: int = 7) -> Explicit:
    n = draw(st.integers(1, max_states))
    delta = tuple(
        tuple(draw(st.lists(st.integers(0, n - 1), min_size=4, max_size=4))) for _ in range(n)
    )
    accepting = tuple(draw(st.lists(st.booleans(), min_size=n, max_size=n)))
    return Explicit(delta, accepting, draw(st.integers(0, n - 1)))


def to_symbolic(e: Explicit) -> DFA:
    mgr = MTBDD(len(ATOMS))
    roots = []
    for row in e.delta:
        lo = mgr.node(1, mgr.leaf(row[0]), mgr.leaf(row[2]))  # a false: b decides
        hi = mgr.node(1, mgr.leaf(row[1]), mgr.leaf(row[3]))  # a true
        roots.append(mgr.node(0, lo, hi))
    return minimize(ATOMS, mgr, tuple(roots), e.accepting, e.initial)


def reachable_moore_classes(e: Explicit) -> int:
    reach = [e.initial]
    seen = {e.initial}
    for q in reach:
        for t in e.delta[q]:
            if t not in seen:
                seen.add(t)
                reach.append(t)
    block = {q: int(e.accepting[q]) for q in reach}
    count = len(set(block.values()))
    while True:
        sigs: dict[tuple[int, ...], int] = {}
        block = {
            q: sigs.setdefault((block[q], *(block[t] for t in e.delta[q])), len(sigs))
            for q in reach
        }
        if len(sigs) == count:
            return count
        count = len(sigs)


def same_language(e: Explicit, d: DFA) -> bool:
    start = (e.initial, d.initial)
    seen = {start}
    queue = deque([start])
    while queue:
        p, q = queue.popleft()
        if e.accepting[p] != (q in d.accepting):
            return False
        for x in ALPHABET:
            nxt = (e.step(p, x), d.step(q, x))
            if nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    return True


@SETTINGS
@given(explicit_dfas())
def test_minimize_is_minimal_and_exact(e: Explicit) -> None:
    d = to_symbolic(e)
    assert d.num_states == reachable_moore_classes(e)
    assert same_language(e, d)
    assert d.initial == 0
    assert bfs_numbering(d, ALPHABET) == list(range(d.num_states))


@SETTINGS
@given(explicit_dfas(), st.randoms(use_true_random=False))
def test_minimize_does_not_depend_on_the_numbering(e: Explicit, rnd: object) -> None:
    n = len(e.delta)
    perm = list(range(n))
    rnd.shuffle(perm)  # type: ignore[attr-defined]
    inv = {old: new for new, old in enumerate(perm)}
    renamed = Explicit(
        delta=tuple(tuple(inv[t] for t in e.delta[old]) for old in perm),
        accepting=tuple(e.accepting[old] for old in perm),
        initial=inv[e.initial],
    )
    assert to_symbolic(renamed) == to_symbolic(e)


def test_unreachable_states_are_dropped() -> None:
    # state 1 is unreachable and distinguishable; state 2 duplicates state 0
    e = Explicit(
        delta=((2, 2, 2, 2), (1, 1, 1, 1), (0, 0, 0, 0)), accepting=(True, False, True), initial=0
    )
    d = to_symbolic(e)
    assert d.num_states == 1 and d.accepting == frozenset({0})


def test_canonical_dfa_numbers_breadth_first() -> None:
    mgr = MTBDD(1)
    # blocks 7 -> (a: 5, !a: 9), 9 -> 7, 5 -> 5; breadth-first, the low branch (!a) first
    roots = {7: mgr.node(0, mgr.leaf(9), mgr.leaf(5)), 9: mgr.leaf(7), 5: mgr.leaf(5)}
    d = canonical_dfa(("a",), mgr, roots, {7: False, 9: True, 5: False}, 7)
    assert d.initial == 0
    assert d.step(0, set()) == 1 and d.step(0, {"a"}) == 2
    assert d.accepting == frozenset({1})
    assert d.step(1, set()) == 0 and d.step(2, {"a"}) == 2


@SETTINGS
@given(explicit_dfas(max_states=12))
def test_incremental_refinement_agrees_with_moore(e: Explicit) -> None:
    with pytest.MonkeyPatch.context() as m:
        m.setattr(minimize_module, "_slow", lambda *_: True)  # incremental from the start
        incremental = to_symbolic(e)
    with pytest.MonkeyPatch.context() as m:
        m.setattr(minimize_module, "_slow", lambda *_: False)  # Moore rounds only
        moore = to_symbolic(e)
    assert incremental == moore
    assert incremental.num_states == reachable_moore_classes(e)


@pytest.mark.parametrize("vectorised", [False, True])
def test_long_chain_is_refined_incrementally(vectorised: bool) -> None:
    # X^n a needs n Moore rounds (the states are told apart one per round): past
    # PLAIN_ROUNDS / VECTOR_ROUNDS the incremental refinement finishes the job
    n = 3000
    handed: list[int] = []
    original = minimize_module.refine_from

    def spy(aut: object, block: list[int]) -> object:
        handed.append(len(set(block)))
        return original(aut, block)  # type: ignore[arg-type]

    with pytest.MonkeyPatch.context() as m:
        m.setattr(minimize_module, "VECTOR_ROWS", 0 if vectorised else 1 << 30)
        m.setattr(minimize_module, "refine_from", spy)
        d = automata.compile("X " * n + "a")
    assert handed and handed[0] < 20  # handed over after a few rounds, not at the end
    assert d.num_states == n + 3  # n + 1 positions, the accepting and the rejecting sink
    assert d.accepts([set()] * n + [{"a"}])
    assert not d.accepts([set()] * (n - 1) + [{"a"}])
    assert not d.accepts([set()] * n + [set()])
