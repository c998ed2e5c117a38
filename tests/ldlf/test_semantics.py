"""The reference semantics: hand-written truth tables, hand-checked LDLf cases, and laws.

The truth tables are written from the definitions in docs/design.md (position n is the end of a
trace of n letters).  The laws (fixpoint unfoldings, dualities, regex algebra) are a second,
structurally different characterisation of the same semantics, checked on random formulas
and traces at *every* position, so a slip in one operator of the evaluator cannot hide.
"""

from __future__ import annotations

import time

import pytest
from hypothesis import given, settings
from strategies import formulas, regexes, traces

from ldlf import evaluate, parse
from ldlf import formula as F
from ldlf.formula import FACTORY
from ldlf.semantics import holds_at

A, B, C, AB, E = {"a"}, {"b"}, {"c"}, {"a", "b"}, set()

# (formula, trace, expected) -- every operator, the empty trace first
TRUTH_TABLE = [
    # constants and atoms on the empty trace (docs/design.md: "Consequences")
    ("a", [], False),
    ("true", [], False),
    ("false", [], False),
    ("tt", [], True),
    ("ff", [], False),
    ("last", [], False),
    ("end", [], True),
    ("!a", [], True),
    ("!true", [], True),
    ("!tt", [], False),
    ("a & b", [], False),
    ("a | tt", [], True),
    ("a -> b", [], True),
    ("a <-> b", [], True),
    ("X a", [], False),
    ("X tt", [], False),
    ("WX a", [], True),
    ("WX ff", [], True),
    ("F a", [], False),
    ("F tt", [], False),
    ("G a", [], True),
    ("G ff", [], True),
    ("a U b", [], False),
    ("tt U tt", [], False),
    ("a R b", [], True),
    ("ff R ff", [], True),
    ("a W b", [], True),
    ("a M b", [], False),
    ("<a>tt", [], False),
    ("<true>tt", [], False),
    ("[a]ff", [], True),
    ("<true*>tt", [], True),
    ("<true*>end", [], True),
    ("[true*]ff", [], False),
    ("<tt?>tt", [], True),
    ("<a?>tt", [], False),
    ("<(a?)*>tt", [], True),
    # one letter
    ("a", [A], True),
    ("b", [A], False),
    ("true", [E], True),
    ("false", [AB], False),
    ("last", [A], True),
    ("end", [A], False),
    ("!a", [A], False),
    ("!b", [A], True),
    ("X a", [A], False),
    ("X tt", [A], False),
    ("WX ff", [A], True),
    ("WX a", [A], True),
    ("F a", [A], True),
    ("G a", [A], True),
    ("G b", [A], False),
    ("a U b", [A], False),
    ("b U a", [A], True),
    ("a R b", [A], False),
    ("a R b", [B], True),
    ("a W b", [A], True),
    ("a M b", [AB], True),
    ("a M b", [A], False),
    ("a -> b", [A], False),
    ("a -> b", [AB], True),
    ("a <-> b", [A], False),
    ("a <-> b", [E], True),
    ("a & b", [AB], True),
    ("a | b", [E], False),
    # two and more letters
    ("X b", [A, B], True),
    ("X a", [A, B], False),
    ("X X a", [A, A], False),
    ("WX X a", [A, A], False),
    ("X WX ff", [A, B], True),
    ("WX b", [A, B], True),
    ("WX a", [A, B], False),
    ("X last", [A, B], True),
    ("last", [A, B], False),
    ("X end", [A, B], False),
    ("F last", [A, B], True),
    ("F end", [A, B], False),
    ("G !end", [A, B], True),
    ("G F b", [A, B], True),
    ("F G a", [A, B], False),
    ("G (a | b)", [A, B, AB], True),
    ("G a", [A, B, AB], False),
    ("F (a & b)", [A, AB], True),
    ("a U b", [A, B], True),
    ("a U b", [A, E, B], False),
    ("a U c", [A, B], False),
    ("b U a", [A, B], True),
    ("a U b", [A, A, A], False),
    ("a R b", [A, B], False),
    ("b R a", [A, B], False),
    ("b R (a | b)", [A, B], True),
    ("a R b", [B, AB, A], True),
    ("a R b", [B, B, B], True),
    ("a R b", [B, E, A], False),
    ("a W c", [A, B], False),
    ("a W b", [A, B], True),
    ("(a | b) W c", [A, B], True),
    ("a W b", [A, A, A], True),
    ("a W b", [A, E, B], False),
    ("a M b", [A, B], False),
    ("b M a", [A, AB], True),
    ("b M a", [A, E, AB], False),
    ("b M a", [B, AB], False),
]

# hand-checked LDLf cases
LDLF_CASES = [
    ("<true>tt", [A], True),
    ("<true>end", [A], True),
    ("<true>end", [A, B], False),
    ("[true]ff", [A], False),
    ("[true]ff", [], True),
    ("<a; b>tt", [A, B], True),
    ("<a; b>tt", [B, A], False),
    ("<a; b>tt", [A], False),
    ("<a; b>end", [A, B], True),
    ("<a; b>end", [A, B, A], False),
    ("<a*; b>tt", [A, A, B], True),
    ("<a*; b>tt", [A, E, B], False),
    ("<a*; b>tt", [B], True),
    ("<(a + b)*; c>tt", [A, B, C], True),
    ("<(a + b)*; c>tt", [A, C], True),
    ("<(a + b)*; c>tt", [C], True),
    ("<(a + b)*; c>tt", [E, C], False),
    ("[true*](<red>tt -> <true*; green>tt)", [{"red"}, {"green"}], True),
    ("[true*](<red>tt -> <true*; green>tt)", [{"red"}], False),
    ("[true*](<red>tt -> <true*; green>tt)", [{"green"}, {"red"}], False),
    ("[true*](<red>tt -> <true*; green>tt)", [{"red", "green"}], True),
    ("[true*](<red>tt -> <true*; green>tt)", [], True),
    ("<(a & !b)?; true>end", [A], True),
    ("<(a & !b)?; true>end", [AB], False),
    ("<(a & !b)?; true>end", [A, A], False),
    ("<a?; b?>tt", [AB], True),
    ("<a?; b?>tt", [A], False),
    ("<a?; b?>tt", [A, B], False),
    ("<(a?; true)*>(b & !end)", [A, A, B], True),
    ("<(a?; true)*>(b & !end)", [A, E, B], False),
    ("<true*>(a & last)", [E, A], True),
    ("<true*>(a & last)", [A, E], False),
    ("[a*]b", [B], True),
    ("[a*]b", [A, B], False),
    ("[a*]b", [AB, AB, B], True),
    ("[a*](b | end)", [A, A], False),
    ("[a*](b | end)", [AB, A, B], False),
    ("[b; a]ff", [B, A], False),
    ("[b; a]ff", [B, B], True),
    ("<(a; b)*>end", [A, B, A, B], True),
    ("<(a; b)*>end", [A, B, A], False),
    ("<(a; b)*>end", [], True),
    ("[(a; b)*]!end", [A, B], False),
    ("<((a; b) + (b; a))*>end", [A, B, B, A], True),
    ("<(a + b; c)*>end", [A, B, C, A], True),
    ("<(a + b; c)*>end", [B, A], False),
    ("<true; true; true>tt", [E, E, E], True),
    ("<true; true; true>tt", [E, E], False),
    ("<(F b)?; a>tt", [A, B], True),
    ("<(F b)?; a>tt", [A, A], False),
    ("<true*>(X end)", [A], False),
    ("<a>(<b>tt & <b; c>tt)", [A, B, C], True),
    ("[true*]<true*>a", [A, B], False),
    ("X[!] a", [E, A], True),
    ('"red cell" U done', [{"red cell"}, {"done"}], True),
]


def _trace_id(case: tuple[str, list[set[str]], bool]) -> str:
    f, t, want = case
    letters = ",".join("{" + " ".join(sorted(s)) + "}" for s in t)
    return f"{f} on [{letters}] is {want}"


@pytest.mark.parametrize("case", TRUTH_TABLE, ids=_trace_id)
def test_truth_table(case: tuple[str, list[set[str]], bool]) -> None:
    text, trace, expected = case
    assert evaluate(parse(text), trace) is expected


@pytest.mark.parametrize("case", LDLF_CASES, ids=_trace_id)
def test_ldlf_cases(case: tuple[str, list[set[str]], bool]) -> None:
    text, trace, expected = case
    assert evaluate(parse(text), trace) is expected


def test_holds_at_positions() -> None:
    t = [A, B, E]
    assert holds_at(parse("last"), t) == [False, False, True, False]
    assert holds_at(parse("end"), t) == [False, False, False, True]
    assert holds_at(parse("a"), t) == [True, False, False, False]
    assert holds_at(parse("true"), t) == [True, True, True, False]
    assert holds_at(parse("a U b"), t) == [True, True, False, False]
    assert holds_at(parse("G !a"), t) == [False, True, True, True]
    assert holds_at(parse("WX ff"), t) == [False, False, True, True]
    assert holds_at(parse("<true*>end"), t) == [True] * 4
    assert holds_at(parse("tt"), []) == [True]


def test_last_holds_only_at_n_minus_1() -> None:
    for n in range(0, 6):
        assert holds_at(parse("last"), [E] * n) == [i == n - 1 for i in range(n + 1)]


def test_accepts_text_and_any_iterables() -> None:
    assert evaluate("F(a & X F b)", [A, E, B])
    assert evaluate("F b", (frozenset(x) for x in [A, B]))  # generator of frozensets
    assert evaluate("a & b", [["a", "b"]])  # a letter may be any iterable of names
    assert evaluate("G !c", [{"d", "e"}, {"zz"}])  # unknown atoms are just other atoms
    # a mapping is an assignment: the atoms mapped to a true value are true
    assert evaluate("a & !b", [{"a": True, "b": False}])
    assert evaluate("X c", [{}, {"c": 1, "d": 0}])


@pytest.mark.parametrize("trace", ["ab", ["a"], [{"a"}, "b"], [{"a"}, 3]])
def test_bad_traces_are_type_errors(trace: object) -> None:
    with pytest.raises(TypeError, match="expected"):
        evaluate(parse("a"), trace)  # type: ignore[arg-type]


def test_non_formula_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="expected a Formula"):
        evaluate(FACTORY.patom("a"), [A])  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="internal"):
        evaluate(FACTORY.fmark(FACTORY.atom("a")), [A])


def test_long_trace_is_fast() -> None:
    f = parse(
        "G(a -> F b) & (a U (b R !c)) & <(a + b)*; c>tt & [true*](<a>tt -> <true*; b>tt)"
        " & X WX F last"
    )
    trace = [set("ab"[i % 2]) for i in range(198)] + [B, C]  # a b a b ... a b b c
    start = time.perf_counter()
    assert evaluate(f, trace) is True
    trace[198] = A  # now the last a (at 198) is never followed by a b
    assert evaluate(f, trace) is False
    assert time.perf_counter() - start < 5.0


# --- laws on random formulas, at every position ---------------------------------------------
AB2 = ("a", "b")
SMALL = settings(max_examples=60)


def _same(f: object, g: object, t: list[frozenset[str]]) -> None:
    assert holds_at(f, t) == holds_at(g, t), (str(f), str(g), t)  # type: ignore[arg-type]


@SMALL
@given(formulas("mixed", AB2, max_leaves=4), formulas("mixed", AB2, max_leaves=4), traces(AB2))
def test_ltlf_unfoldings(phi, psi, t) -> None:  # type: ignore[no-untyped-def]
    f, n, x = FACTORY, FACTORY.not_, FACTORY.next
    not_end = n(f.end())
    # φ U ψ ≡ (ψ ∧ ¬end) ∨ (φ ∧ X(φ U ψ))
    u = f.until(phi, psi)
    _same(u, f.or_(f.and_(psi, not_end), f.and_(phi, x(u))), t)
    # φ R ψ ≡ ¬(¬φ U ¬ψ)
    _same(f.release(phi, psi), n(f.until(n(phi), n(psi))), t)
    # F φ ≡ tt U φ,  G φ ≡ ¬F¬φ,  X φ ≡ ¬WX¬φ
    _same(f.eventually(phi), f.until(f.tt(), phi), t)
    _same(f.always(phi), n(f.eventually(n(phi))), t)
    _same(x(phi), n(f.weak_next(n(phi))), t)
    # W and M by their definitions; M is the dual of W
    _same(f.weak_until(phi, psi), f.or_(u, f.always(phi)), t)
    _same(f.strong_release(phi, psi), n(f.weak_until(n(phi), n(psi))), t)
    # last ≡ true ∧ WX ff (not X end: X needs a next letter)
    _same(f.last(), f.and_(f.prop_true(), f.weak_next(f.ff())), t)


@SMALL
@given(
    regexes(formulas("mixed", AB2, max_leaves=2), AB2),
    regexes(formulas("mixed", AB2, max_leaves=2), AB2),
    formulas("mixed", AB2, max_leaves=3),
    traces(AB2),
)
def test_regex_laws(r1, r2, phi, t) -> None:  # type: ignore[no-untyped-def]
    f = FACTORY
    dia = f.diamond
    _same(f.box(r1, phi), f.not_(dia(r1, f.not_(phi))), t)
    _same(dia(f.rseq(r1, r2), phi), dia(r1, dia(r2, phi)), t)
    _same(dia(f.runion(r1, r2), phi), f.or_(dia(r1, phi), dia(r2, phi)), t)
    star = f.rstar(r1)
    _same(dia(star, phi), f.or_(phi, dia(r1, dia(star, phi))), t)
    _same(dia(f.rtest(phi), f.tt()), phi, t)
    _same(dia(f.rprop(f.ptrue()), f.tt()), f.prop_true(), t)
    _same(f.box(f.rprop(f.ptrue()), f.ff()), f.end(), t)


@SMALL
@given(formulas("ltlf", AB2, max_leaves=5), traces(AB2))
def test_ltlf_against_the_design_translation_by_hand(phi, t) -> None:  # type: ignore[no-untyped-def]
    # The docs/design.md equations written out here, independently of ldlf.translate.
    f = FACTORY
    true_step = f.rprop(f.ptrue())
    not_end = f.not_(f.end())
    _same(f.next(phi), f.diamond(true_step, f.and_(phi, not_end)), t)
    _same(f.weak_next(phi), f.box(true_step, f.or_(phi, f.end())), t)
    _same(f.eventually(phi), f.diamond(f.rstar(true_step), f.and_(phi, not_end)), t)
    _same(f.always(phi), f.box(f.rstar(true_step), f.or_(phi, f.end())), t)
    psi = f.not_(phi)
    loop = f.rstar(f.rseq(f.rtest(phi), true_step))
    _same(f.until(phi, psi), f.diamond(loop, f.and_(psi, not_end)), t)


# --- a second, independent evaluator: textbook recursion, one position at a time ------------
# Plain Python over small formulas (recursion is fine here: the generated formulas are
# shallow); it shares no code with ldlf.semantics, which works on whole vectors and matrices.
def _letter_sat(p: F.Prop, letter: frozenset[str]) -> bool:
    match p:
        case F.PAtom():
            return p.name in letter
        case F.PTrue():
            return True
        case F.PFalse():
            return False
        case F.PNot():
            return not _letter_sat(p.arg, letter)
        case F.PAnd():
            return all(_letter_sat(q, letter) for q in p.args)
        case F.POr():
            return any(_letter_sat(q, letter) for q in p.args)
    raise AssertionError(p)


def _reach(r: F.Regex, t: list[frozenset[str]], i: int) -> set[int]:
    match r:
        case F.RProp():
            return {i + 1} if i < len(t) and _letter_sat(r.prop, t[i]) else set()
        case F.RTest():
            return {i} if _sat(r.arg, t, i) else set()
        case F.RSeq():
            now = {i}
            for part in r.args:
                now = {k for j in now for k in _reach(part, t, j)}
            return now
        case F.RUnion():
            return set().union(*(_reach(part, t, i) for part in r.args))
        case F.RStar():
            seen, todo = {i}, [i]
            while todo:
                for k in _reach(r.arg, t, todo.pop()):
                    if k not in seen:
                        seen.add(k)
                        todo.append(k)
            return seen
    raise AssertionError(r)


def _sat(f: F.Formula, t: list[frozenset[str]], i: int) -> bool:
    n = len(t)
    match f:
        case F.Atom():
            return i < n and f.name in t[i]
        case F.PropTrue():
            return i < n
        case F.PropFalse() | F.FF():
            return False
        case F.TT():
            return True
        case F.End():
            return i == n
        case F.Last():
            return i == n - 1
        case F.Not():
            return not _sat(f.arg, t, i)
        case F.And():
            return all(_sat(g, t, i) for g in f.args)
        case F.Or():
            return any(_sat(g, t, i) for g in f.args)
        case F.Implies():
            return not _sat(f.left, t, i) or _sat(f.right, t, i)
        case F.Equiv():
            return _sat(f.left, t, i) == _sat(f.right, t, i)
        case F.Next():
            return i + 1 < n and _sat(f.arg, t, i + 1)
        case F.WeakNext():
            return i + 1 >= n or _sat(f.arg, t, i + 1)
        case F.Eventually():
            return any(_sat(f.arg, t, j) for j in range(i, n))
        case F.Always():
            return all(_sat(f.arg, t, j) for j in range(i, n))
        case F.Until():
            return any(
                _sat(f.right, t, j) and all(_sat(f.left, t, k) for k in range(i, j))
                for j in range(i, n)
            )
        case F.Release():
            return all(
                _sat(f.right, t, j) or any(_sat(f.left, t, k) for k in range(i, j))
                for j in range(i, n)
            )
        case F.WeakUntil():
            return _sat(FACTORY.until(f.left, f.right), t, i) or _sat(FACTORY.always(f.left), t, i)
        case F.StrongRelease():
            return _sat(FACTORY.until(f.right, FACTORY.and_(f.left, f.right)), t, i)
        case F.Diamond():
            return any(_sat(f.arg, t, j) for j in _reach(f.regex, t, i))
        case F.Box():
            return all(_sat(f.arg, t, j) for j in _reach(f.regex, t, i))
    raise AssertionError(f)


@settings(max_examples=200)
@given(formulas("mixed", AB2, max_leaves=7), traces(AB2))
def test_against_an_independent_textbook_evaluator(f, t) -> None:  # type: ignore[no-untyped-def]
    assert holds_at(f, t) == [_sat(f, t, i) for i in range(len(t) + 1)], (str(f), t)


@pytest.mark.parametrize("case", TRUTH_TABLE + LDLF_CASES, ids=_trace_id)
def test_tables_against_the_textbook_evaluator(case: tuple[str, list[set[str]], bool]) -> None:
    text, trace, expected = case
    assert _sat(parse(text), [frozenset(x) for x in trace], 0) is expected
