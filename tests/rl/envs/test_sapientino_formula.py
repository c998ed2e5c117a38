"""The SapientinoCase goal formula: its text, its meaning, and its n + 2 state automaton."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path

import pytest

import ldlf
from ldlf import automata
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler, order_formula
from ldlf.rl.envs.sapientino import order_formula as order_formula_again

MAPS = Path(__file__).resolve().parents[3] / "examples" / "maps"
COLORS = ["red", "green", "blue", "yellow", "purple"]
Trace = list[set[str]]


def _expected(colors: Sequence[str], trace: Trace) -> bool:
    """The goal, written directly: the beeped colours are exactly ``colors``, in order."""
    seen: list[str] = []
    for letter in trace:
        relevant = letter & set(colors)
        if len(relevant) > 1:
            return False
        seen.extend(relevant)
    return seen == list(colors)


def _letters(colors: Sequence[str], multi: bool = False) -> list[set[str]]:
    letters = [set()] + [{c} for c in colors]
    if multi:
        letters += [set(p) for p in itertools.combinations(colors, 2)]
    return letters


def _words(letters: list[set[str]], max_len: int) -> list[Trace]:
    return [list(w) for k in range(max_len + 1) for w in itertools.product(letters, repeat=k)]


def test_text_and_validation() -> None:
    assert order_formula_again is order_formula
    assert order_formula(("red",)) == "<(!red)* ; red ; (!red)*>end"
    f = order_formula(COLORS[:3])
    assert f.startswith("<(!red & !green & !blue)* ; (red & !green & !blue) ;")
    for bad in ([], ["red", "red"], ["Red"], ["end"], ["two words"], ["9lives"]):
        with pytest.raises(ValueError, match="expected"):
            order_formula(bad)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_formula_parses_and_round_trips(n: int) -> None:
    f = ldlf.parse(order_formula(COLORS[:n]))
    assert ldlf.parse(ldlf.to_str(f)) is f


@pytest.mark.parametrize("n,max_len", [(1, 6), (2, 5), (3, 4)])
def test_meaning_on_every_short_trace(n: int, max_len: int) -> None:
    colors = COLORS[:n]
    f = ldlf.parse(order_formula(colors))
    for trace in _words(_letters(colors, multi=n > 1), max_len):
        assert ldlf.evaluate(f, trace) == _expected(colors, trace), trace
    # letters with atoms outside the goal are read as empty letters
    assert ldlf.evaluate(f, [{"pink"}] + [{c, "pink"} for c in colors])


@pytest.mark.parametrize("n", [1, 2, 3])
def test_exactly_n_plus_2_residual_languages(n: int) -> None:
    """Myhill-Nerode through the reference semantics: n + 2 distinct residuals.

    Prefixes up to length max(n, 2) reach every state (n = 1 needs "red red" for the
    sink); they are told apart by their results on every suffix up to length n, which
    separates the prefix states (from prefix i only c(i+1)..cn accepts) and the sink.  The
    count is then exact because the goal has at most n + 2 residuals by construction (one
    per prefix of the order, plus the sink).
    """
    colors = COLORS[:n]
    f = ldlf.parse(order_formula(colors))
    letters = _letters(colors)
    suffixes = _words(letters, n)
    signatures = {
        tuple(ldlf.evaluate(f, prefix + s) for s in suffixes)
        for prefix in _words(letters, max(n, 2))
    }
    assert len(signatures) == n + 2


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_minimal_dfa_has_n_plus_2_states(n: int) -> None:
    colors = COLORS[:n]
    dfa = automata.compile(order_formula(colors))
    assert dfa.num_states == n + 2
    for trace in _words(_letters(colors), 4 if n < 4 else 3):
        assert dfa.accepts(trace) == _expected(colors, trace), trace
    # walking the order visits n + 1 distinct prefix states; any wrong colour: the sink
    q, prefix_states = dfa.initial, [dfa.initial]
    for c in colors:
        q = dfa.step(dfa.step(q, set()), {c})
        prefix_states.append(q)
    assert len(set(prefix_states)) == n + 1 and dfa.accepting == frozenset({q})
    sink = dfa.step(q, {colors[0]})
    assert sink not in prefix_states
    assert all(dfa.step(sink, letter) == sink for letter in _letters(colors, multi=True))
    assert dfa.step(dfa.initial, {colors[-1]} if n > 1 else {colors[0], "x"}) == (
        sink if n > 1 else prefix_states[1]
    )


def _solve_two_colors() -> tuple[Trace, Trace]:
    """Labels of two scripted runs on two_colors.txt: red then green, and green first."""
    good = [2, 0, 2, 2, 2, 2, 4, 1, 2, 2, 2, 2, 1, 2, 2, 4]
    bad = [2, 2, 2, 2, 2, 0, 2, 2, 4]
    traces = []
    for actions in (good, bad):
        env = SapientinoCase(MAPS / "two_colors.txt")
        labeler = SapientinoLabeler(env.colors)
        obs, info = env.reset(seed=0)
        trace = [labeler(obs, info)]
        for a in actions:
            obs, _, _, _, info = env.step(a)
            trace.append(labeler(obs, info))
        traces.append(trace)
    return traces[0], traces[1]


def test_env_traces_against_the_goal() -> None:
    good, bad = _solve_two_colors()
    assert [lab for lab in good if lab] == [{"red"}, {"green"}]
    f = ldlf.parse(SapientinoCase(MAPS / "two_colors.txt").goal_formula)
    assert ldlf.evaluate(f, good)
    assert not ldlf.evaluate(f, good[:-1])
    assert not ldlf.evaluate(f, good + [{"red"}])  # a repeated colour violates the goal
    assert ldlf.evaluate(f, good + [set(), set()])
    assert [lab for lab in bad if lab] == [{"green"}]
    assert not ldlf.evaluate(f, bad)
    assert not ldlf.evaluate(f, bad + good)
    dfa = automata.compile(SapientinoCase(MAPS / "two_colors.txt").goal_formula)
    assert dfa.accepts(good) and not dfa.accepts(bad) and not dfa.accepts(good[:-1])
