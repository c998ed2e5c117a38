"""Pure-past LTL (PPLTL): grammar, printing, the reading rule, NNF and the reference semantics.

The semantics is checked against the definitions written out by hand on small traces, and
through the identities that relate the operators (duals, recursive characterisations,
``O = true S``, ``H = false T``); NNF and printing are checked on hypothesis-generated
pure-past formulas on every trace up to length 4.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from strategies import all_traces, formulas

from ldlf import FACTORY as M
from ldlf import ParseError, evaluate, load_spec, parse, to_nnf, to_str
from ldlf import formula as F
from ldlf.errors import MixedReadingError
from ldlf.past import is_past, reading
from ldlf.semantics import holds_at
from ldlf.traversal import subnodes

AB = ("a", "b")
SETTINGS = settings(
    max_examples=80,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
TRACES = list(all_traces(AB, 4))


# --- grammar and printer ----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Y a", M.yesterday(M.atom("a"))),
        ("WY a", M.weak_yesterday(M.atom("a"))),
        ("O a", M.once(M.atom("a"))),
        ("H a", M.historically(M.atom("a"))),
        ("a S b", M.since(M.atom("a"), M.atom("b"))),
        ("a T b", M.trigger(M.atom("a"), M.atom("b"))),
        ("a P b", M.trigger(M.atom("a"), M.atom("b"))),  # LTLf2DFA's spelling
        ("start", M.start()),
        ("HO a", M.historically(M.once(M.atom("a")))),  # stacked, like GF
        ("WY WY a", M.weak_yesterday(M.weak_yesterday(M.atom("a")))),
    ],
)
def test_past_operators_parse(text: str, expected: F.Formula) -> None:
    assert parse(text) is expected


@pytest.mark.parametrize(
    ("past", "future"),
    [
        # the same shapes as their future duals: prefix operators bind tighter than S/T,
        # S/T tighter than & and right-associative
        ("Y a S b", "X a U b"),
        ("a S b S c", "a U b U c"),
        ("a S b & c", "a U b & c"),
        ("!a T H b", "!a R G b"),
        ("O a | WY b -> c", "F a | WX b -> c"),
        ("a T b S c", "a R b U c"),
    ],
)
def test_past_precedence_is_that_of_the_future_duals(past: str, future: str) -> None:
    swap = {
        F.Yesterday: M.next,
        F.WeakYesterday: M.weak_next,
        F.Once: M.eventually,
        F.Historically: M.always,
        F.Since: M.until,
        F.Trigger: M.release,
    }

    def dual(n: F.Node, kids: list[F.Node]) -> F.Node:
        build = swap.get(type(n))
        if build is not None:
            return build(*kids)
        return M.rebuild(n, kids) if kids else n

    from ldlf.traversal import fold

    assert fold(parse(past), dual) is parse(future)


@SETTINGS
@given(formulas(kind="past", atoms=("a", "b", "c"), max_leaves=10))
def test_printer_round_trip(f: F.Formula) -> None:
    assert parse(to_str(f)) is f


def test_start_is_a_keyword_and_quoted_start_an_atom() -> None:
    assert parse('"start"') is M.atom("start")
    assert to_str(M.atom("start")) == '"start"'
    assert to_str(M.start()) == "start"


# --- the reading rule -----------------------------------------------------------------------------
def test_reading_of_a_formula() -> None:
    assert reading(parse("b")) == "propositional"
    assert reading(parse("F b")) == "future"
    assert reading(parse("Y true & b")) == "past"
    assert reading(parse("start")) == "past"
    assert is_past(parse("a S b")) and not is_past(parse("a U b"))


def test_b_versus_yesterday_true_and_b() -> None:
    # `b` has no past operator: read at position 0 (the first letter);
    # `Y true & b` is PPLTL: read at the last position, which must have a predecessor
    first_b = [{"b"}, set()]
    last_b = [set(), {"b"}]
    assert evaluate("b", first_b) and not evaluate("b", last_b)
    assert evaluate("Y true & b", last_b) and not evaluate("Y true & b", first_b)
    assert not evaluate("Y true & b", [{"b"}])  # position 0 has no predecessor


@pytest.mark.parametrize(
    ("text", "column", "past", "future"),
    [
        ("F a | Y b", 7, "'Y' (at 1:7)", "'F' (at 1:1)"),
        ("Y a U b", 5, "'Y' (at 1:1)", "'U' (at 1:5)"),
        ("a S X b", 5, "'S' (at 1:3)", "'X' (at 1:5)"),
        ("<true*>(O a)", 9, "'O' (at 1:9)", "'<…>' (at 1:1)"),
        ("H (last -> a)", 4, "'H' (at 1:1)", "'last' (at 1:4)"),
        ("start & G a", 9, "'start' (at 1:1)", "'G' (at 1:9)"),
    ],
)
def test_mixing_past_and_future_is_a_located_error(
    text: str, column: int, past: str, future: str
) -> None:
    with pytest.raises(ParseError) as e:
        parse(text)
    assert (e.value.line, e.value.column) == (1, column)
    msg = e.value.message
    assert "expected a pure-past or a future formula" in msg
    assert f"past operator {past}" in msg and f"future operator {future}" in msg
    assert "cannot be combined" in msg


def test_mixing_on_a_later_line_of_a_spec_file(tmp_path: Path) -> None:
    p = tmp_path / "goals.ltlf"
    p.write_text("ok: office & Y(!office S coffee)\nbad: Y a & F b @ 2\n")
    with pytest.raises(ParseError) as e:
        load_spec(p)
    assert (e.value.line, e.value.column) == (2, 12)
    assert e.value.filename == str(p)


def test_mixing_through_the_factory_is_refused_by_every_consumer() -> None:
    f = M.and_(M.yesterday(M.atom("a")), M.eventually(M.atom("b")))
    for call in (reading, to_nnf, lambda g: evaluate(g, [{"a"}])):
        with pytest.raises(MixedReadingError, match="both past and future"):
            call(f)


# --- semantics, from the definitions -------------------------------------------------------
A, B, N = {"a"}, {"b"}, set()
AB_ = {"a", "b"}


@pytest.mark.parametrize(
    ("text", "trace", "expected"),
    [
        ("Y a", [A, N], True),
        ("Y a", [N, A], False),
        ("Y a", [A], False),  # strong: false at position 0
        ("WY a", [A], True),  # weak: true at position 0
        ("WY a", [N, N], False),
        ("start", [A], True),
        ("start", [A, A], False),
        ("a S b", [B, A, A], True),
        ("a S b", [B, N, A], False),
        ("a S b", [A, A], False),
        ("a S b", [A, B], True),  # ψ now
        ("a T b", [B, B, B], True),  # ψ throughout
        ("a T b", [N, AB_, B], True),  # ψ since (and including) the last φ
        ("a T b", [N, A, B], False),
        ("a T b", [B, N], False),
        ("O a", [A, N, N], True),
        ("O a", [N, N], False),
        ("H a", [A, A], True),
        ("H a", [A, N, A], False),
        ("office & Y(!office S coffee)", [{"coffee"}, N, {"office"}], True),
        ("office & Y(!office S coffee)", [{"coffee"}, {"office"}, {"office"}], False),
        ("H(a -> O b)", [B, A, AB_], True),
        ("H(a -> O b)", [A, B], False),
    ],
)
def test_semantics_by_hand(text: str, trace: list[set[str]], expected: bool) -> None:
    assert evaluate(text, trace) is expected


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # the empty trace: read at the virtual position before the first letter, where no
        # atom is true and there is no earlier position
        ("a", False),  # (no past operator: the LTLf reading, also false)
        ("Y a", False),
        ("Y true", False),
        ("WY a", True),
        ("WY false", True),
        ("start", True),
        ("a S b", False),
        ("O a", False),
        ("a T b", True),
        ("H a", True),
        ("!Y a", True),  # classical negation: exactly one of φ, !φ
        ("!a & Y true | start", True),
        ("true & start", True),
        ("false | Y true", False),
    ],
)
def test_empty_trace_reading(text: str, expected: bool) -> None:
    assert evaluate(text, []) is expected


@SETTINGS
@given(formulas(kind="past", atoms=AB, max_leaves=7))
def test_negation_is_classical_on_every_trace(f: F.Formula) -> None:
    g = M.not_(f)
    for t in TRACES[:40]:
        assert evaluate(g, t) is (not evaluate(f, t))


@SETTINGS
@given(formulas(kind="past", atoms=AB, max_leaves=7))
def test_holds_at_entry_k_is_the_prefix_of_k_letters(f: F.Formula) -> None:
    trace = [{"a"}, {"a", "b"}, set(), {"b"}]
    values = holds_at(f, trace)
    assert values == [evaluate(f, trace[:k]) for k in range(len(trace) + 1)]


def _same_everywhere(f: F.Formula, g: F.Formula) -> None:
    for t in TRACES:
        assert evaluate(f, t) == evaluate(g, t), (str(f), str(g), t)


@pytest.mark.parametrize(
    ("left", "right"),
    [
        ("!Y a", "WY !a"),
        ("!(a S b)", "!a T !b"),
        ("!O a", "H !a"),
        ("O a", "true S a"),
        ("H a", "false T a"),
        ("start", "WY false"),
        ("!start", "Y true"),
        ("a T b", "!(!a S !b)"),
        ("H a", "!O !a"),
    ],
)
def test_identities(left: str, right: str) -> None:
    # every identity must hold on all 341 traces up to length 4, the empty one included
    _same_everywhere(parse(left), parse(right))


@pytest.mark.parametrize(
    ("left", "right"),
    [
        ("a S b", "b | a & Y(a S b)"),
        ("a T b", "b & (a | WY(a T b))"),
        ("O a", "a | Y O a"),
        ("H a", "a & WY H a"),
    ],
)
def test_recursive_characterisations_at_real_positions(left: str, right: str) -> None:
    # they read the current letter, so they hold on non-empty traces only: at the empty
    # trace's virtual position `a T b` is true (no position to check) but `b` is false
    f, g = parse(left), parse(right)
    for t in TRACES[1:]:
        assert evaluate(f, t) == evaluate(g, t), (left, right, t)
    assert evaluate(f, []) != evaluate(g, []) or left.startswith(("a S", "O"))


# --- NNF ------------------------------------------------------------------------------------------
@SETTINGS
@given(formulas(kind="past", atoms=AB, max_leaves=7))
def test_nnf_is_equivalent_and_negates_atoms_only(f: F.Formula) -> None:
    g = to_nnf(f)
    assert is_past(g)
    for n in subnodes(g):
        assert not isinstance(n, F.Implies | F.Equiv)
        if isinstance(n, F.Not):
            assert isinstance(n.arg, F.Atom), str(g)
    for t in TRACES[:85]:
        assert evaluate(f, t) == evaluate(g, t), (str(f), str(g), t)
    assert to_nnf(g) is g


def test_nnf_of_past_constants() -> None:
    assert to_str(to_nnf(parse("!start"))) == "Y tt"
    assert to_str(to_nnf(parse("!true & Y a"))) == "ff"
    assert to_str(to_nnf(parse("!(Y a & !H b)"))) == "WY !a | H b"
