"""``automata.compile`` on pure-past formulas (the direct construction of automata/past.py).

The DFA must accept exactly the traces on which :func:`ldlf.evaluate` says the formula holds
(at the last position; the empty trace at the virtual position before it), on every trace up
to length 4; it must be complete, minimal and canonically numbered like every compiled
automaton; ``!f`` must give the complement (negation is classical in the past reading, the
empty trace included), and NNF the same automaton.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from oracle_automata import mismatches
from strategies import all_traces, formulas
from test_compile import check_shape, same_automaton

from ldlf import FACTORY, AutomatonError, automata, evaluate, parse, to_nnf
from ldlf.formula import Formula

AB = ("a", "b")
ABC = ("a", "b", "c")
FAST = settings(
    max_examples=80,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@FAST
@given(formulas(kind="past", atoms=AB, max_leaves=9))
def test_language_is_evaluate_two_atoms(f: Formula) -> None:
    dfa = automata.compile(f)
    assert not mismatches(dfa, f, AB, 4)
    check_shape(dfa, AB)


@settings(FAST, max_examples=30)
@given(formulas(kind="past", atoms=ABC, max_leaves=8))
def test_language_is_evaluate_three_atoms(f: Formula) -> None:
    dfa = automata.compile(f)
    # directly through ldlf.evaluate too (not only the oracle's truth table)
    for t in all_traces(ABC, 3):
        assert dfa.accepts(t) == evaluate(f, t), (str(f), t)
    check_shape(dfa, ABC)


@settings(FAST, max_examples=40)
@given(formulas(kind="past", atoms=AB, max_leaves=8))
def test_complement_and_nnf(f: Formula) -> None:
    dfa = automata.compile(f)
    assert automata.compile(FACTORY.not_(f)).equivalent(dfa.complement())
    assert same_automaton(automata.compile(to_nnf(f)), dfa)


@pytest.mark.parametrize(
    ("text", "states"),
    [
        # the figures LTLf2DFA 2.0.0 (-l ppltl, MONA) gives for the same formulas
        ("Y a", 4),
        ("WY a", 4),
        ("start", 3),
        ("Y true", 3),
        ("a S b", 2),
        ("a T b", 2),
        ("O a", 2),
        ("H a", 2),
        ("office & Y(!office S coffee)", 4),
    ],
)
def test_state_counts(text: str, states: int) -> None:
    assert automata.compile(text).num_states == states


def test_reward_now_if_coffee_since_the_last_office_visit() -> None:
    dfa = automata.compile("office & Y(!office S coffee)")
    trace = [{"coffee"}, set(), {"office"}, {"office"}, {"coffee"}, {"office"}]
    # accepting after exactly the prefixes that end in a rewarded office visit
    assert [q in dfa.accepting for q in dfa.run(trace)] == [
        False,
        False,
        False,
        True,
        False,
        False,
        True,
    ]


def test_past_formula_is_the_same_object_from_text_and_node() -> None:
    text = "H(a -> O b) & WY !c"
    assert automata.compile(text) == automata.compile(parse(text))


def test_state_limit() -> None:
    f = parse("Y Y Y Y Y a")
    assert automata.compile(f).num_states == 64  # 2^6, as LTLf2DFA (65 with MONA's own)
    with pytest.raises(AutomatonError, match="expected at most 10 states"):
        automata.compile(f, max_states=10)
