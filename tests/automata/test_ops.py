"""Language operations: products, complement, emptiness, witnesses, equivalence.

Products are checked against the reference semantics of ``f & g`` / ``f | g`` / ``!f`` on
every short trace; witnesses and counterexamples against enumeration of short traces.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from oracle_automata import (
    dfa_table,
    letters,
    mismatches,
    moore_partition,
    shortest_accepted_brute,
    truth_table,
)
from strategies_automata import rich_formulas

from ldlf import FACTORY, automata, evaluate, parse
from ldlf.automata.ops import product, product_all, shortest_accepted
from ldlf.formula import Formula

AB = ("a", "b")
ABC = ("a", "b", "c")
SETTINGS = settings(
    max_examples=30,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)


# --- products against the semantics ------------------------------------------------------------
@settings(SETTINGS, max_examples=15)
@given(rich_formulas(AB, max_leaves=6), rich_formulas(("b", "c"), max_leaves=6))
def test_products_mean_conjunction_and_disjunction(f: Formula, g: Formula) -> None:
    cf, cg = automata.compile(f), automata.compile(g)
    both = cf.intersection(cg)
    either = cf.union(cg)
    assert both.atoms == tuple(sorted(set(cf.atoms) | set(cg.atoms)))
    tf, tg = truth_table(f, ABC, 3), truth_table(g, ABC, 3)
    got_both, got_either = dfa_table(both, ABC, 3), dfa_table(either, ABC, 3)
    for w in tf:
        assert got_both[w] == (tf[w] and tg[w]), [set(x) for x in w]
        assert got_either[w] == (tf[w] or tg[w]), [set(x) for x in w]
    assert not mismatches(cf.complement(), FACTORY.not_(f), AB, 4)
    for dfa in (both, either):  # products come out minimal
        assert len(set(moore_partition(dfa, letters(dfa.atoms)))) == dfa.num_states


def test_product_all_of_three() -> None:
    dfas = [automata.compile(t) for t in ("F a", "F b", "G !c")]
    exactly_two = product_all(dfas, lambda flags: sum(flags) == 2)
    f = parse("(F a & F b & !G !c) | (F a & !F b & G !c) | (!F a & F b & G !c)")
    assert not mismatches(exactly_two, f, ABC, 3)
    assert exactly_two.equivalent(automata.compile(f))


def test_product_with_itself_is_itself() -> None:
    dfa = automata.compile("G(a -> X b) & F c")
    assert dfa.intersection(dfa) == dfa
    assert dfa.union(dfa) == dfa
    assert product(dfa, dfa, lambda x, y: x != y).is_empty()


def test_product_identities() -> None:
    dfa = automata.compile("a U b")
    top, bottom = automata.compile("tt"), automata.compile("ff")
    assert dfa.intersection(top) == dfa and dfa.union(bottom) == dfa
    # the product's alphabet is the union of the alphabets: one state, atoms kept
    for result, accepting in ((dfa.union(top), {0}), (dfa.intersection(bottom), set())):
        assert result.num_states == 1 and result.accepting == frozenset(accepting)
        assert result.atoms == ("a", "b")


# --- emptiness and witnesses -------------------------------------------------------------------
UNSAT = [
    "ff",
    "a & !a",
    "F a & G !a",
    "X last & X X tt",
    "G(a) & F(!a)",
    "(a U b) & G !b",
    "<(a; b)*; a>end & G !a",
    "[true*]ff & X tt",
    "F(a & X ff)",
    "last & X tt",
]


@pytest.mark.parametrize("text", UNSAT)
def test_unsatisfiable_is_empty(text: str) -> None:
    dfa = automata.compile(text)
    assert dfa.is_empty()
    assert dfa.witness() is None
    assert shortest_accepted_brute(dfa, dfa.atoms, 4) is None


@SETTINGS
@given(rich_formulas(AB, max_leaves=9))
def test_witness_is_accepted_and_shortest(f: Formula) -> None:
    dfa = automata.compile(f)
    w = dfa.witness()
    brute = shortest_accepted_brute(dfa, AB, 4)
    if w is None:
        assert brute is None
        assert dfa.accepting == frozenset() or all(
            q not in dfa.accepting for q in range(dfa.num_states)
        )
        return
    assert dfa.accepts(w)
    assert evaluate(f, w)  # the semantics agrees that it is a model
    assert all(isinstance(x, frozenset) for x in w)
    if brute is not None:
        assert len(w) == len(brute)
    else:
        assert len(w) > 4
    assert dfa.is_empty() is False


def test_witness_examples() -> None:
    assert automata.compile("tt").witness() == []
    assert automata.compile("a").witness() == [frozenset({"a"})]
    assert automata.compile("X X b").witness() == [frozenset(), frozenset(), frozenset({"b"})]
    w = automata.compile("F(a & X(!a & X a)) & G(a -> !b)").witness()
    assert w is not None and len(w) == 3


def test_witness_needs_a_long_trace() -> None:
    # X^k tt needs k + 1 letters
    dfa = automata.compile(" & ".join(["X " * k + "tt" for k in range(1, 8)]) + " & G !a")
    w = dfa.witness()
    assert w == [frozenset()] * 8
    assert shortest_accepted(dfa) == w


# --- equivalence and counterexamples -----------------------------------------------------------
EQUIVALENT = [
    ("F F a", "F a"),
    ("G a", "!F !a"),
    ("a U b", "<((a)?; true)*>(b & !end)"),
    ("X a", "<true>(a & !end)"),
    ("WX a", "!X !a"),
    ("a R b", "!(!a U !b)"),
    ("a W b", "(a U b) | G a"),
    ("a M b", "b U (a & b)"),
    ("G G a", "G a"),
    ("F(a | b)", "F a | F b"),
    ("G(a & b)", "G a & G b"),
    ("last", "!X tt & !end"),
    ("end", "!<true>tt"),
    ("<(a + b)*>end", "G(a | b)"),
    ("<true*; a>tt", "F a"),
    ("[true*](a | end)", "G a"),
    ("<a; b>tt", "a & X b"),
    ("X[!] a", "X a"),
    ("F last", "!end"),
    ("<(a?; true)*>end", "G a"),
    ("a -> b", "!a | b"),
    ("a <-> b", "(a & b) | (!a & !b)"),
    ("G F a", "end | F(last & a)"),
]


@pytest.mark.parametrize(("left", "right"), EQUIVALENT)
def test_equivalent_formulas(left: str, right: str) -> None:
    x, y = automata.compile(left), automata.compile(right)
    assert x.equivalent(y) and y.equivalent(x)
    assert x.counterexample(y) is None
    if x.atoms == y.atoms:
        assert x == y


NOT_EQUIVALENT = [
    ("F a", "G a"),
    ("X a", "WX a"),
    ("a U b", "a W b"),
    ("a", "!(!a)|end"),
    ("last", "end"),
    ("G F a", "F G a"),
    ("F(a & X b)", "F(a & WX b)"),
    ("a", "b"),
    ("tt", "true"),
    ("<a*>end", "<a*>tt"),
    ("F a", "F a & F b"),
]


@pytest.mark.parametrize(("left", "right"), NOT_EQUIVALENT)
def test_counterexample_distinguishes(left: str, right: str) -> None:
    f, g = parse(left), parse(right)
    x, y = automata.compile(f), automata.compile(g)
    assert not x.equivalent(y)
    w = x.counterexample(y)
    assert w is not None
    assert x.accepts(w) != y.accepts(w)
    assert evaluate(f, w) != evaluate(g, w)  # the semantics confirms it
    assert w == y.counterexample(x) or len(w) == len(y.counterexample(x) or [])


@SETTINGS
@given(rich_formulas(AB, max_leaves=6), rich_formulas(AB, max_leaves=6))
def test_counterexample_is_shortest(f: Formula, g: Formula) -> None:
    x, y = automata.compile(f), automata.compile(g)
    w = x.counterexample(y)
    diff = next((u for u in _words(AB, 4) if x.accepts(u) != y.accepts(u)), None)
    if w is None:
        assert diff is None
        return
    assert x.accepts(w) != y.accepts(w)
    assert evaluate(f, w) != evaluate(g, w)
    if diff is not None:
        assert len(w) == len(diff)


def _words(atoms: tuple[str, ...], n: int) -> list[list[frozenset[str]]]:
    from oracle_automata import words

    return [list(w) for w in words(atoms, n)]
