"""Interchange formats: our JSON read back, MONA's external format, reward-machine text.

* JSON: ``DFA.from_json(d.to_json()) == d`` (same numbering, same rows) for random LTLf,
  LDLf and PPLTL formulas, and every malformed field named in the error.
* MONA: ``DFA.from_mona(d.to_mona()) == d``; the listing form (``mona -w``) read from a
  fixed text; malformed input named.  The cross-tool checks against MONA and LTLf2DFA are in
  ``test_mona_peer.py`` (bench extra).
* Reward machines: the text re-read by :func:`read_rm` steps, on every trace up to length 4,
  exactly as the goal's reward rule says (paying on accepting steps, or on entering).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from strategies import all_traces, formulas
from strategies_automata import rich_formulas

from ldlf import AutomatonError, automata
from ldlf.automata import DFA
from ldlf.automata.reward_machine import evaluate_dnf, read_rm
from ldlf.formula import Formula

AB = ("a", "b")
FAST = settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
ANY_KIND = st.one_of(
    rich_formulas(AB),
    formulas(kind="past", atoms=("a", "b", "c"), max_leaves=8),
    formulas(kind="mixed", atoms=AB, max_leaves=6),
)


# --- JSON ---------------------------------------------------------------------------------------
@FAST
@given(ANY_KIND)
def test_json_round_trip_same_numbering(f: Formula) -> None:
    d = automata.compile(f)
    back = DFA.from_json(d.to_json())
    assert back == d
    assert back.to_json() == d.to_json()


def test_json_keeps_a_non_canonical_numbering() -> None:
    d = automata.compile("a U b")
    data = json.loads(d.to_json())
    # swap states 0 and 2 by hand: the reader must keep the file's numbers
    swap = {0: 2, 2: 0, 1: 1}
    data["initial"] = swap[data["initial"]]
    data["accepting"] = sorted(swap[q] for q in data["accepting"])
    for e in data["transitions"]:
        e["source"], e["target"] = swap[e["source"]], swap[e["target"]]
    back = DFA.from_json(json.dumps(data))
    assert back.initial == 2 and back.equivalent(d)
    for q in d.states:
        for x in ({"a"}, {"b"}, set(), {"a", "b"}):
            assert back.step(swap[q], x) == swap[d.step(q, x)]


def _broken(change: Callable[[dict[str, Any]], object]) -> str:
    data = json.loads(automata.compile("a U b").to_json())
    change(data)
    return json.dumps(data)


def _set(d: dict[str, Any], path: tuple[Any, ...], value: object) -> None:
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value


def _del(d: dict[str, Any], path: tuple[Any, ...]) -> None:
    for k in path[:-1]:
        d = d[k]
    del d[path[-1]]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda d: _del(d, ("atoms",)),
            "expected a field 'atoms' (a list of atom names), actually: missing",
        ),
        (
            lambda d: _set(d, ("atoms",), "ab"),
            "expected 'atoms' to be a list of atom names, actually: 'ab'",
        ),
        (lambda d: _set(d, ("atoms",), ["b", "a"]), "expected 'atoms' sorted and distinct"),
        (lambda d: _set(d, ("atoms",), ["a", 3]), "expected 'atoms' to be non-empty strings"),
        (
            lambda d: _set(d, ("num_states",), 0),
            "expected at least 1 state in 'num_states', actually: 0",
        ),
        (
            lambda d: _set(d, ("num_states",), "3"),
            "expected 'num_states' to be a positive number of states",
        ),
        (
            lambda d: _set(d, ("initial",), 7),
            "expected 'initial' to be a state in 0..2, actually: 7",
        ),
        (
            lambda d: _set(d, ("initial",), True),
            "expected 'initial' to be a state number, actually: True",
        ),
        (
            lambda d: _set(d, ("accepting",), [1, 9]),
            "expected accepting[1] to be a state in 0..2, actually: 9",
        ),
        (lambda d: _del(d, ("transitions",)), "expected a field 'transitions'"),
        (
            lambda d: _set(
                d,
                (
                    "transitions",
                    2,
                ),
                5,
            ),
            "expected transitions[2] to be an object, actually: 5",
        ),
        (
            lambda d: _del(
                d,
                (
                    "transitions",
                    1,
                    "guard",
                ),
            ),
            "expected a field 'guard' in transitions[1]",
        ),
        (
            lambda d: _set(
                d,
                (
                    "transitions",
                    1,
                    "target",
                ),
                -1,
            ),
            "expected transitions[1].target to be a state",
        ),
        (
            lambda d: _set(
                d,
                (
                    "transitions",
                    0,
                    "source",
                ),
                3,
            ),
            "expected transitions[0].source to be a state",
        ),
        (
            lambda d: _set(
                d,
                (
                    "transitions",
                    0,
                    "guard",
                ),
                "a &",
            ),
            "expected transitions[0].guard to be a propo",
        ),
        (
            lambda d: _set(
                d,
                (
                    "transitions",
                    0,
                    "guard",
                ),
                "F a",
            ),
            "expected transitions[0].guard to be a propo",
        ),
        (
            lambda d: _set(
                d,
                (
                    "transitions",
                    0,
                    "guard",
                ),
                1,
            ),
            "expected transitions[0].guard to be formula text",
        ),
        (
            lambda d: _set(
                d,
                (
                    "transitions",
                    0,
                    "guard",
                ),
                "c",
            ),
            "transitions[0].guard: expected a guard over the",
        ),
        (
            lambda d: _set(
                d,
                (
                    "transitions",
                    0,
                    "guard",
                ),
                "true",
            ),
            "to be disjoint, actually: they overlap on",
        ),
        (
            lambda d: _del(
                d,
                (
                    "transitions",
                    0,
                ),
            ),
            "expected the guards of state 0 to cover every letter",
        ),
    ],
)
def test_json_errors_name_the_field(
    change: Callable[[dict[str, Any]], object], message: str
) -> None:
    with pytest.raises(AutomatonError) as e:
        DFA.from_json(_broken(change))
    assert message in str(e.value)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{", "expected JSON text, actually: Expecting property name"),
        ("[1, 2]", "expected a JSON object, actually: list"),
    ],
)
def test_json_errors_not_json(text: str, message: str) -> None:
    with pytest.raises(AutomatonError, match=message):
        DFA.from_json(text)


# --- MONA ---------------------------------------------------------------------------------------
@FAST
@given(ANY_KIND)
def test_mona_round_trip(f: Formula) -> None:
    d = automata.compile(f)
    assert DFA.from_mona(d.to_mona()) == d


def test_mona_listing_as_ltlf2dfa_reads_it() -> None:
    # `mona -q -u -w` on LTLf2DFA's program for the PPLTL formula `Y a` (MONA 1.4-18)
    listing = """DFA for formula with free variables: A
Initial state: 0
Accepting states: 3 4
Rejecting states: 0 1 2

Automaton has 5 states and 6 BDD-nodes
Transitions:
State 0: X -> state 1
State 1: 0 -> state 1
State 1: 1 -> state 2
State 2: 0 -> state 3
State 2: 1 -> state 4
State 3: 0 -> state 1
State 3: 1 -> state 2
State 4: 0 -> state 3
State 4: 1 -> state 4
"""
    assert DFA.from_mona(listing, lower=True) == automata.compile("Y a")
    assert DFA.from_mona(listing).atoms == ("A",)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("hello", "expected MONA output"),
        ("MONA DFA\nvariables: a\n", "expected a MONA field 'number of variables:'"),
        (
            "MONA DFA\nnumber of variables: 0\nvariables:\nstates: 2\nfinal: -1 1\n"
            "behaviour: 0 0\nbdd:\n -1 1 0\n",
            "expected MONA's closing 'end'",
        ),
        (
            "MONA DFA\nnumber of variables: 1\nvariables: a\nstates: 2\nfinal: -1 1\n"
            "behaviour: 1 0\nbdd:\n -1 1 0\n 0 0 2\n -1 0 0\nend\n",
            "expected MONA's initial state 0 to go to one state on every symbol",
        ),
        (
            "DFA for formula with free variables: A\nInitial state: 0\nAccepting states: 1\n"
            "Automaton has 2 states\nState 0: 2 -> state 1\n",
            "expected 'State I: BITS -> state J'",
        ),
    ],
)
def test_mona_errors(text: str, message: str) -> None:
    with pytest.raises(AutomatonError) as e:
        DFA.from_mona(text)
    assert message in str(e.value)


def test_mona_needs_identifier_atoms() -> None:
    with pytest.raises(AutomatonError, match="MONA identifiers"):
        automata.compile('F "red cell"').to_mona()


# --- reward machines ----------------------------------------------------------------------------
def _expected_rewards(d: DFA, trace: list[frozenset[str]], r: float, on: str) -> list[float]:
    """The goal's rewards step by step until a trap (the machine's terminal) is entered."""
    out: list[float] = []
    q = d.initial
    for x in trace:
        t = d.step(q, x)
        pays = t in d.accepting and (on == "accepting" or q not in d.accepting)
        out.append(r if pays else 0.0)
        q = t
        if d.is_trap(q):
            break
    return out


@settings(FAST, max_examples=40)
@given(ANY_KIND, st.sampled_from(["accepting", "enter"]))
def test_reward_machine_write_and_reread(f: Formula, on: str) -> None:
    d = automata.compile(f)
    text = d.to_rm(2.5, reward_on=on)
    rm = read_rm(text)
    assert rm.initial == d.initial
    assert rm.terminal == frozenset(q for q in d.states if d.is_trap(q))
    atoms = d.atoms or ("a",)
    for trace in all_traces(atoms, 4):
        if d.is_trap(d.initial):
            break
        u, got = rm.initial, []
        for x in trace:
            u, rew, done = rm.step(u, x)
            got.append(rew)
            if done:
                break
        assert got == _expected_rewards(d, trace, 2.5, on), (str(f), trace, text)


def test_reward_machine_text_of_a_past_goal() -> None:
    text = automata.compile("office & Y(!office S coffee)").to_rm(1.0)
    assert text.splitlines()[:3] == [
        "0 # initial state",
        "[] # terminal states",
        "(0,0,'!coffee',ConstantRewardFunction(0))",
    ]
    assert "(1,3,'coffee&office',ConstantRewardFunction(1.0))" in text


def test_evaluate_dnf() -> None:
    assert evaluate_dnf("a&!b|c", {"c"}) and not evaluate_dnf("a&!b|c", {"a", "b"})
    assert evaluate_dnf("True", set()) and not evaluate_dnf("False", {"a"})


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0\n", "too few lines"),
        ("x\n[]\n", "<string>:1: expected the initial state"),
        ("0\n2\n", "<string>:2: expected the terminal states"),
        ("0\n[1]\n(0,1,'a',lambda: 1)\n", "<string>:3: expected (from,to,'dnf',"),
    ],
)
def test_read_rm_errors(text: str, message: str) -> None:
    with pytest.raises(AutomatonError) as e:
        read_rm(text)
    assert message in str(e.value)


def test_reward_machine_needs_event_atoms() -> None:
    with pytest.raises(AutomatonError, match="reward-machine events"):
        automata.compile('F "red cell"').to_rm()
    with pytest.raises(AutomatonError, match="reward_on"):
        automata.compile("F a").to_rm(reward_on="always")
