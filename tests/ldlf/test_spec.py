"""Reward-specification files: the format, every error located, and the example files."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

import ldlf
from ldlf import ParseError, SpecError, evaluate, parse
from ldlf.spec import RewardSpec, check_spec, load_spec, parse_spec

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SAPIENTINO = """# Sapientino: visit red, then green, then blue
rgb:   F(red & F(green & F blue))      @ 1.0
safe:  G !lava                         @ -1.0
"""


def test_design_example() -> None:
    specs = parse_spec(SAPIENTINO)
    assert specs == [
        RewardSpec("rgb", parse("F(red & F(green & F blue))"), 1.0, 2),
        RewardSpec("safe", parse("G !lava"), -1.0, 3),
    ]


def test_defaults_comments_and_blank_lines() -> None:
    text = "\n# only a comment\n   \nF a\nnamed: G b   # trailing comment @ 5\nX c @ 2\n"
    specs = parse_spec(text)
    assert [(s.name, s.formula, s.reward, s.line) for s in specs] == [
        ("line4", parse("F a"), 1.0, 4),
        ("named", parse("G b"), 1.0, 5),
        ("line6", parse("X c"), 2.0, 6),
    ]
    assert parse_spec("") == [] and parse_spec("# nothing\n\n") == []


@pytest.mark.parametrize(
    ("reward", "value"),
    [
        ("1", 1.0),
        ("-1.0", -1.0),
        ("+2.5", 2.5),
        (".5", 0.5),
        ("3.", 3.0),
        ("1e3", 1000.0),
        ("-2E-2", -0.02),
        ("0", 0.0),
    ],
)
def test_reward_numbers(reward: str, value: float) -> None:
    (spec,) = parse_spec(f"g: F a @ {reward}")
    assert spec.reward == value and isinstance(spec.reward, float)


def test_quoted_names_may_contain_at_and_hash() -> None:
    (spec,) = parse_spec('g: F "a@b#c" @ 3')
    assert spec.formula is parse('F "a@b#c"') and spec.reward == 3.0


def test_crlf_and_byte_order_mark(tmp_path: Path) -> None:
    p = tmp_path / "goals.ltlf"
    p.write_bytes("\ufeffa: F x @ 2\r\nb: G y\r\n".encode())
    assert [(s.name, s.reward, s.line) for s in load_spec(p)] == [("a", 2.0, 1), ("b", 1.0, 2)]


@pytest.mark.parametrize(
    ("line", "column", "found"),
    [
        ("g: F a @ nan", 10, "'nan'"),
        ("g: F a @ inf", 10, "'inf'"),
        ("g: F a @ -inf", 10, "'-inf'"),
        ("g: F a @ abc", 10, "'abc'"),
        ("g: F a @   1_000", 12, "'1_000'"),
        ("g: F a @ 0x10", 10, "'0x10'"),
        ("g: F a @ --1", 10, "'--1'"),
        ("g: F a @ 1 @ 2", 10, "'1 @ 2'"),
        ("g: F a @ 1e999", 10, "'1e999'"),
        ("g: F a @", 9, "the end of the line"),
        ("g: F a @   # no reward", 9, "the end of the line"),
    ],
)
def test_bad_rewards(line: str, column: int, found: str) -> None:
    text = f"ok: tt\n\n{line}\n"
    (err,) = check_spec(text, "r.ltlf")
    assert isinstance(err, SpecError)
    assert (err.filename, err.line, err.column) == ("r.ltlf", 3, column)
    assert err.message.startswith("expected a") and found in err.message
    assert err.source_line == line
    with pytest.raises(SpecError) as info:
        parse_spec(text)
    assert (info.value.line, info.value.column) == (3, column)


def test_duplicate_names() -> None:
    text = "a: F x\nb: G y\n  a: X z @ 2\nline5: tt\ntt\n"
    errors = check_spec(text, "d.ltlf")
    assert [(type(e), e.line, e.column) for e in errors] == [(SpecError, 3, 3), (SpecError, 5, 1)]
    assert "'a'" in errors[0].message and "line 1" in errors[0].message
    assert "'line5'" in errors[1].message and "line 4" in errors[1].message
    assert errors[0].located().startswith("d.ltlf:3:3: expected a unique name")


def test_bad_formula_on_line_3() -> None:
    text = "# goals\nok: F a @ 1\nbad: G(a -> ) @ 2\n"
    with pytest.raises(ParseError) as info:
        parse_spec(text, filename="g.ltlf")
    err = info.value
    assert (err.filename, err.line, err.column) == ("g.ltlf", 3, 13)
    assert err.message == "expected a formula, found ')'"
    assert err.source_line == "bad: G(a -> ) @ 2"
    assert err.located() == "g.ltlf:3:13: expected a formula, found ')'"


def test_unfinished_formula_before_the_reward_points_at_the_at_sign() -> None:
    (err,) = check_spec("g: F (a & @ 2")
    assert (err.line, err.column, err.message) == (1, 11, "expected a formula, found '@'")


def test_all_errors_are_collected_in_file_order() -> None:
    text = "\n".join(
        [
            "a: F x @ 1",  # 1 ok
            "b: G (y @ 2",  # 2 parse error at the '@'
            "c: X z @ nope",  # 3 bad reward
            "a: tt",  # 4 duplicate of line 1
            "d: F @ x",  # 5 parse error and bad reward
            "e: <F a>tt",  # 6 level error
        ]
    )
    errors = check_spec(text, "all.ltlf")
    assert [(type(e).__name__, e.line, e.column) for e in errors] == [
        ("ParseError", 2, 9),
        ("SpecError", 3, 10),
        ("SpecError", 4, 1),
        ("ParseError", 5, 6),
        ("SpecError", 5, 8),
        ("ParseError", 6, 5),
    ]
    with pytest.raises(ParseError) as info:
        parse_spec(text)
    assert info.value.line == 2


def test_load_spec_raises_the_first_error(tmp_path: Path) -> None:
    p = tmp_path / "bad.ltlf"
    p.write_text("ok: F a\nx: F a @ nan\ny: G(\n")
    with pytest.raises(SpecError) as info:
        load_spec(p)
    assert (
        info.value.located() == f"{p}:2:10: expected a reward (a number such as 1.0 or "
        "-0.5), found 'nan'"
    )


def test_unreadable_files(tmp_path: Path) -> None:
    missing = tmp_path / "missing.ltlf"
    with pytest.raises(SpecError, match="missing.ltlf") as info:
        load_spec(missing)
    assert "cannot read" in str(info.value)
    with pytest.raises(SpecError, match="cannot read"):
        load_spec(tmp_path)  # a directory
    binary = tmp_path / "binary.ltlf"
    binary.write_bytes(b"a: F x\n\xff\xfe\x00")
    with pytest.raises(SpecError, match="not UTF-8"):
        load_spec(binary)


def test_reward_spec_is_a_validated_frozen_dataclass() -> None:
    s = RewardSpec("g", parse("F a"), 2, 7)
    assert s.reward == 2.0 and isinstance(s.reward, float) and s.line == 7
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.reward = 3.0  # type: ignore[misc]
    with pytest.raises(TypeError, match="expected formula as an ldlf Formula"):
        RewardSpec("g", "F a", 1.0)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="expected a non-empty name"):
        RewardSpec("", parse("F a"), 1.0)
    with pytest.raises(ValueError, match="expected a finite reward"):
        RewardSpec("g", parse("F a"), math.nan)
    with pytest.raises(TypeError, match="expected reward as a number"):
        RewardSpec("g", parse("F a"), "1")  # type: ignore[arg-type]
    assert RewardSpec("g", parse("F a")).reward == 1.0


def test_public_api() -> None:
    assert ldlf.load_spec is load_spec and ldlf.RewardSpec is RewardSpec


# --- the example files ------------------------------------------------------------------------
EXAMPLE_FILES = sorted(EXAMPLES.glob("*.ltlf"))


def test_there_are_example_files() -> None:
    names = {p.name for p in EXAMPLE_FILES}
    assert {"sapientino.ltlf", "patterns.ltlf"} <= names


@pytest.mark.parametrize("path", EXAMPLE_FILES, ids=lambda p: p.name)
def test_example_files_are_valid(path: Path) -> None:
    assert check_spec(path.read_text(), str(path)) == []
    assert load_spec(path)


def test_sapientino_example_is_the_design_one() -> None:
    assert load_spec(EXAMPLES / "sapientino.ltlf") == parse_spec(SAPIENTINO)


# the patterns mean what their names say
PATTERN_CASES = [
    ("existence", [set(), {"goal"}], True),
    ("existence", [set()], False),
    ("absence", [], True),
    ("absence", [set(), {"lava"}], False),
    ("at_most_once", [{"goal"}, set(), {"goal"}], False),
    ("at_most_once", [{"goal"}], True),
    ("ends_in_goal", [{"goal"}, set()], False),
    ("ends_in_goal", [set(), {"goal"}], True),
    ("response", [{"req"}, {"grant"}, {"req"}], False),
    ("response", [{"req", "grant"}], True),
    ("precedence", [{"grant"}, {"req"}], False),
    ("precedence", [{"req"}, {"grant"}], True),
    ("precedence", [set(), set()], True),
    ("chain_response", [{"req"}, {"grant"}, {"ack"}], False),
    ("chain_response", [{"req"}, {"ack"}, {"grant"}], True),
    ("bounded_response", [{"req"}, set(), {"grant"}], True),
    ("bounded_response", [{"req"}, set(), set(), {"grant"}], False),
    ("sequence", [{"red"}, {"blue"}, {"green"}, {"blue"}], True),
    ("sequence", [{"green"}, {"red"}, {"blue"}], False),
    ("even_length", [set(), set()], True),
    ("even_length", [set()] * 3, False),
    ("even_length", [], True),
    ("even_positions", [{"beacon"}, set(), {"beacon"}], True),
    ("even_positions", [{"beacon"}, set(), set()], False),
    ("red_then_green", [{"red"}, {"green"}, {"red"}], False),
]


@pytest.mark.parametrize(("name", "trace", "expected"), PATTERN_CASES)
def test_patterns_mean_their_names(name: str, trace: list[set[str]], expected: bool) -> None:
    specs = {s.name: s for s in load_spec(EXAMPLES / "patterns.ltlf")}
    assert evaluate(specs[name].formula, trace) is expected


@pytest.mark.parametrize(
    ("line", "name", "formula"),
    [
        ("end: F goal", "end", "F goal"),
        ("last : G a", "last", "G a"),
        ("tt: X a", "tt", "X a"),
        ("F: G a", "F", "G a"),
        ("  Goal-2:a", "Goal-2", "a"),
        ("X:X x", "X", "X x"),
    ],
)
def test_any_identifier_names_a_goal(line: str, name: str, formula: str) -> None:
    (spec,) = parse_spec(line)
    assert (spec.name, spec.formula) == (name, parse(formula))


@pytest.mark.parametrize(
    ("line", "column"),
    [
        ("a : b : c", 7),
        ("a::b", 3),
        (":a", 1),
        ("x:", 3),
        ("<a>tt: x", 6),
    ],
)
def test_malformed_names(line: str, column: int) -> None:
    (err,) = check_spec(line)
    assert isinstance(err, ParseError) and (err.line, err.column) == (1, column)
    assert err.message.startswith("expected a formula") or "found character ':'" in err.message
