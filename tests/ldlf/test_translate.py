"""to_ldlf: core LDLf out, the same meaning in (checked against the LTLf definitions)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from strategies import all_traces, formulas, traces

from ldlf import evaluate, parse, to_ldlf, to_nnf, to_str
from ldlf import formula as F
from ldlf.semantics import holds_at
from ldlf.traversal import subnodes

AB = ("a", "b")
PROPERTY = settings(max_examples=100)
# what core LDLf may contain at the logical level (letters and regexes are free)
CORE = (F.TT, F.FF, F.Not, F.And, F.Or, F.Diamond, F.Box)

DESIGN_EXAMPLES = [
    "F(a & X F b)",
    "G(a -> F b)",
    "a U (b R !a)",
    "<(a + b)*; a>tt",
    "[true*](<a>tt -> <true*; b>tt)",
    "<(a & !b)?; true>end",
    "X[!] a",
    "a W b",
    "a M b",
    "WX last",
    "G F a -> F G b",
    "(a <-> X b) U end",
]


def _is_core(f: F.Formula) -> bool:
    return all(isinstance(n, CORE) for n in subnodes(f) if isinstance(n, F.Formula))


@pytest.mark.parametrize("kind", ["ltlf", "mixed"])
def test_translation_preserves_meaning(kind: str) -> None:
    @PROPERTY
    @given(formulas(kind, AB, max_leaves=6), traces(AB))
    def check(f: F.Formula, t: list[frozenset[str]]) -> None:
        g = to_ldlf(f)
        assert holds_at(g, t) == holds_at(f, t), (to_str(f), to_str(g), t)

    check()


@PROPERTY
@given(formulas("mixed", AB, max_leaves=6), traces(AB))
def test_nnf_and_translation_agree(f: F.Formula, t: list[frozenset[str]]) -> None:
    # the property of the brief: evaluate(to_nnf(f)) == evaluate(f) == evaluate(to_ldlf(f))
    assert evaluate(to_nnf(f), t) == evaluate(f, t) == evaluate(to_ldlf(f), t)
    assert evaluate(to_nnf(to_ldlf(f)), t) == evaluate(f, t)


@PROPERTY
@given(formulas("mixed", AB, max_leaves=8))
def test_translation_is_core_and_idempotent(f: F.Formula) -> None:
    g = to_ldlf(f)
    assert _is_core(g), to_str(g)
    assert to_ldlf(g) is g
    assert _is_core(to_nnf(g))


@pytest.mark.parametrize("text", DESIGN_EXAMPLES)
def test_design_examples_on_every_short_trace(text: str) -> None:
    f = parse(text)
    g = to_ldlf(f)
    for t in all_traces(AB, 4):
        assert evaluate(g, t) == evaluate(f, t), (text, t)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("a", "<a>tt"),
        ("true", "<true>tt"),
        ("false", "ff"),
        ("end", "[true]ff"),
        ("last", "<true>[true]ff"),
        ("X a", "<true>(<a>tt & <true>tt)"),
        ("WX a", "[true](<a>tt | [true]ff)"),
        ("F a", "<true*>(<a>tt & <true>tt)"),
        ("G a", "[true*](<a>tt | [true]ff)"),
        ("a U b", "<((<a>tt)?; true)*>(<b>tt & <true>tt)"),
        ("<a; b>tt", "<a; b>tt"),
    ],
)
def test_translation_examples(text: str, expected: str) -> None:
    assert to_ldlf(parse(text)) is parse(expected)
