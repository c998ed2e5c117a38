"""The automaton readers on the malformed inputs of issue 22: one located error each, bounded work.

Each reader names the file and the line, reads only ASCII numbers of bounded length,
allocates for a number of states only once the text shows that many and within
``max_states``, and neither recurses nor loops on what the text links.
"""

from __future__ import annotations

import json

import pytest

from ldlf import automata
from ldlf.automata import DFA
from ldlf.automata.reward_machine import read_rm
from ldlf.errors import AutomatonError, AutomatonTextError, StateLimitError

MONA = automata.compile("F a").to_mona()  # rows: 11 '-1 1 0', 12 '-1 2 0', 13 '0 0 1'
LISTING = (
    "DFA for formula with free variables: A\nInitial state: 0\nAccepting states: 2\n"
    "Automaton has 3 states\nState 0: X -> state 1\nState 1: 0 -> state 1\n"
    "State 1: 1 -> state 2\nState 2: X -> state 2\n"
)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (MONA.replace("states: 3", "states: x"), "a.dfa:5: expected the number of states (a"),
        (MONA.replace("states: 3", "states: " + "9" * 5000), "a.dfa:5: expected the number"),
        (MONA.replace("states: 3", "states: ٣"), "a.dfa:5: expected the number of states"),
        (MONA.replace("behaviour: 0 2 1", "behaviour: 0 2 9"), "a.dfa:9: expected state 2's"),
        (MONA.replace("behaviour: 0 2 1", "behaviour: 0 -2 1"), "a.dfa:9: expected a BDD row"),
        (MONA.replace(" 0 0 1\n", " 0 2 2\n"), "a.dfa:13: expected the children of a BDD row"),
        (MONA.replace("final: -1 -1 1", "final: -1 -1 7"), "a.dfa:8: expected a 'final' entry"),
        (LISTING.replace("state 2\nState 2", "state 9\nState 2"), "a.dfa:7: expected a state in"),
        (LISTING.replace("Initial state: 0", "Initial state: -1"), "a.dfa:2: expected the initial"),
        (
            LISTING.replace("has 3 states", "has 100000000000 states"),
            "a.dfa:4: expected 'Automaton has N states' to be at most the 4 states",
        ),
    ],
)
def test_from_mona_malformed(text: str, message: str) -> None:
    with pytest.raises(AutomatonTextError) as e:
        DFA.from_mona(text, filename="a.dfa")
    assert str(e.value).startswith(message), str(e.value)


def test_from_mona_reads_what_it_should() -> None:
    assert DFA.from_mona(MONA) == automata.compile("F a")
    assert DFA.from_mona(LISTING, lower=True) == automata.compile("F a")  # 0: MONA's lead


def test_from_mona_variables_out_of_the_atoms_order() -> None:
    d = automata.compile("a U b")
    swapped = d.to_mona().replace("variables: a b", "variables: b a")
    # MONA variable 0 is now b: the same diagram means the automaton with a and b exchanged
    assert DFA.from_mona(swapped) == automata.compile("b U a")


def test_from_mona_state_limit() -> None:
    d = automata.compile("F(a & X X X b)")
    with pytest.raises(StateLimitError, match="expected at most 3 states"):
        DFA.from_mona(d.to_mona(), max_states=3)


def _json(**change: object) -> str:
    data = json.loads(automata.compile("F a").to_json())
    data.update(change)
    return json.dumps(data)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[" * 200_000 + "]" * 200_000, "a.json: expected JSON text, actually: brackets nested"),
        (
            _json(num_states=1).replace('"num_states": 1', '"num_states": ' + "9" * 5000),
            "a.json: expected JSON numbers, actually: a number of more than 18 digits",
        ),
        (_json(num_states=10**12), "a.json: expected 'num_states' to be at most the 3 states"),
        ('{"atoms": [],,}', "a.json:1: expected JSON text"),
        (_json(initial=-1), "a.json: expected 'initial' to be a state in 0..1"),
    ],
)
def test_from_json_malformed(text: str, message: str) -> None:
    with pytest.raises(AutomatonTextError) as e:
        DFA.from_json(text, filename="a.json")
    assert str(e.value).startswith(message), str(e.value)


def test_from_json_state_limit() -> None:
    with pytest.raises(StateLimitError, match="expected at most 1 states"):
        DFA.from_json(automata.compile("F a").to_json(), max_states=1)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("٣\n[]\n", "m.txt:1: expected the initial state (a number of at most 18 ASCII"),
        ("0\n[²]\n", "m.txt:2: expected the terminal states"),
        ("0\n[1]\n(0,1,'a',ConstantRewardFunction(1e999))\n", "m.txt:3: expected a finite"),
        ("0\n[1]\n(0,1,'a',ConstantRewardFunction(-1e999))\n", "m.txt:3: expected a finite"),
        ("0\n[1]\n(0,1,'a b',ConstantRewardFunction(1))\n", "m.txt:3: expected a DNF"),
        ("0\n[1]\n(0,1,'(a)',ConstantRewardFunction(1))\n", "m.txt:3: expected a DNF"),
        ("0\n[" + "9" * 5000 + "]\n", "m.txt:2: expected a terminal state (a number"),
    ],
)
def test_read_rm_malformed(text: str, message: str) -> None:
    with pytest.raises(AutomatonTextError) as e:
        read_rm(text, filename="m.txt")
    assert str(e.value).startswith(message), str(e.value)


def test_read_rm_deep_negation_steps_without_recursion() -> None:
    rm = read_rm(f"0\n[1]\n(0,1,'{'!' * 5000}a',ConstantRewardFunction(2))\n")
    assert rm.step(0, set()) == (-1, 0.0, True)  # 5000 negations: a itself
    assert rm.step(0, {"a"}) == (-1, 2.0, True)
    odd = read_rm(f"0\n[1]\n(0,1,'{'!' * 5001}a',ConstantRewardFunction(2))\n")
    assert odd.step(0, set()) == (-1, 2.0, True)


def test_read_rm_state_limit() -> None:
    text = "0\n[]\n" + "".join(f"({i},{i + 1},'a',ConstantRewardFunction(0))\n" for i in range(9))
    assert len(read_rm(text).states) == 10
    with pytest.raises(StateLimitError, match="expected at most 5 states"):
        read_rm(text, max_states=5)


def test_errors_are_the_projects() -> None:
    assert issubclass(AutomatonTextError, AutomatonError)
