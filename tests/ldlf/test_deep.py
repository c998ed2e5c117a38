"""Deep formulas: parse, print, transform and evaluate with no Python recursion over them.

Each test runs with the recursion limit *lowered* to a few hundred frames above the current
depth (never raised), so any code that recursed over a 3,000-10,000-deep formula would fail
here with RecursionError.
"""

from __future__ import annotations

import inspect
import pickle
import sys
from collections.abc import Callable, Iterator

import pytest

from ldlf import evaluate, parse, to_ldlf, to_nnf, to_str
from ldlf import formula as F
from ldlf.formula import FACTORY as M
from ldlf.semantics import holds_at

HEADROOM = 250  # frames above the test's own depth: plenty for iterative code


@pytest.fixture(autouse=True)
def shallow_stack() -> Iterator[None]:
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(min(old, len(inspect.stack(0)) + HEADROOM))
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


def _depth(f: F.Node) -> int:
    """Nesting depth, computed with an explicit stack."""
    best, stack = 0, [(f, 1)]
    seen: set[tuple[int, int]] = set()
    while stack:
        n, d = stack.pop()
        if (id(n), d) in seen:
            continue
        seen.add((id(n), d))
        best = max(best, d)
        stack.extend((c, d + 1) for c in n.children)
    return best


# name -> (text, a check of the parsed shape, a trace, the expected truth value)
TRACE = [{"a"}, {"a", "b"}, {"a"}, {"b"}]
CASES: dict[str, tuple[str, Callable[[F.Formula], bool], list[set[str]], bool]] = {
    "10000 nested X": ("X " * 10000 + "a", lambda f: _depth(f) == 10001, TRACE, False),
    "5000 nested WX": ("WX " * 5000 + "a", lambda f: _depth(f) == 5001, TRACE, True),
    "5000 nested parentheses": (
        "(" * 5000 + "a" + ")" * 5000,
        lambda f: f is M.atom("a"),
        TRACE,
        True,
    ),
    "5000-term conjunction": (
        " & ".join(f"p{i}" for i in range(5000)),
        lambda f: isinstance(f, F.And) and len(f.args) == 5000,
        TRACE,
        False,
    ),
    "5000-term disjunction": (
        " | ".join(["b"] + [f"p{i}" for i in range(4999)]),
        lambda f: isinstance(f, F.Or) and len(f.args) == 5000,
        TRACE,
        False,
    ),
    "3000-step regex": (
        "<" + "; ".join(["true"] * 3000) + ">tt",
        lambda f: isinstance(f, F.Diamond) and len(f.regex.args) == 3000,
        TRACE,
        False,
    ),
    "3000-step regex in a box": (
        "[" + "; ".join(["a"] * 3000) + "]ff",
        lambda f: isinstance(f, F.Box) and len(f.regex.args) == 3000,
        TRACE,
        True,
    ),
    "5000 chained U": (" U ".join(["a"] * 4999 + ["b"]), lambda f: _depth(f) == 5000, TRACE, True),
    "5000 chained ->": (" -> ".join(["b"] * 5000), lambda f: _depth(f) == 5000, TRACE, True),
    "10001 negations": ("!" * 10001 + "a", lambda f: f is M.not_(M.atom("a")), TRACE, False),
    "5000 alternating F G": ("F G " * 2500 + "b", lambda f: _depth(f) == 5001, TRACE, True),
    # 3000 diamonds, then the innermost step <a> (RProp, PAtom) is two levels deeper
    "3000 nested diamonds": ("<a>" * 3000 + "tt", lambda f: _depth(f) == 3002, TRACE, False),
    "2000 nested tests": (
        "<(" * 2000 + "a" + ")?>tt" * 2000,
        lambda f: _depth(f) == 4001,
        TRACE,
        True,
    ),
    "3000 nested stars": (
        "<" + "(" * 3000 + "a" + ")*" * 3000 + ">tt",
        lambda f: isinstance(f, F.Diamond),
        TRACE,
        True,
    ),
}


@pytest.fixture(scope="module")
def parsed() -> dict[str, F.Formula]:
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(min(old, len(inspect.stack(0)) + HEADROOM))
    try:
        return {name: parse(text) for name, (text, *_rest) in CASES.items()}
    finally:
        sys.setrecursionlimit(old)


@pytest.mark.parametrize("name", CASES)
def test_parse(name: str, parsed: dict[str, F.Formula]) -> None:
    text, shape, _, _ = CASES[name]
    f = parse(text)
    assert f is parsed[name]
    assert shape(f)


@pytest.mark.parametrize("name", CASES)
def test_print_round_trip(name: str, parsed: dict[str, F.Formula]) -> None:
    f = parsed[name]
    assert parse(to_str(f)) is f
    assert repr(f).startswith(type(f).__name__)


@pytest.mark.parametrize("name", CASES)
def test_transform_and_evaluate(name: str, parsed: dict[str, F.Formula]) -> None:
    _, _, trace, expected = CASES[name]
    f = parsed[name]
    nnf, core = to_nnf(f), to_ldlf(f)
    core_nnf = to_nnf(core)
    assert evaluate(f, trace) is expected
    assert evaluate(nnf, trace) is expected
    assert evaluate(core_nnf, trace) is expected
    assert to_nnf(nnf) is nnf and to_ldlf(core) is core


def test_deep_negated_formulas_in_nnf() -> None:
    f = M.not_(parse("X " * 10000 + "a"))
    g = to_nnf(f)
    assert _depth(g) == 10002  # 10000 WX, then !a
    assert holds_at(g, TRACE) == [not v for v in holds_at(f.arg, TRACE)]


def test_deep_formula_on_a_long_trace() -> None:
    f = parse("X " * 2000 + "a")
    trace = [{"a"}] * 2001
    assert evaluate(f, trace) is True
    assert evaluate(f, trace[:-1]) is False


def test_deep_pickle() -> None:
    f = parse("X " * 10000 + "a")
    assert pickle.loads(pickle.dumps(f)) is f
