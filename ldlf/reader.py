"""The parser: formula text → interned :class:`~ldlf.formula.Formula`, with located errors.

The Lark grammar (``grammar/ldlf.lark``, shipped inside the wheel) is parsed with LALR(1),
and the tree is built by callbacks run during the parse (no parse tree, no recursive
transformer), so nesting depth costs nothing but memory.  Every Lark exception is translated
into :class:`~ldlf.errors.ParseError` naming the line, the column and what was expected.
"""

from __future__ import annotations

import functools
import importlib.resources
from collections.abc import Sequence
from typing import Any, NamedTuple

import lark
from lark import Lark, Token, Transformer

from ldlf import formula as F
from ldlf.errors import ParseError
from ldlf.formula import FACTORY
from ldlf.source import check_unicode, source_lines
from ldlf.traversal import fold

__all__ = ["parse", "parse_entry", "Entry"]

_TERMINALS = {
    "PREFIX": "a prefix operator (X, WX, F, G, Y, WY, O, H)",
    "BINTEMP": "a binary temporal operator (U, R, W, M, S, T)",
    "CONST": "a constant",
    "ATOM": "an atom",
    "STRING": "a quoted atom",
    "EQUIV": "'<->'",
    "IMPLIES": "'->'",
    "OR": "'|'",
    "AND": "'&'",
    "NOT": "'!'",
    "LANGLE": "'<'",
    "RANGLE": "'>'",
    "LSQB": "'['",
    "RSQB": "']'",
    "LPAR": "'('",
    "RPAR": "')'",
    "STAR": "'*'",
    "QMARK": "'?'",
    "PLUS": "'+'",
    "SEMI": "';'",
    "AT": "'@'",
    "LABEL": "a name followed by ':'",
    "REWARD": "a number",
    "$END": "end of input",
}
#: the tokens that can start a formula, reported together as "a formula"
_FORMULA_START = frozenset({"PREFIX", "CONST", "ATOM", "STRING", "NOT", "LANGLE", "LSQB", "LPAR"})


_ESCAPES = {"n": "\n", "r": "\r", "t": "\t"}
_HEX = frozenset("0123456789abcdefABCDEF")


class _Mark(NamedTuple):
    """Where an operator of one reading (past or future) occurs, for the mixing error."""

    line: int
    column: int
    text: str


class _Val(NamedTuple):
    """A parsed sub-expression, where it starts, and its first past and future operators."""

    node: F.Node
    line: int
    column: int
    past: _Mark | None = None
    future: _Mark | None = None


def _mark(tok: Token) -> _Mark:
    return _Mark(*_position(tok), str(tok))


def _mixed(past: _Mark, future: _Mark) -> ParseError:
    # point at whichever of the two comes later: that is where the text stops being one kind
    at = max(past, future)
    return ParseError(
        f"expected a pure-past or a future formula, found the past operator '{past.text}' "
        f"(at {past.line}:{past.column}) mixed with the future operator '{future.text}' "
        f"(at {future.line}:{future.column}): a formula with a past operator is read at the "
        "current position, one without at position 0, so the two cannot be combined "
        "(write them as separate goals)",
        line=at.line,
        column=at.column,
    )


def _val(
    node: F.Node,
    at: _Val | Token,
    parts: Sequence[Any] = (),
    *,
    past: _Mark | None = None,
    future: _Mark | None = None,
) -> _Val:
    """A value at ``at`` whose operators are its own (``past``/``future``) and its parts'."""
    for v in parts:
        if isinstance(v, _Val):
            past = past or v.past
            future = future or v.future
    if past is not None and future is not None:
        raise _mixed(past, future)
    line, column = _position(at) if isinstance(at, Token) else (at.line, at.column)
    return _Val(node, line, column, past, future)


class Entry(NamedTuple):
    """One parsed line of a spec file (see :mod:`ldlf.spec`)."""

    name: str | None
    formula: F.Formula
    reward: str | None
    reward_column: int


def _is_propositional(f: F.Node) -> bool:
    ok = (F.Atom, F.PropTrue, F.PropFalse, F.Not, F.And, F.Or, F.Implies, F.Equiv)
    return fold(f, lambda n, kids: isinstance(n, ok) and all(kids))


def _to_prop(f: F.Formula) -> F.Prop:
    def conv(n: F.Node, k: Sequence[F.Prop]) -> F.Prop:
        if isinstance(n, F.Atom):
            return FACTORY.patom(n.name)
        if isinstance(n, F.PropTrue):
            return FACTORY.ptrue()
        if isinstance(n, F.PropFalse):
            return FACTORY.pfalse()
        if isinstance(n, F.Not):
            return FACTORY.pnot(k[0])
        if isinstance(n, F.And):
            return FACTORY.pand(*k)
        if isinstance(n, F.Or):
            return FACTORY.por(*k)
        if isinstance(n, F.Implies):
            return FACTORY.por(FACTORY.pnot(k[0]), k[1])
        # Equiv: (a & b) | (!a & !b)
        return FACTORY.por(
            FACTORY.pand(k[0], k[1]), FACTORY.pand(FACTORY.pnot(k[0]), FACTORY.pnot(k[1]))
        )

    return fold(f, conv)


def _position(t: Token) -> tuple[int, int]:
    """Line and column of a token (tokens from the lexer always carry them)."""
    return t.line or 0, t.column or 0


class _Builder(Transformer[Token, _Val]):
    """Lark callbacks, one per grammar rule: build interned nodes while parsing."""

    # -- level checks ----------------------------------------------------------------------
    @staticmethod
    def _error(v: _Val | Token, message: str) -> ParseError:
        # the source line is filled in by the caller, which has the text
        # (tokens from the lexer always carry their position)
        return ParseError(message, line=v.line or 0, column=v.column or 0)

    def _formula(self, v: _Val) -> F.Formula:
        if not isinstance(v.node, F.Formula):  # a regex (letters are built from formulas later)
            raise self._error(
                v,
                "expected a formula, found a regular expression (a regex "
                "stands directly inside <…> or […]; postfix * and ? bind "
                "tighter than prefix operators: write (!a)*, not !a*)",
            )
        return v.node

    def _regex(self, v: _Val) -> F.Regex:
        if isinstance(v.node, F.Regex):
            return v.node
        if isinstance(v.node, F.Formula) and _is_propositional(v.node):
            return FACTORY.rprop(_to_prop(v.node))
        raise self._error(
            v,
            "expected a propositional formula as a regex step, found a "
            "temporal formula (write it as a test: (φ)?)",
        )

    # -- rules -----------------------------------------------------------------------------
    def atom(self, c: list[Token]) -> _Val:
        return _Val(FACTORY.atom(str(c[0])), *_position(c[0]))

    def quoted_atom(self, c: list[Token]) -> _Val:
        raw = str(c[0])[1:-1]
        out: list[str] = []
        i = 0
        while i < len(raw):  # \n \r \t are control characters, \u{hex} any character
            ch = raw[i]
            if ch == "\\" and raw.startswith("u{", i + 1):
                end = raw.find("}", i + 3)
                code = raw[i + 3 : end] if end > 0 else ""
                if (
                    not (0 < len(code) <= 6 and all(c in _HEX for c in code))
                    or int(code, 16) > 0x10FFFF
                    or 0xD800 <= int(code, 16) <= 0xDFFF  # surrogates: no character, no UTF-8
                ):
                    tok = c[0]
                    raise ParseError(
                        "expected a code point of 1 to 6 hex digits (at most 10ffff, not a "
                        f"surrogate d800..dfff) in '\\u{{…}}', found "
                        f"{raw[i : (end + 1 if end > 0 else len(raw))]!r}",
                        line=tok.line or 0,
                        column=(tok.column or 0) + 1 + i,
                    )
                out.append(chr(int(code, 16)))
                i = end + 1
                continue
            if ch == "\\" and i + 1 < len(raw):  # \x is x otherwise
                i += 1
                ch = _ESCAPES.get(raw[i], raw[i])
            out.append(ch)
            i += 1
        if not out:
            raise self._error(c[0], "expected a non-empty quoted atom name")
        return _Val(FACTORY.atom("".join(out)), *_position(c[0]))

    _CONST = {
        "true": FACTORY.prop_true,
        "false": FACTORY.prop_false,
        "tt": FACTORY.tt,
        "ff": FACTORY.ff,
        "last": FACTORY.last,
        "end": FACTORY.end,
        "start": FACTORY.start,
    }
    _FUTURE_CONST = frozenset({"last", "end"})

    def const(self, c: list[Token]) -> _Val:
        text = str(c[0])
        node = self._CONST[text]()
        if text == "start":
            return _val(node, c[0], past=_mark(c[0]))
        if text in self._FUTURE_CONST:
            return _val(node, c[0], future=_mark(c[0]))
        return _val(node, c[0])

    def paren(self, c: list[Any]) -> _Val:
        return _val(c[1].node, c[0], [c[1]])

    def not_(self, c: list[Any]) -> _Val:
        return _val(FACTORY.not_(self._formula(c[1])), c[0], [c[1]])

    _PREFIX = {
        "X": FACTORY.next,
        "X[!]": FACTORY.next,
        "WX": FACTORY.weak_next,
        "F": FACTORY.eventually,
        "G": FACTORY.always,
        "Y": FACTORY.yesterday,
        "WY": FACTORY.weak_yesterday,
        "O": FACTORY.once,
        "H": FACTORY.historically,
    }
    _PAST_PREFIX = frozenset({"Y", "WY", "O", "H"})

    def prefix(self, c: list[Any]) -> _Val:
        op = str(c[0])
        node = self._formula(c[1])
        if op in self._PREFIX:
            node = self._PREFIX[op](node)
        else:
            for letter in reversed(op):  # GF a = G (F a); the grammar keeps runs one kind
                node = self._PREFIX[letter](node)
        kind = "past" if op in self._PAST_PREFIX or op[0] in "YOH" else "future"
        return _val(node, c[0], [c[1]], **{kind: _mark(c[0])})

    def diamond(self, c: list[Any]) -> _Val:
        node = FACTORY.diamond(self._regex(c[1]), self._formula(c[3]))
        return _val(node, c[0], [c[1], c[3]], future=_Mark(c[0].line, c[0].column, "<…>"))

    def box(self, c: list[Any]) -> _Val:
        node = FACTORY.box(self._regex(c[1]), self._formula(c[3]))
        return _val(node, c[0], [c[1], c[3]], future=_Mark(c[0].line, c[0].column, "[…]"))

    _BINARY = {
        "U": FACTORY.until,
        "R": FACTORY.release,
        "W": FACTORY.weak_until,
        "M": FACTORY.strong_release,
        "S": FACTORY.since,
        "T": FACTORY.trigger,
        "P": FACTORY.trigger,  # LTLf2DFA's spelling of the past release
    }
    _PAST_BINARY = frozenset({"S", "T", "P"})

    def binary_temporal(self, c: list[Any]) -> _Val:
        op = str(c[1])
        node = self._BINARY[op](self._formula(c[0]), self._formula(c[2]))
        kind = "past" if op in self._PAST_BINARY else "future"
        return _val(node, c[0], [c[0], c[2]], **{kind: _mark(c[1])})

    def and_(self, c: list[Any]) -> _Val:
        return _val(FACTORY.and_(*(self._formula(v) for v in c[::2])), c[0], c)

    def or_(self, c: list[Any]) -> _Val:
        return _val(FACTORY.or_(*(self._formula(v) for v in c[::2])), c[0], c)

    def implies(self, c: list[Any]) -> _Val:
        node = FACTORY.implies(self._formula(c[0]), self._formula(c[2]))
        return _val(node, c[0], c)

    def equiv(self, c: list[Any]) -> _Val:
        acc = self._formula(c[0])
        for v in c[2::2]:  # left-associative chain
            acc = FACTORY.equiv(acc, self._formula(v))
        return _val(acc, c[0], c)

    def star(self, c: list[Any]) -> _Val:
        return _val(FACTORY.rstar(self._regex(c[0])), c[0], c)

    def test(self, c: list[Any]) -> _Val:
        if isinstance(c[0].node, F.Regex):
            raise self._error(c[0], "expected a formula before '?', found a regular expression")
        return _val(FACTORY.rtest(c[0].node), c[0], c)

    def seq(self, c: list[Any]) -> _Val:
        return _val(FACTORY.rseq(*(self._regex(v) for v in c[::2])), c[0], c)

    def regex(self, c: list[Any]) -> _Val:  # a choice ρ1 + … + ρn
        return _val(FACTORY.runion(*(self._regex(v) for v in c[::2])), c[0], c)

    def formula_start(self, c: list[Any]) -> _Val:
        return _val(self._formula(c[0]), c[0], c)

    def spec_entry(self, c: list[Any]) -> Entry:
        label, val, _at, reward = c
        name = str(label).rstrip(": \t") if label is not None else None
        return Entry(
            name,
            self._formula(val),
            None if reward is None else str(reward),
            0 if reward is None else reward.column,
        )


@functools.cache
def _grammar_text() -> str:
    return importlib.resources.files("ldlf.grammar").joinpath("ldlf.lark").read_text("utf-8")


@functools.cache
def _lark() -> Lark:
    # The callbacks are stateless, so one parser (built on first use) serves every parse;
    # building the tree inside the LALR reductions avoids a recursive tree transformation.
    return Lark(
        _grammar_text(),
        parser="lalr",
        start=["formula_start", "spec_entry"],
        maybe_placeholders=True,
        transformer=_Builder(),
    )


#: tokens that only continue a regular expression, which needs an enclosing < or [
_REGEX_ONLY = frozenset({"PLUS", "SEMI", "STAR", "QMARK"})
_CLOSERS = frozenset({"RANGLE", "RSQB"})


def _describe(
    expected: set[str] | frozenset[str],
    regex_possible: bool = True,
    impossible: frozenset[str] = frozenset(),
) -> str:
    names = set(expected) if regex_possible else set(expected) - _REGEX_ONLY - _CLOSERS
    names -= impossible
    parts: list[str] = []
    if names >= _FORMULA_START:
        names -= _FORMULA_START
        parts.append("a formula")
    parts += sorted(_TERMINALS.get(n, n) for n in names)
    if not parts:
        return "nothing more"
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " or " + parts[-1]


def _translate(
    e: lark.exceptions.UnexpectedInput,
    text: str,
    lines: Sequence[str],
    start: str = "formula_start",
) -> ParseError:
    line, col = e.line, e.column
    regex = "<" in text or "[" in text  # else a regex operator cannot continue the text
    # the lexer's allowed set is that of merged LALR states: drop what cannot close here
    impossible = frozenset({"RPAR"} if "(" not in text else ()) | frozenset(
        {"AT"} if start == "formula_start" else ()
    )
    if isinstance(e, lark.exceptions.UnexpectedCharacters):
        ch = text[e.pos_in_stream or 0]  # (the lexer always sets the position)
        found = f"character {ch!r}"
        if ch.isupper():
            found += (
                " (operators are capital letters standing alone, as in 'X a';"
                " atom names are lower-case)"
            )
        expected = _describe(e.allowed or set(), regex, impossible)
    elif isinstance(e, lark.exceptions.UnexpectedToken):
        tok = e.token
        if tok.type == "$END":
            found = "end of input"
            line, col = _end_position(lines)
        else:
            desc = _TERMINALS.get(tok.type, tok.type)
            found = desc if desc.startswith("'") else f"{desc} {str(tok)!r}"
        try:  # the tokens the parser really accepts here (LALR merges lookaheads)
            expected = _describe(e.accepts or e.expected, regex, impossible)
        except Exception:  # noqa: BLE001 - fall back on the table's lookaheads
            expected = _describe(e.expected, regex, impossible)
    else:  # UnexpectedEOF
        found = "end of input"
        line, col = _end_position(lines)
        expected = _describe(set(getattr(e, "expected", ())), regex, impossible)
    if line is None or line < 1:
        line, col = _end_position(lines)
    src = lines[line - 1] if 0 < line <= len(lines) else ""
    return ParseError(f"expected {expected}, found {found}", line=line, column=col, source_line=src)


def _end_position(lines: Sequence[str]) -> tuple[int, int]:
    if not lines:
        return 1, 1
    return len(lines), len(lines[-1]) + 1


def _run(text: str, start: str, filename: str | None) -> Any:
    if not isinstance(text, str):
        raise TypeError(f"expected formula text (str), actually: {type(text).__name__}")
    check_unicode(text, filename, ParseError)  # a lone surrogate: a byte that is not UTF-8
    lines = source_lines(text) or [""]
    try:
        return _lark().parse(text, start=start)
    except lark.exceptions.UnexpectedInput as e:
        err = _translate(e, text, lines, start)
    except ParseError as e:
        src = lines[e.line - 1] if 0 < e.line <= len(lines) else ""
        err = ParseError(e.message, line=e.line, column=e.column, source_line=src)
    raise (err.with_file(filename) if filename is not None else err) from None


def parse(text: str, *, filename: str | None = None) -> F.Formula:
    """Parse LTLf/LDLf text into an interned formula.

    Args:
        text: the formula, in the syntax of docs/design.md.
        filename: named in error messages when given.

    Raises:
        ParseError: the text does not follow the grammar; the message names the line and
            column, shows the line with a caret, and says what was expected.

    Example:
        >>> import ldlf
        >>> str(ldlf.parse("F(a & X F b)"))
        'F (a & X F b)'
    """
    return _run(text, "formula_start", filename).node


def parse_entry(text: str) -> Entry:
    """Parse one line of a spec file: ``[name:] formula [@ reward]``."""
    return _run(text, "spec_entry", None)


def _unpickle(cls_name: str, text: str) -> F.Node:
    # a node pickles as its class name and its text; regexes and propositions print
    # inside a diamond's brackets, so they are read back from one
    cls = getattr(F, cls_name)
    if issubclass(cls, F.Formula):
        return parse(text)
    f = parse(f"<{text}>tt")
    assert isinstance(f, F.Diamond)
    r = f.regex
    if issubclass(cls, F.Prop):
        assert isinstance(r, F.RProp)
        return r.prop
    return r
