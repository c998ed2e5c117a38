"""Guards on the edges: formula text that means exactly the letters of the edge.

Each guard of ``dfa.transitions(q)`` is parsed back with :func:`ldlf.parse` and evaluated on
one-letter traces with the reference semantics (on one letter, a boolean combination of
atoms means its propositional reading), so the test shares nothing with the guard printer.
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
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


# --- the path-wise prime cubes are those of the walk from the root ------------------------
def reference_merge(cubes: set[frozenset[tuple[int, bool]]]) -> list[frozenset[tuple[int, bool]]]:
    """The merging of before: every cube split into its rests, absorption pair by pair."""
    current = set(cubes)
    changed = True
    while changed:
        changed = False
        by_rest: dict[tuple[frozenset[tuple[int, bool]], int], list] = {}  # type: ignore[type-arg]
        for c in current:
            for lit in c:
                by_rest.setdefault((c - {lit}, lit[0]), []).append(c)
        merged, used = set(), set()
        for (rest, _v), group in by_rest.items():
            if len(group) == 2 and group[0] != group[1]:
                merged.add(rest)
                used.update(group)
        if merged:
            current = (current - used) | merged
            changed = True
        kept = [c for c in current if not any(o < c for o in current)]
        if len(kept) != len(current):
            current = set(kept)
            changed = True
    return sorted(current, key=lambda c: (len(c), sorted(c)))


def reference_guards(dfa: DFA, q: int) -> list[tuple[int, list[frozenset[tuple[int, bool]]]]]:
    """Each path's cube, expanded by walks from the root, then merged as before."""
    return [
        (t, reference_merge({dfa._expand(q, c, t) for c in cs}))
        for t, cs in sorted(dfa.cubes(q).items())
    ]


@st.composite
def ordered_dfas(draw: st.DrawFn) -> DFA:
    """Random ordered diagrams: each row's children test later atoms, or are states."""
    n_atoms = draw(st.integers(1, 5))
    n_states = draw(st.integers(1, 4))
    rows: list[tuple[int, int, int]] = []
    for _ in range(draw(st.integers(0, 14))):
        v = draw(st.integers(0, n_atoms - 1))
        below = [-1 - s for s in range(n_states)] + [i for i, r in enumerate(rows) if r[0] > v]
        lo, hi = draw(st.sampled_from(below)), draw(st.sampled_from(below))
        if lo != hi:
            rows.append((v, lo, hi))
    entries = [-1 - s for s in range(n_states)] + list(range(len(rows)))
    roots = tuple(draw(st.sampled_from(entries)) for _ in range(n_states))
    atoms = tuple(f"p{i}" for i in range(n_atoms))
    return DFA(atoms, rows, roots, frozenset(draw(st.sets(st.integers(0, n_states - 1)))))


@SETTINGS
@given(rich_formulas(("a", "b", "c", "d"), max_leaves=9))
def test_path_primes_of_compiled_automata_are_the_walked_ones(f: Formula) -> None:
    dfa = automata.compile(f)
    assert dfa._ordered
    for q in dfa.states:
        assert dfa.guard_cubes(q) == reference_guards(dfa, q)


@settings(SETTINGS, max_examples=200)
@given(ordered_dfas())
def test_path_primes_of_random_diagrams_are_the_walked_ones(dfa: DFA) -> None:
    assert dfa._ordered
    for q in dfa.states:
        assert dfa.guard_cubes(q) == reference_guards(dfa, q)
    check_guards(dfa)


def test_unordered_diagrams_keep_the_walk() -> None:
    # b tested above a and below it: not ordered, so the guards come from the walks
    dfa = DFA(("a", "b"), [(1, -1, -2), (0, 0, -2), (1, 1, -1)], (2, -2), frozenset({1}))
    assert not dfa._ordered
    assert dfa.guard_cubes(0) == reference_guards(dfa, 0)
    check_guards(dfa)


@settings(SETTINGS, max_examples=300)
@given(
    st.sets(
        st.frozensets(st.tuples(st.integers(0, 4), st.booleans()), max_size=5).filter(
            lambda c: len({v for v, _ in c}) == len(c)
        ),
        max_size=12,
    )
)
def test_merge_cubes_is_the_merging_of_before(cubes: set[frozenset[tuple[int, bool]]]) -> None:
    assert merge_cubes(cubes) == reference_merge(cubes)
