"""The DFA type: validation at construction, stepping, runs, structure, dense tables, equality."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from oracle_automata import letters
from strategies_automata import rich_formulas

from ldlf import AutomatonError, automata
from ldlf.automata import DFA
from ldlf.formula import Formula

AB = ("a", "b")
SETTINGS = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)


def two_state(accepting: frozenset[int] = frozenset({1})) -> DFA:
    """``F a`` by hand: state 0 reads a (row 0: atom 0, low -> state 0, high -> state 1)."""
    return DFA(atoms=("a",), nodes=((0, -1, -2),), roots=(0, -2), accepting=accepting)


# --- construction -------------------------------------------------------------------------
def test_hand_built_automaton() -> None:
    dfa = two_state()
    assert dfa.num_states == 2 and list(dfa.states) == [0, 1]
    assert dfa.accepts([set(), {"a"}]) and not dfa.accepts([set(), set()])
    assert dfa == automata.compile("F a")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"roots": ()}, "at least one state"),
        ({"atoms": ("b", "a")}, "sorted, distinct atoms"),
        ({"atoms": ("a", "a")}, "sorted, distinct atoms"),
        ({"initial": 2}, "initial state in 0..1"),
        ({"accepting": frozenset({5})}, "accepting states in 0..1"),
        ({"nodes": ((3, -1, -2),)}, "atom index in row 0"),
        ({"nodes": ((0, 0, -2),)}, "earlier rows or states"),
        ({"nodes": ((0, -1, -9),)}, "earlier rows or states"),
        ({"roots": (1, -2)}, "diagram entry"),
        ({"roots": (0, -7)}, "diagram entry"),
    ],
)
def test_construction_is_validated(kwargs: dict[str, object], message: str) -> None:
    base: dict[str, object] = {
        "atoms": ("a",),
        "nodes": ((0, -1, -2),),
        "roots": (0, -2),
        "accepting": frozenset({1}),
    }
    base.update(kwargs)
    with pytest.raises(AutomatonError, match=message):
        DFA(**base)  # type: ignore[arg-type]


def test_immutable() -> None:
    dfa = two_state()
    with pytest.raises(AttributeError):
        dfa.initial = 1  # type: ignore[misc]


# --- stepping ----------------------------------------------------------------------------
def test_letter_mask_and_step_mask() -> None:
    dfa = automata.compile("a U (b & c)")
    assert dfa.atoms == ("a", "b", "c")
    assert dfa.letter_mask({"a", "c"}) == 0b101
    assert dfa.letter_mask(["c", "nope"]) == 0b100
    assert dfa.letter_mask(frozenset()) == 0
    for q in dfa.states:
        for x in letters(dfa.atoms):
            assert dfa.step(q, x) == dfa.step_mask(q, dfa.letter_mask(x))
    with pytest.raises(TypeError, match="set of atom names"):
        dfa.letter_mask("ab")  # type: ignore[arg-type]


def test_run_lists_every_state() -> None:
    dfa = automata.compile("F(a & X b)")
    run = dfa.run([set(), {"a"}, {"b"}, set()])
    assert len(run) == 5 and run[0] == dfa.initial
    assert run[-1] in dfa.accepting and run[1] not in dfa.accepting
    assert dfa.run([]) == [dfa.initial]
    for q, x, t in zip(run, [set(), {"a"}, {"b"}, set()], run[1:], strict=False):
        assert dfa.step(q, x) == t


def test_accepts_generators() -> None:
    dfa = automata.compile("G a")
    assert dfa.accepts({"a"} for _ in range(3))
    assert dfa.accepts(iter([]))


# --- structure ---------------------------------------------------------------------------
def test_traps_and_sinks() -> None:
    dfa = automata.compile("a U b")
    traps = [q for q in dfa.states if dfa.is_trap(q)]
    assert len(traps) == 2  # the accepting trap after b, the rejecting sink
    assert len(dfa.sinks) == 1
    (sink,) = dfa.sinks
    assert sink not in dfa.accepting
    assert all(dfa.step(sink, x) == sink for x in letters(dfa.atoms))
    assert automata.compile("G F a").sinks == frozenset()


@SETTINGS
@given(rich_formulas(AB, max_leaves=8))
def test_structure_agrees_with_step(f: Formula) -> None:
    dfa = automata.compile(f)
    alphabet = letters(dfa.atoms)
    for q in dfa.states:
        targets = {dfa.step(q, x) for x in alphabet}
        assert dfa.successors(q) == sorted(targets)
        assert dfa.is_trap(q) == (targets == {q})
        cubes = dfa.cubes(q)
        assert sorted(cubes) == sorted(targets)
        for t in targets:
            x = dfa.example_letter(q, t)
            assert dfa.step(q, x) == t
    assert dfa.num_transitions == sum(len({dfa.step(q, x) for x in alphabet}) for q in dfa.states)
    assert dfa.sinks == frozenset(
        q
        for q in dfa.states
        if q not in dfa.accepting and all(dfa.step(q, x) == q for x in alphabet)
    )


def test_example_letter_without_edge() -> None:
    dfa = automata.compile("a U b")
    (sink,) = dfa.sinks
    with pytest.raises(AutomatonError, match="expected an edge"):
        dfa.example_letter(sink, dfa.initial)


# --- dense tables ------------------------------------------------------------------------
@SETTINGS
@given(rich_formulas(("a", "b", "c"), max_leaves=8))
def test_table_agrees_with_step(f: Formula) -> None:
    dfa = automata.compile(f)
    table = dfa.table()
    k = len(dfa.atoms)
    assert table.shape == (dfa.num_states, 1 << k)
    assert table.dtype == np.int32
    for q in dfa.states:
        for mask in range(1 << k):
            assert table[q, mask] == dfa.step_mask(q, mask)


def test_table_refuses_huge_alphabets() -> None:
    dfa = automata.compile(" | ".join(f"a{i}" for i in range(21)))
    with pytest.raises(AutomatonError, match="at most 20 atoms"):
        dfa.table()


def test_table_of_atomless_automaton() -> None:
    # exactly three letters: lengths 0, 1, 2, 3 and "more"
    assert automata.compile("X X last").table().shape == (5, 1)


# --- equality ----------------------------------------------------------------------------
def test_equality_and_hash() -> None:
    one = automata.compile("F F a")
    assert one == automata.compile("F a") and hash(one) == hash(automata.compile("F a"))
    assert one != automata.compile("G a")
    assert one != automata.compile("F a | (b & !b)")  # same language, another alphabet
    assert one.equivalent(automata.compile("F a | (b & !b)"))
    assert one != "F a"
    assert len({one, automata.compile("F a"), automata.compile("G a")}) == 2


def test_repr() -> None:
    assert repr(automata.compile("F a")) == "DFA(atoms=('a',), states=2, accepting=[1])"


@SETTINGS
@given(st.sampled_from(["F a", "G(a -> X b)", "a U b", "<(a; b)*>end"]))
def test_complement_twice_is_identity(text: str) -> None:
    dfa = automata.compile(text)
    assert dfa.complement().complement() == dfa
    assert dfa.complement().accepting == frozenset(dfa.states) - dfa.accepting
