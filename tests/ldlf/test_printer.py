"""The printer: ``parse(to_str(f)) is f`` for every formula, with minimal parentheses."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from strategies import KINDS, formulas

from ldlf import ParseError, parse, to_str
from ldlf import formula as F
from ldlf.formula import FACTORY
from ldlf.printer import atom_text, short_text

ROUND_TRIP = settings(max_examples=100)
ODD_NAMES = ("red cell", "true", "X", 'q"uote', "back\\slash", "U", "a")


@pytest.mark.parametrize("kind", KINDS)
def test_round_trip(kind: str) -> None:
    @ROUND_TRIP
    @given(formulas(kind, ("a", "b", "c"), max_leaves=10))
    def check(f: F.Formula) -> None:
        text = to_str(f)
        assert parse(text) is f, text
        assert str(f) == text

    check()


@ROUND_TRIP
@given(formulas("mixed", ODD_NAMES, max_leaves=6))
def test_round_trip_with_names_that_need_quotes(f: F.Formula) -> None:
    assert parse(to_str(f)) is f, to_str(f)


@pytest.mark.parametrize(
    ("text", "printed"),
    [
        ("F(a & X F b)", "F (a & X F b)"),
        ("G(req -> F grant)", "G (req -> F grant)"),
        ("a U (b R !c)", "a U b R !c"),
        ("(a U b) U c", "(a U b) U c"),
        ("(a -> b) -> c", "(a -> b) -> c"),
        ("a <-> (b <-> c)", "a <-> (b <-> c)"),
        ("!(a & b)", "!(a & b)"),
        ("(!a) U b", "!a U b"),
        ("<(a + b)*; c>tt", "<(a + b)* ; c>tt"),
        ("<(a; b)*>tt", "<(a ; b)*>tt"),
        ("<(a & !b)?; true>end", "<(a & !b)? ; true>end"),
        ("X[!] a", "X a"),
        ('"red cell" U done', '"red cell" U done'),
        ("<(F a)?>tt", "<(F a)?>tt"),
        ("<(!a)*>tt", "<(!a)*>tt"),
        ("[true*](<red>tt -> <true*; green>tt)", "[true*](<red>tt -> <true* ; green>tt)"),
    ],
)
def test_printed_text(text: str, printed: str) -> None:
    assert to_str(parse(text)) == printed
    assert parse(printed) is parse(text)


@pytest.mark.parametrize(
    ("name", "text"),
    [
        ("a", "a"),
        ("red_1", "red_1"),
        ("red cell", '"red cell"'),
        ("true", '"true"'),
        ("Red", '"Red"'),
        ('q"x', '"q\\"x"'),
        ("b\\s", '"b\\\\s"'),
        ("9lives", '"9lives"'),
    ],
)
def test_atom_text(name: str, text: str) -> None:
    assert atom_text(name) == text
    assert parse(text) is FACTORY.atom(name)


def test_repr_names_the_class() -> None:
    assert repr(parse("a U b")) == "Until('a U b')"


@pytest.mark.parametrize("name", ["a\nb", "\n"])
def test_names_with_line_breaks_round_trip_or_are_refused(name: str) -> None:
    try:
        f = FACTORY.atom(name)
    except ValueError:
        return  # refusing such names is fine too
    assert parse(to_str(f)) is f


@pytest.mark.parametrize("limit", [1, 2, 5, 8, 17, 18, 19, 100])
def test_limit_cuts_the_text(limit: int) -> None:
    f = parse("G(req -> F grant)")
    full = to_str(f)  # 18 characters
    cut = to_str(f, limit=limit)
    if limit >= len(full):
        assert cut == full
    else:
        assert len(cut) == limit and cut.endswith("…")
        assert full.startswith(cut[:-1])


def test_short_text_of_a_deep_formula_is_short() -> None:
    f = parse("F " * 20000 + "a")
    assert short_text(f, 40) == "F " * 19 + "F…"


def test_control_characters_are_never_printed_raw() -> None:
    # NUL and other control characters have no escape in the syntax: printed readably
    f = FACTORY.atom("a\x00b\x1b")
    assert to_str(f) == '"a\\u{0}b\\u{1b}"'
    assert to_str(f).isprintable()
    assert parse(to_str(f)) is f  # the reader reads \u{hex} back


def test_bad_code_points_are_parse_errors() -> None:
    for text, column in (('"a\\u{zz}"', 3), ('"\\u{110000}"', 2), ('x | "\\u{"', 6)):
        with pytest.raises(ParseError, match="code point") as e:
            parse(text)
        assert e.value.column == column
