"""``automata.compile`` against the reference semantics, on every short trace.

For random LTLf, LDLf and mixed formulas the compiled DFA must accept exactly the traces
that :mod:`ldlf.semantics` says satisfy the formula -- every trace up to length 4 over the
atoms, the empty trace included.  The automaton must also be complete, minimal (checked by
an independent Moore refinement over explicit letters) and canonically numbered
(breadth-first, recomputed independently), and the compiler must respect the logic:
``!f`` gives the complement, ``to_ldlf(f)`` and ``to_nnf(f)`` the same automaton.
"""

from __future__ import annotations

import pickle
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from oracle_automata import bfs_numbering, letters, mismatches, moore_partition
from strategies import formulas
from strategies_automata import rich_formulas

from ldlf import FACTORY, AutomatonError, ParseError, automata, parse, to_ldlf, to_nnf
from ldlf.automata import DFA
from ldlf.formula import Formula

AB = ("a", "b")
ABC = ("a", "b", "c")
ROOT = Path(__file__).resolve().parents[2]

# deterministic, no deadline (compiling can be slow on a loaded machine), modest sizes so
# that the whole tests/automata run stays well under a minute and a half
FAST = settings(
    max_examples=60,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
FEW = settings(FAST, max_examples=12)


def check_semantics(f: Formula, atoms: tuple[str, ...], max_len: int = 4) -> DFA:
    dfa = automata.compile(f)
    bad = mismatches(dfa, f, atoms, max_len)
    assert not bad, f"{f}: (trace, automaton, semantics) disagree on {bad}"
    return dfa


def check_shape(dfa: DFA, atoms: tuple[str, ...]) -> None:
    """Complete, every state reachable, minimal, canonically numbered."""
    alphabet = letters(atoms)
    assert dfa.initial == 0
    assert list(dfa.states) == list(range(dfa.num_states))
    for q in dfa.states:
        for x in alphabet:
            assert 0 <= dfa.step(q, x) < dfa.num_states
    order = bfs_numbering(dfa, alphabet)
    assert order == list(range(dfa.num_states)), f"not breadth-first numbered: {order}"
    blocks = moore_partition(dfa, alphabet)
    assert len(set(blocks)) == dfa.num_states, f"not minimal: Moore blocks {blocks}"


def same_automaton(x: DFA, y: DFA) -> bool:
    """Equal canonical DFAs; when a simplification dropped an atom from one alphabet (e.g.
    ``a M false`` folds to ``ff``), the same language with the same number of states."""
    if x.atoms == y.atoms:
        return x == y
    return x.num_states == y.num_states and x.equivalent(y)


# --- against the reference semantics ---------------------------------------------------------
@FAST
@given(formulas(kind="ltlf", atoms=AB, max_leaves=8))
def test_ltlf_two_atoms(f: Formula) -> None:
    check_shape(check_semantics(f, AB), AB)


@FAST
@given(formulas(kind="ldlf", atoms=AB, max_leaves=7))
def test_ldlf_two_atoms(f: Formula) -> None:
    check_shape(check_semantics(f, AB), AB)


@FAST
@given(formulas(kind="mixed", atoms=AB, max_leaves=8))
def test_mixed_two_atoms(f: Formula) -> None:
    check_shape(check_semantics(f, AB), AB)


@FEW
@given(formulas(kind="core", atoms=AB, max_leaves=7))
def test_core_two_atoms(f: Formula) -> None:
    check_shape(check_semantics(f, AB), AB)


@FEW
@given(formulas(kind="ltlf", atoms=ABC, max_leaves=8))
def test_ltlf_three_atoms(f: Formula) -> None:
    check_shape(check_semantics(f, ABC), ABC)


@FEW
@given(formulas(kind="mixed", atoms=ABC, max_leaves=7))
def test_mixed_three_atoms(f: Formula) -> None:
    check_shape(check_semantics(f, ABC), ABC)


@FAST
@given(rich_formulas(AB, modal=False, max_leaves=9))
def test_rich_ltlf_two_atoms(f: Formula) -> None:
    check_shape(check_semantics(f, AB), AB)


@FAST
@given(rich_formulas(AB, ltl=False, max_leaves=8))
def test_rich_ldlf_two_atoms(f: Formula) -> None:
    check_shape(check_semantics(f, AB), AB)


@FAST
@given(rich_formulas(AB, max_leaves=9))
def test_rich_mixed_two_atoms(f: Formula) -> None:
    check_shape(check_semantics(f, AB), AB)


@FEW
@given(rich_formulas(ABC, max_leaves=8))
def test_rich_mixed_three_atoms(f: Formula) -> None:
    check_shape(check_semantics(f, ABC), ABC)


@FAST
@given(rich_formulas(AB, max_leaves=9))
def test_rich_negation_is_complement(f: Formula) -> None:
    assert automata.compile(FACTORY.not_(f)) == automata.compile(f).complement()


@FAST
@given(rich_formulas(AB, max_leaves=9))
def test_rich_translations_same_automaton(f: Formula) -> None:
    dfa = automata.compile(f)
    assert same_automaton(automata.compile(to_nnf(f)), dfa)
    assert same_automaton(automata.compile(to_ldlf(f)), dfa)


@FAST
@given(
    st.lists(rich_formulas(AB, max_leaves=5), min_size=2, max_size=4),
    st.sampled_from(["and", "or", "nested"]),
)
def test_construction_strategies_agree(parts: list[Formula], shape: str) -> None:
    """The compositional route (products of the operands' minimal DFAs) and the monolithic
    one (one subset construction) give the same canonical automaton."""
    if shape == "and":
        f = FACTORY.and_(*parts)
    elif shape == "or":
        f = FACTORY.or_(*parts)
    else:
        f = FACTORY.or_(FACTORY.and_(*parts[:2]), FACTORY.not_(FACTORY.and_(*parts[1:])))
    auto = automata.compile(f)
    assert automata.compile(f, strategy="monolithic") == auto
    assert automata.compile(f, strategy="compositional") == auto
    assert not mismatches(auto, f, AB, 3)


def test_unknown_strategy() -> None:
    with pytest.raises(ValueError, match="strategy"):
        automata.compile("F a", strategy="fast")  # type: ignore[arg-type]


def test_compositional_state_limit() -> None:
    # each operand is small; the limit is hit by the products (2^5 states)
    text = " & ".join(f"F p{i}" for i in range(5))
    with pytest.raises(AutomatonError, match="at most 8 states"):
        automata.compile(text, max_states=8)
    with pytest.raises(AutomatonError, match="at most 8 states"):
        automata.compile(text, max_states=8, strategy="monolithic")


# hand-picked formulas that exercise each operator, the constants and the empty trace
HANDPICKED = [
    "a",
    "!a",
    "true",
    "false",
    "tt",
    "ff",
    "last",
    "end",
    "!end",
    "!last",
    "X a",
    "WX a",
    "X[!] a",
    "F a",
    "G a",
    "a U b",
    "a R b",
    "a W b",
    "a M b",
    "F(a & X b)",
    "G(a -> F b)",
    "G(a -> X b)",
    "a U (b R !a)",
    "X X last",
    "WX WX ff",
    "F last",
    "G F a",
    "F G a",
    "G(a <-> X b)",
    "(a U b) U a",
    "!(a U b)",
    "<a>tt",
    "<a>ff",
    "[a]ff",
    "[a]tt",
    "<true>end",
    "<true*>last",
    "[true*]<a>tt",
    "<(a + b)*; a & b>tt",
    "<(a; b)*>end",
    "[(a; b)*]F a",
    "<a?; b>tt",
    "<(a?; true)*>(b & !end)",
    "<(a & !b)?; true>end",
    "[true*](<a>tt -> <true*; b>tt)",
    "<(a*)*>end",
    "<(a?)*>tt",
    "<(tt?)*; b>tt",
    "[(ff?)*]a",
    "<(a + b?)*; true>end",
    "<a; true; b>end",
    "<true*; a; true>end",
]


@pytest.mark.parametrize("text", HANDPICKED)
def test_handpicked(text: str) -> None:
    f = parse(text)
    check_shape(check_semantics(f, AB, max_len=5), AB)


def test_empty_trace_conventions() -> None:
    """docs/design.md: `a` and `true` reject the empty trace; `G a`, `!a`, `WX a`, `tt` accept
    it."""
    for text in ("a", "true", "X a", "F a", "last"):
        assert not automata.compile(text).accepts([]), text
    for text in ("G a", "!a", "WX a", "tt", "end", "!true"):
        assert automata.compile(text).accepts([]), text
    last = automata.compile("last")
    assert [last.accepts([set()] * n) for n in range(4)] == [False, True, False, False]


# --- the logic: duality, translations, tautologies ------------------------------------------
@FAST
@given(formulas(kind="mixed", atoms=AB, max_leaves=8))
def test_negation_is_complement(f: Formula) -> None:
    assert automata.compile(FACTORY.not_(f)) == automata.compile(f).complement()


@FAST
@given(formulas(kind="ltlf", atoms=AB, max_leaves=8))
def test_to_ldlf_same_automaton(f: Formula) -> None:
    assert same_automaton(automata.compile(to_ldlf(f)), automata.compile(f))


@FAST
@given(formulas(kind="mixed", atoms=AB, max_leaves=8))
def test_to_nnf_same_automaton(f: Formula) -> None:
    assert same_automaton(automata.compile(to_nnf(f)), automata.compile(f))


@FEW
@given(
    formulas(kind="mixed", atoms=AB, max_leaves=6), formulas(kind="mixed", atoms=AB, max_leaves=6)
)
def test_boolean_connectives_are_products(f: Formula, g: Formula) -> None:
    cf, cg = automata.compile(f), automata.compile(g)
    conj = automata.compile(FACTORY.and_(f, g))
    disj = automata.compile(FACTORY.or_(f, g))
    assert conj.equivalent(cf.intersection(cg))
    assert disj.equivalent(cf.union(cg))
    if cf.atoms == cg.atoms == conj.atoms:  # same alphabet: canonical, so equal
        assert conj == cf.intersection(cg)
        assert disj == cf.union(cg)


TAUTOLOGIES = [
    "tt",
    "a | !a",
    "G a -> G a",
    "F a | G !a",
    "end | !end",
    "last | !last",
    "X a | WX !a",
    "(a U b) | !(a U b)",
    "<true*>end",
    "[a]tt",
    "G(a | !a)",
    "a -> a",
    "WX tt",
    "G tt",
    "!ff",
    "[true*](a -> a)",
    "true | end",
]
CONTRADICTIONS = [
    "ff",
    "false",
    "a & !a",
    "F a & G !a",
    "X ff",
    "F ff",
    "<a>ff",
    "end & !end",
    "last & end",
    "(a U b) & !(a U b)",
    "!tt",
    "X a & X !a & X tt",
    "F(last & X tt)",
    "<ff?>tt",
]


@pytest.mark.parametrize("text", TAUTOLOGIES)
def test_tautology_is_one_state_universal(text: str) -> None:
    dfa = automata.compile(text)
    assert dfa.num_states == 1
    assert dfa.accepting == frozenset({0})
    assert dfa.transitions(0) == [("true", 0)]


@pytest.mark.parametrize("text", CONTRADICTIONS)
def test_contradiction_is_one_state_empty(text: str) -> None:
    dfa = automata.compile(text)
    assert dfa.num_states == 1
    assert dfa.accepting == frozenset()
    assert dfa.is_empty()
    assert dfa.sinks == frozenset({0})


def test_atoms_are_the_formula_atoms_sorted() -> None:
    dfa = automata.compile('G(zeta -> F "alpha beta") & b U c')
    assert dfa.atoms == ("alpha beta", "b", "c", "zeta")
    assert automata.compile("tt").atoms == ()


def test_text_and_formula_give_the_same_dfa() -> None:
    text = "G(req -> F grant) & <(a + b)*; c>tt"
    assert automata.compile(text) == automata.compile(parse(text))


def test_parse_error_from_text() -> None:
    with pytest.raises(ParseError) as info:
        automata.compile("G(a ->)")
    assert info.value.column == 7


# --- symbolic alphabet: many atoms, few edges ------------------------------------------------
def test_thirty_atoms_disjunction() -> None:
    text = "G(" + " | ".join(f"a{i}" for i in range(30)) + ")"
    dfa = automata.compile(text)
    assert len(dfa.atoms) == 30
    assert dfa.num_states == 2
    assert dfa.num_transitions == 3  # stay, fall into the sink, sink loop
    assert dfa.accepts([{"a17"}, {"a0", "a29"}]) and not dfa.accepts([{"a3"}, set()])
    assert len(dfa.nodes) <= 31  # one row per atom, never 2^30 letters


def test_twenty_four_step_chain() -> None:
    n = 24
    text = f"p{n - 1}"
    for i in range(n - 2, -1, -1):
        text = f"p{i} & F({text})"
    dfa = automata.compile(f"F({text})")
    assert dfa.num_states == n + 1
    # from state i one letter can complete any number of further steps: at most n+1-i edges
    assert dfa.num_transitions <= (n + 1) * (n + 2) // 2
    for q in dfa.states:
        assert len(dfa.transitions(q)) <= n + 1 - q
    trace = [{f"p{i}"} for i in range(n)]
    assert dfa.accepts(trace)
    assert not dfa.accepts(trace[:-1] + [set()])
    assert dfa.accepts([{f"p{i}" for i in range(n)}])


# --- deep nestings: no blow-up of the obligations ------------------------------------------
def test_deep_eventually_always_chains() -> None:
    # 1,000 levels of G F and 10,000 of F: each is one short chain after prepare
    assert automata.compile("G F " * 1000 + "p") == automata.compile("G F p")
    assert automata.compile("F " * 10_000 + "p") == automata.compile("F p")


def test_nested_obligations_are_conjoined_outermost_first() -> None:
    # G(q | F(q | F(q | …))): every state holds the nested obligations of all levels; in
    # another order their partial conjunctions grew exponentially (30 levels took hours)
    deep = automata.compile("G (q | F " * 30 + "p" + ")" * 30)
    short = automata.compile("G (q | F (q | F p))")
    assert deep.num_states == short.num_states == 2
    assert deep.equivalent(short)


# --- the state limit -----------------------------------------------------------------------
def test_max_states_limit() -> None:
    text = " & ".join(f"F p{i}" for i in range(1, 7))  # 2^6 = 64 states
    with pytest.raises(AutomatonError, match=r"at most 3 states"):
        automata.compile(text, max_states=3)
    assert automata.compile(text, max_states=64).num_states == 64


def test_max_states_message_names_the_formula() -> None:
    with pytest.raises(AutomatonError) as info:
        automata.compile("F(p1 & X(X(X last)))", max_states=2)
    assert "F" in str(info.value) and "state" in str(info.value)


# --- values: pickle, letters ----------------------------------------------------------------
def test_pickle_round_trip() -> None:
    dfa = automata.compile("G(a -> F b) & <(a + c)*; b>tt")
    back = pickle.loads(pickle.dumps(dfa))
    assert back == dfa and hash(back) == hash(dfa)
    alphabet = letters(dfa.atoms)
    assert all(back.step(q, x) == dfa.step(q, x) for q in dfa.states for x in alphabet)
    assert back.accepts([{"a"}, {"b"}])


def test_step_ignores_foreign_atoms_and_rejects_strings() -> None:
    dfa = automata.compile("F a")
    assert dfa.step(0, {"a", "zzz"}) == dfa.step(0, {"a"})
    assert dfa.step(0, {"zzz"}) == dfa.step(0, set())
    with pytest.raises(TypeError):
        dfa.step(0, "a")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        dfa.accepts(["a"])  # type: ignore[list-item]


# --- stable numbering across processes -------------------------------------------------------
STABLE = "G(req -> F grant) & (a U (b R !c)) & <(x + y)*; z>tt"


@pytest.mark.parametrize("seed", ["0", "12345"])
def test_numbering_is_independent_of_hash_seed(seed: str) -> None:
    code = f"import automata; print(automata.compile({STABLE!r}).to_json(), end='')"
    env = {"PYTHONHASHSEED": seed, "PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, check=True
    ).stdout
    assert out == automata.compile(STABLE).to_json()
