"""Fuzz targets for the readers of untrusted text: ``parse``, ``scan_spec``, map parsing, and the
automaton readers ``DFA.from_mona``, ``DFA.from_json`` and ``read_rm``.

Each target feeds a bounded number of inputs (``FUZZ_EXAMPLES``, derandomized under the
``ci`` profile of ``tests/conftest.py``) built from the corpus in ``tests/fuzz_corpus/`` --
seed inputs per reader, among them the odd characters that broke positions before (NUL,
BOM, CR, form feed, vertical tab, U+2028, emoji) -- by splicing corpus texts and inserting,
deleting and replacing characters.  The properties are those of the brief: a reader either
returns a valid result or raises its located error (line and column inside the text, a
printable excerpt with the caret under the column), never anything else, and a parsed
formula prints back to itself; an automaton reader returns a DFA (or reward machine) or
raises its :class:`~ldlf.errors.AutomatonError` naming the file.
``FUZZ_EXAMPLES=20000 python -m pytest tests/test_fuzz.py`` runs a longer campaign;
a failing input is worth adding to the corpus.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ldlf import ParseError, parse, to_str
from ldlf.automata import DFA
from ldlf.automata.reward_machine import RewardMachine, read_rm
from ldlf.errors import AutomatonError, SourceError
from ldlf.formula import Formula
from ldlf.rl.envs.maps import MapError, SapientinoMap, parse_map
from ldlf.source import decode_source, source_lines
from ldlf.spec import scan_spec

CORPUS = Path(__file__).resolve().parent / "fuzz_corpus"
EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "300"))
FUZZ = settings(max_examples=EXAMPLES)

#: characters the mutations insert: the syntax, white space and line breaks of every kind,
#: and characters that have broken readers elsewhere
ODD = "\x00\ufeff\r\n\x0c\x0b\t \u2028\u2029\x85\x1c\U0001f600é１"
SYNTAX = 'aXFGUWRM!~&|-><=()[]*?+;@:#"\\.0123456789e_ tfrueS.#=-'


def _corpus(kind: str) -> list[str]:
    files = sorted((CORPUS / kind).glob("*.txt"))
    assert files, f"empty fuzz corpus {CORPUS / kind}"
    return [p.read_bytes().decode("utf-8") for p in files]


FORMULAS, SPECS, MAPS = _corpus("formulas"), _corpus("specs"), _corpus("maps")
MONA, JSON, RM = _corpus("mona"), _corpus("json"), _corpus("rm")
#: automaton text is mostly numbers and brackets; these edits break it where readers looked
AUTOMATON_SYNTAX = "0123456789-  \n:[]{},\"'()!&|X٣²_eE.9"
_MAPS_DIR = Path(__file__).resolve().parents[1] / "examples" / "maps"
_EXTRA_MAPS = [p.read_text(encoding="utf-8") for p in sorted(_MAPS_DIR.glob("*.txt"))]


@st.composite
def mutated(draw: st.DrawFn, seeds: list[str], alphabet: str = ODD + SYNTAX) -> str:
    """A corpus text, possibly spliced with another, then a few edits."""
    text = draw(st.sampled_from(seeds))
    if draw(st.booleans()):
        other = draw(st.sampled_from(seeds))
        cut, at = draw(st.integers(0, len(text))), draw(st.integers(0, len(other)))
        text = text[:cut] + other[at:]
    chars = st.sampled_from(alphabet)
    for _ in range(draw(st.integers(0, 6))):
        i = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(("insert", "delete", "replace")))
        if op == "insert":
            text = text[:i] + draw(st.text(chars, min_size=1, max_size=4)) + text[i:]
        elif op == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 5)) :]
        else:
            text = text[:i] + draw(chars) + text[i + 1 :]
    return text


def _check_located(e: SourceError, text: str) -> None:
    lines = source_lines(text.removeprefix("\ufeff")) or [""]
    assert 1 <= e.line <= len(lines) + 1, (e.line, len(lines))
    assert e.column >= 1
    if e.line <= len(lines):
        assert e.column <= len(lines[e.line - 1]) + 1, (e.column, lines[e.line - 1])
    rendered = str(e)
    assert rendered.split("\n")[0].startswith(f"{e.filename or '<string>'}:{e.line}:{e.column}:")
    excerpt = e.excerpt()
    if excerpt:
        shown, caret = excerpt.split("\n")
        assert shown.isprintable() and caret.endswith("^")


def check_parse(text: str) -> None:
    """``parse`` returns a formula that prints back to itself, or a located ParseError."""
    try:
        f = parse(text)
    except ParseError as e:
        _check_located(e, text)
        return
    assert isinstance(f, Formula)
    printed = to_str(f)
    assert parse(printed) is f, printed
    assert printed.isprintable()  # never a raw control character (DOT files, messages)


def check_spec(text: str) -> None:
    """``scan_spec`` never raises: goals of the valid lines, located errors for the others."""
    specs, errors = scan_spec(text, filename="fuzz.ltlf")
    for e in errors:
        assert isinstance(e, SourceError) and e.filename == "fuzz.ltlf"
        _check_located(e, text)
    assert len({s.name for s in specs}) == len(specs)
    assert all(s.reward == s.reward and abs(s.reward) != float("inf") for s in specs)


def check_map(text: str) -> None:
    """``parse_map`` returns a map or raises a located MapError."""
    try:
        m = parse_map(text, filename="fuzz.txt")
    except MapError as e:
        _check_located(e, text)
        return
    assert isinstance(m, SapientinoMap) and m.width >= 1 and m.height >= 1


@pytest.mark.parametrize("text", FORMULAS)
def test_formula_corpus(text: str) -> None:
    check_parse(text)


@pytest.mark.parametrize("text", SPECS)
def test_spec_corpus(text: str) -> None:
    check_spec(text)


@pytest.mark.parametrize("text", MAPS + _EXTRA_MAPS)
def test_map_corpus(text: str) -> None:
    check_map(text)


@FUZZ
@given(mutated(FORMULAS))
def test_fuzz_parse(text: str) -> None:
    check_parse(text)


@FUZZ
@given(mutated(SPECS + FORMULAS))
def test_fuzz_scan_spec(text: str) -> None:
    check_spec(text)


@FUZZ
@given(mutated(MAPS + _EXTRA_MAPS))
def test_fuzz_parse_map(text: str) -> None:
    check_map(text)


@FUZZ
@given(st.binary(max_size=64), st.sampled_from(SPECS + MAPS))
def test_fuzz_decoding(junk: bytes, seed: str) -> None:
    data = seed.encode() + junk
    try:
        text = decode_source(data, "fuzz.bin")
    except SourceError as e:
        assert "not UTF-8" in e.message and e.filename == "fuzz.bin"
        _check_located(e, data.decode("utf-8", errors="replace"))
        return
    assert text == data.decode("utf-8-sig")


def check_automaton(read: object, text: str) -> None:
    """An automaton reader returns its result or raises an AutomatonError naming the file."""
    assert callable(read)
    try:
        result = read(text, filename="fuzz.txt", max_states=1000)
    except AutomatonError as e:
        assert "fuzz.txt" in str(e), str(e)
        return
    assert isinstance(result, DFA | RewardMachine)
    if isinstance(result, DFA):
        assert result.num_states >= 1 and DFA.from_json(result.to_json()) == result


READERS = {"mona": (DFA.from_mona, MONA), "json": (DFA.from_json, JSON), "rm": (read_rm, RM)}


@pytest.mark.parametrize("kind", sorted(READERS))
def test_automaton_corpus(kind: str) -> None:
    read, corpus = READERS[kind]
    for text in corpus:
        check_automaton(read, text)


@FUZZ
@given(mutated(MONA, AUTOMATON_SYNTAX + ODD))
def test_fuzz_from_mona(text: str) -> None:
    check_automaton(DFA.from_mona, text)


@FUZZ
@given(mutated(JSON, AUTOMATON_SYNTAX + ODD))
def test_fuzz_from_json(text: str) -> None:
    check_automaton(DFA.from_json, text)


@FUZZ
@given(mutated(RM, AUTOMATON_SYNTAX + ODD))
def test_fuzz_read_rm(text: str) -> None:
    check_automaton(read_rm, text)
