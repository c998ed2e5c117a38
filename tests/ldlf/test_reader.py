"""The parser: the examples of docs/design.md, precedence and associativity, and located errors."""

from __future__ import annotations

import pytest

from ldlf import LdlfError, ParseError, parse
from ldlf import formula as F
from ldlf.formula import FACTORY
from ldlf.reader import parse_entry

DESIGN_EXAMPLES = [
    "F(a & X F b)",
    "G(req -> F grant)",
    "a U (b R !c)",
    "<(a + b)*; c>tt",
    "[true*](<red>tt -> <true*; green>tt)",
    "<(a & !b)?; true>end",
    "X[!] a",
    '"red cell" U done',
]

a, b, c = FACTORY.atom("a"), FACTORY.atom("b"), FACTORY.atom("c")
pa, pb, pc = FACTORY.patom("a"), FACTORY.patom("b"), FACTORY.patom("c")


@pytest.mark.parametrize("text", DESIGN_EXAMPLES)
def test_design_examples_parse(text: str) -> None:
    assert isinstance(parse(text), F.Formula)


def test_design_examples_build_the_expected_nodes() -> None:
    m = FACTORY
    true_step = m.rprop(m.ptrue())
    assert parse("F(a & X F b)") is m.eventually(m.and_(a, m.next(m.eventually(b))))
    assert parse("G(req -> F grant)") is m.always(
        m.implies(m.atom("req"), m.eventually(m.atom("grant")))
    )
    assert parse("a U (b R !c)") is m.until(a, m.release(b, m.not_(c)))
    assert parse("<(a + b)*; c>tt") is m.diamond(
        m.rseq(m.rstar(m.runion(m.rprop(pa), m.rprop(pb))), m.rprop(pc)), m.tt()
    )
    assert parse("[true*](<red>tt -> <true*; green>tt)") is m.box(
        m.rstar(true_step),
        m.implies(
            m.diamond(m.rprop(m.patom("red")), m.tt()),
            m.diamond(m.rseq(m.rstar(true_step), m.rprop(m.patom("green"))), m.tt()),
        ),
    )
    assert parse("<(a & !b)?; true>end") is m.diamond(
        m.rseq(m.rtest(m.and_(a, m.not_(b))), true_step), m.end()
    )
    assert parse("X[!] a") is m.next(a)
    assert parse('"red cell" U done') is m.until(m.atom("red cell"), m.atom("done"))


# (text, the same with explicit parentheses)
PRECEDENCE = [
    ("!a U b", "(!a) U b"),
    ("a U b & c", "(a U b) & c"),
    ("a & b U c", "a & (b U c)"),
    ("a & b | c", "(a & b) | c"),
    ("a | b & c", "a | (b & c)"),
    ("a -> b -> c", "a -> (b -> c)"),
    ("a <-> b -> c", "a <-> (b -> c)"),
    ("a | b -> c", "(a | b) -> c"),
    ("a -> b | c", "a -> (b | c)"),
    ("a <-> b <-> c", "(a <-> b) <-> c"),
    ("a U b U c", "a U (b U c)"),
    ("a U b R c", "a U (b R c)"),
    ("a W b M c", "a W (b M c)"),
    ("X a U b", "(X a) U b"),
    ("WX a R b", "(WX a) R b"),
    ("F a & G b", "(F a) & (G b)"),
    ("F G a", "F (G a)"),
    ("G !a", "G (!a)"),
    ("!G a", "!(G a)"),
    ("!a & b", "(!a) & b"),
    ("X a -> b", "(X a) -> b"),
    ("<a>b U c", "(<a>b) U c"),
    ("[a]b & c", "([a]b) & c"),
    ("<a>tt & b", "(<a>tt) & b"),
    ("<a; b + c>tt", "<(a; b) + c>tt"),
    ("<a + b; c>tt", "<a + (b; c)>tt"),
    ("<a; b*>tt", "<a; (b*)>tt"),
    ("<a*; b?>tt", "<(a*); (b?)>tt"),
    ("<a & b; c>tt", "<(a & b); c>tt"),
    ("<a?*>tt", "<(a?)*>tt"),
    ("G(a)", "G a"),
    ("G!a", "G !a"),
]

# spelling variants: the same node
SYNONYMS = [
    ("~a", "!a"),
    ("a && b", "a & b"),
    ("a || b", "a | b"),
    ("a => b", "a -> b"),
    ("a <=> b", "a <-> b"),
    ("X[!] a", "X a"),
    ("GF a", "G F a"),
    ("FG a", "F G a"),
    ("XX a", "X X a"),
    ("a # comment\n & b", "a & b"),
    ("  a\t&\n\nb  ", "a & b"),
    ("b & a", "a & b"),
    ("a | a", "a"),
    ("!!a", "a"),
]


@pytest.mark.parametrize(("text", "explicit"), PRECEDENCE + SYNONYMS)
def test_precedence_and_synonyms(text: str, explicit: str) -> None:
    assert parse(text) is parse(explicit)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("trueish", FACTORY.atom("trueish")),
        ("ends", FACTORY.atom("ends")),
        ("last_one", FACTORY.atom("last_one")),
        ("_x9", FACTORY.atom("_x9")),
        ('"true"', FACTORY.atom("true")),
        ('"a\\"b"', FACTORY.atom('a"b')),
        ('"X"', FACTORY.atom("X")),
        ("true", FACTORY.prop_true()),
        ("false", FACTORY.prop_false()),
        ("tt", FACTORY.tt()),
        ("ff", FACTORY.ff()),
        ("last", FACTORY.last()),
        ("end", FACTORY.end()),
    ],
)
def test_atoms_and_constants(text: str, expected: F.Formula) -> None:
    assert parse(text) is expected


def test_level_of_regex_steps() -> None:
    # a propositional formula inside <> is one step; a temporal one must be a test
    f = parse("<a & !b>tt")
    assert isinstance(f, F.Diamond) and f.regex is FACTORY.rprop(FACTORY.pand(pa, FACTORY.pnot(pb)))
    g = parse("<(F a)?>tt")
    assert isinstance(g, F.Diamond) and g.regex is FACTORY.rtest(FACTORY.eventually(a))


# (text, line, column, a fragment of the message): every message says what was expected
MALFORMED = [
    ("", 1, 1, "expected a formula, found end of input"),
    ("a &", 1, 4, "expected a formula, found end of input"),
    ("(a", 1, 3, "expected ')'"),
    ("a)", 1, 2, "found ')'"),
    ("F", 1, 2, "expected a formula"),
    ("a U", 1, 4, "expected a formula"),
    ("F a U", 1, 6, "expected a formula"),
    ("<a>", 1, 4, "expected a formula"),
    ("<a", 1, 3, "'>'"),
    ("[a]", 1, 4, "expected a formula"),
    ("a b", 1, 3, "found an atom 'b'"),
    ("X a b", 1, 5, "found an atom 'b'"),
    ("a -> -> b", 1, 6, "expected a formula, found '->'"),
    ("<>tt", 1, 2, "expected a formula, found '>'"),
    ("a & & b", 1, 5, "expected a formula, found '&'"),
    ("a U U b", 1, 5, "expected a formula, found a binary temporal operator"),
    ("Foo", 1, 1, "capital letters standing alone"),
    ("Xa", 1, 1, "capital letters standing alone"),
    ("a $ b", 1, 3, "found character '$'"),
    ('""', 1, 1, "expected a non-empty quoted atom name"),
    ("1", 1, 1, "found a number"),
    ("<F a>tt", 1, 2, "expected a propositional formula as a regex step"),
    ("<a; (F b)>tt", 1, 5, "expected a propositional formula as a regex step"),
    ("<a>(b; c)", 1, 4, "expected a formula, found a regular expression"),
    ("<a>tt & (b; c)", 1, 9, "expected a formula, found a regular expression"),
    ("<a*;>tt", 1, 5, "expected a formula, found '>'"),
    ("[a+]tt", 1, 4, "expected a formula, found ']'"),
    ("X[!]", 1, 5, "expected a formula"),
    ("F(a & X F b))", 1, 13, "found ')'"),
    ("\t\tb c", 1, 5, "found an atom 'c'"),
    # multi-line inputs: the line and column of the offending token
    ("a\n\nb", 3, 1, "found an atom 'b'"),
    ("a &\n(b |\n c", 3, 3, "expected ')'"),
    ("G(a ->\n  F)", 2, 4, "expected a formula, found ')'"),
    ("x &\n  y &\n    G(z -> )", 3, 12, "expected a formula, found ')'"),
    ("a & b\n# comment\n  | | c", 3, 5, "expected a formula, found '|'"),
    ("a U\n\n  )", 3, 3, "expected a formula, found ')'"),
    ("<(a + b)*; c>tt\n & [true*](<red>tt -> <true*; green)tt)", 2, 36, "expected '>', found ')'"),
]


@pytest.mark.parametrize(("text", "line", "column", "fragment"), MALFORMED)
def test_malformed_input(text: str, line: int, column: int, fragment: str) -> None:
    with pytest.raises(ParseError) as info:
        parse(text)
    err = info.value
    assert (err.line, err.column) == (line, column), err.located()
    assert err.message.startswith("expected"), err.message
    assert fragment in err.message
    lines = text.split("\n")
    if line <= len(lines) and text:
        assert err.source_line == lines[line - 1]
    assert isinstance(err, ValueError) and isinstance(err, LdlfError)


@pytest.mark.parametrize("text", ["a*", "(a + b)", "a?", "tt?", "(a; b)"])
def test_regex_at_top_level_is_an_error(text: str) -> None:
    with pytest.raises(ParseError, match="expected a formula"):
        parse(text)


def test_error_rendering_and_filename() -> None:
    with pytest.raises(ParseError) as info:
        parse("G(a ->\n  F)", filename="goals.ltlf")
    err = info.value
    assert err.filename == "goals.ltlf"
    assert err.located() == "goals.ltlf:2:4: expected a formula, found ')'"
    assert str(err).splitlines() == [
        "goals.ltlf:2:4: expected a formula, found ')'",
        "      F)",
        "       ^",
    ]
    with pytest.raises(ParseError) as info:
        parse("a &")
    assert info.value.located().startswith("<string>:1:4: ")


def test_non_text_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="expected formula text"):
        parse(b"a")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("text", "name", "formula", "reward"),
    [
        (
            "rgb:   F(red & F(green & F blue))      @ 1.0",
            "rgb",
            "F(red & F(green & F blue))",
            "1.0",
        ),
        ("safe:  G !lava @ -1.0", "safe", "G !lava", "-1.0"),
        ("G !lava", None, "G !lava", None),
        ("x-1: a @ +2e-3 # comment", "x-1", "a", "+2e-3"),
    ],
)
def test_parse_entry(text: str, name: str | None, formula: str, reward: str | None) -> None:
    entry = parse_entry(text)
    assert (entry.name, entry.formula, entry.reward) == (name, parse(formula), reward)
