"""One definition of a line (ldlf/source.py) for the reader, the spec loader and the excerpts,
and located decoding errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from ldlf import ParseError, parse
from ldlf.cli import main
from ldlf.errors import SpecError
from ldlf.source import decode_source, source_lines
from ldlf.spec import load_spec, scan_spec

ODD = ["\x0c", "\x0b", "\r", "\u2028", "\u2029", "\x1c", "\x85"]


@pytest.mark.parametrize("ch", ODD)
def test_only_newline_ends_a_line(ch: str) -> None:
    assert source_lines(f"a{ch}b\nc") == [f"a{ch}b", "c"]


def test_crlf_and_final_newline() -> None:
    assert source_lines("a\r\nb\r\n") == ["a", "b"]
    assert source_lines("") == [] and source_lines("\n") == [""]


@pytest.mark.parametrize(
    ("text", "line", "column"),
    [
        ("a\x0c&\x0c(", 1, 6),  # form feeds are spaces: the end of input is on line 1
        ("a\r& (", 1, 6),  # so is a lone carriage return
        ("a\u2028& b", 1, 2),  # U+2028 is not white space: the character is reported
        ("a\x0b& b", 1, 2),
        ("a &\n\x0cb &\r\n(c", 3, 3),
    ],
)
def test_parse_positions(text: str, line: int, column: int) -> None:
    with pytest.raises(ParseError) as info:
        parse(text)
    e = info.value
    assert (e.line, e.column) == (line, column)
    assert e.source_line == source_lines(text)[line - 1]
    shown, caret = e.excerpt().split("\n")
    assert shown.isprintable() and len(shown) == 4 + len(e.source_line)
    assert caret == " " * (4 + column - 1) + "^"


def test_check_a_spec_with_a_form_feed(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "ff.ltlf"
    p.write_bytes(b"g: (a\x0c& \n")
    assert main(["check", str(p)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{p}:1:9: expected a formula, found end of input\n")


def test_spec_lines_with_odd_breaks() -> None:
    specs, errors = scan_spec("a: F x\x0c\nb: G\u2028y\nc: (\x0bz\n")
    assert [s.name for s in specs] == ["a"]
    assert [(e.line, e.column) for e in errors] == [(2, 5), (3, 5)]


def test_decode_errors_are_located(tmp_path: Path) -> None:
    p = tmp_path / "bad.ltlf"
    p.write_bytes(b"a: F x\nb: G \xc3\xa9\xff\n")
    with pytest.raises(SpecError) as info:
        load_spec(p)
    e = info.value
    assert (e.filename, e.line, e.column) == (str(p), 2, 7)
    assert "not UTF-8" in e.message and e.source_line == "b: G \u00e9\ufffd"


def test_byte_order_mark_and_crlf() -> None:
    assert decode_source(b"\xef\xbb\xbfa\r\n", None) == "a\r\n"


@pytest.mark.parametrize("reward", ["\uff11", "\u0661", "1\u0660", "\U0001d7d9"])
def test_rewards_are_ascii_numbers(reward: str) -> None:
    _, errors = scan_spec(f"g: F a @ {reward}\n")
    assert len(errors) == 1 and "expected a reward" in errors[0].message
