"""to_nnf: same meaning as its input at every position, negation only on atoms, idempotent."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from strategies import formulas, traces

from ldlf import evaluate, parse, to_ldlf, to_nnf, to_str
from ldlf import formula as F
from ldlf.formula import FACTORY
from ldlf.semantics import holds_at
from ldlf.traversal import subnodes

AB = ("a", "b")
PROPERTY = settings(max_examples=100)


def _negations_only_on_atoms(f: F.Formula) -> bool:
    return all(isinstance(n.arg, F.Atom) for n in subnodes(f) if isinstance(n, F.Not))


def _no_boolean_sugar(f: F.Formula) -> bool:
    return not any(isinstance(n, F.Implies | F.Equiv) for n in subnodes(f))


@pytest.mark.parametrize("kind", ["ltlf", "ldlf", "mixed", "core"])
def test_nnf_preserves_meaning(kind: str) -> None:
    @PROPERTY
    @given(formulas(kind, AB, max_leaves=6), traces(AB))
    def check(f: F.Formula, t: list[frozenset[str]]) -> None:
        g = to_nnf(f)
        assert holds_at(g, t) == holds_at(f, t), (to_str(f), to_str(g), t)
        assert evaluate(g, t) == evaluate(f, t)

    check()


@PROPERTY
@given(formulas("mixed", AB, max_leaves=8))
def test_nnf_shape(f: F.Formula) -> None:
    g = to_nnf(f)
    assert _negations_only_on_atoms(g), to_str(g)
    assert _no_boolean_sugar(g), to_str(g)
    assert to_nnf(g) is g  # idempotent


@PROPERTY
@given(formulas("mixed", AB, max_leaves=8))
def test_nnf_of_core_ldlf_has_no_negation(f: F.Formula) -> None:
    g = to_nnf(to_ldlf(f))
    assert not any(isinstance(n, F.Not) for n in subnodes(g)), to_str(g)


@PROPERTY
@given(formulas("core", AB, max_leaves=8))
def test_nnf_of_generated_core_has_no_negation(f: F.Formula) -> None:
    assert not any(isinstance(n, F.Not) for n in subnodes(to_nnf(f)))


@PROPERTY
@given(formulas("mixed", AB, max_leaves=6), traces(AB))
def test_nnf_of_negation_is_the_complement(f: F.Formula, t: list[frozenset[str]]) -> None:
    assert evaluate(to_nnf(FACTORY.not_(f)), t) is not evaluate(f, t)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("!(a U b)", "!a R !b"),
        ("!(a R b)", "!a U !b"),
        ("!X a", "WX !a"),
        ("!WX a", "X !a"),
        ("!F a", "G !a"),
        ("!G a", "F !a"),
        ("!(a W b)", "!a M !b"),
        ("!(a M b)", "!a W !b"),
        ("!<a>b", "[a]!b"),
        ("![a*]tt", "ff"),
        ("!(a -> b)", "a & !b"),
        ("!!a", "a"),
        ("!tt", "ff"),
        ("!end", "true"),
        ("!true", "end"),
        ("<(!a)?; b>tt", "<(!a)?; b>tt"),
        ("<(!X a)?>tt", "<(WX !a)?>tt"),
        ("<!a>tt", "<!a>tt"),  # letters keep their Boolean negation
    ],
)
def test_nnf_examples(text: str, expected: str) -> None:
    assert to_nnf(parse(text)) is parse(expected)
