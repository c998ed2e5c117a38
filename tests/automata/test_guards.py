"""Guards on the edges: formula text that means exactly the letters of the edge.

Each guard of ``dfa.transitions(q)`` is parsed back with :func:`ldlf.parse` and evaluated on
one-letter traces with the reference semantics (on one letter, a boolean combination of
atoms means its propositional reading), so the test shares nothing with the guard printer.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from oracle_automata import letters
from strategies_automata import rich_formulas

from ldlf import automata, evaluate, parse
from ldlf.automata import DFA
from ldlf.automata.guards import guard_text, merge_cubes
from ldlf.formula import Formula

SETTINGS = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)


def guard_holds(guard: str, letter: frozenset[str]) -> bool:
    return evaluate(parse(guard), [letter])


def check_guards(dfa: DFA) -> None:
    alphabet = letters(dfa.atoms)
    for q in dfa.states:
        edges = dfa.transitions(q)
        targets = [t for _, t in edges]
        assert targets == sorted(set(targets)), f"one edge per target, sorted: {edges}"
        for x in alphabet:
            holding = [t for g, t in edges if guard_holds(g, x)]
            assert holding == [dfa.step(q, x)], f"state {q}, letter {set(x)}: {edges}"
        for g, _ in edges:
            assert g != "false"


def cubes_of(guard: str) -> list[dict[str, bool]]:
    """The products of a printed sum of products (atoms here are plain identifiers)."""
    if guard == "true":
        return [{}]
    out = []
    for term in guard.split(" | "):
        cube = {}
        for lit in term.split(" & "):
            cube[lit.lstrip("!")] = not lit.startswith("!")
        out.append(cube)
    return out


def check_prime(dfa: DFA) -> None:
    """Every product is a prime implicant: dropping a literal lets in a foreign letter."""
    alphabet = letters(dfa.atoms)
    for q in dfa.states:
        for g, t in dfa.transitions(q):
            for cube in cubes_of(g):

                def sat(c: dict[str, bool], x: frozenset[str]) -> bool:
                    return all((a in x) == v for a, v in c.items())

                assert all(dfa.step(q, x) == t for x in alphabet if sat(cube, x)), g
                for lit in cube:
                    smaller = {a: v for a, v in cube.items() if a != lit}
                    assert any(dfa.step(q, x) != t for x in alphabet if sat(smaller, x)), (
                        f"state {q}: literal {lit} of {g!r} is redundant"
                    )


@SETTINGS
@given(rich_formulas(("a", "b", "c"), max_leaves=9))
def test_guards_mean_their_letters(f: Formula) -> None:
    dfa = automata.compile(f)
    check_guards(dfa)
    check_prime(dfa)


@pytest.mark.parametrize(
    "text",
    [
        "F a",
        "a U b",
        "G(a -> X b)",
        "F(a & b & c) | G(!a | !b)",
        "(a <-> b) U c",
        "<(a & !b + b & !a)*; c>tt",
        "X(a | b | c | d)",
        "G((a & b) | (c & d))",
        '"red cell" U "done!"',
        "F(p0 & F(p1 & F(p2 & F p3)))",
    ],
)
def test_guards_of_examples(text: str) -> None:
    dfa = automata.compile(text)
    check_guards(dfa)


def test_guard_texts_are_small() -> None:
    dfa = automata.compile("a U b")
    assert dfa.transitions(0) == [("a & !b", 0), ("!a & !b", 1), ("b", 2)]
    assert automata.compile("G(a | b)").transitions(0) == [("a | b", 0), ("!a & !b", 1)]
    assert automata.compile("tt").transitions(0) == [("true", 0)]


def test_quoted_atoms_in_guards() -> None:
    dfa = automata.compile('"red cell" U done')
    texts = [g for g, _ in dfa.transitions(0)]
    assert '!done & "red cell"' in texts  # atoms sorted: done < red cell
    check_guards(dfa)


@pytest.mark.parametrize(
    "text",
    [
        '"true" U "X"',
        '"a\\nb" & X "c\\"d"',
        '"G" -> F "last"',
        '"back\\\\slash" U "tab\\there"',
        '"é ü" U "日本"',
    ],
)
def test_guards_with_awkward_atom_names(text: str) -> None:
    dfa = automata.compile(text)
    assert any(not a.isidentifier() or a in ("true", "G", "X", "last") for a in dfa.atoms)
    check_guards(dfa)  # keywords and odd characters are quoted, and parse back


def test_thirty_atom_guards_stay_symbolic() -> None:
    atoms = [f"a{i}" for i in range(30)]
    dfa = automata.compile("G(" + " | ".join(atoms) + ")")
    (stay, fall) = dfa.transitions(0)
    assert stay == (" | ".join(sorted(atoms)), 0)
    assert fall[0] == " & ".join("!" + a for a in sorted(atoms))


# --- the helpers themselves ----------------------------------------------------------------
def test_merge_cubes() -> None:
    a, na, b, nb = (0, True), (0, False), (1, True), (1, False)
    assert merge_cubes([frozenset({a, b}), frozenset({a, nb})]) == [frozenset({a})]
    assert merge_cubes([frozenset({a}), frozenset({a, b})]) == [frozenset({a})]
    assert merge_cubes(
        [frozenset({a, b}), frozenset({na, b}), frozenset({a, nb}), frozenset({na, nb})]
    ) == [frozenset()]
    assert merge_cubes([]) == []


def test_guard_text() -> None:
    atoms = ("a", "b c")
    assert guard_text([], atoms) == "false"
    assert guard_text([frozenset()], atoms) == "true"
    assert guard_text([frozenset({(0, True), (1, False)})], atoms) == 'a & !"b c"'
