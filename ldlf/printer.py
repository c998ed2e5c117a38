"""Printing nodes back to the formula syntax, so that ``parse(to_str(f)) is f``.

Every node has a precedence level that depends on its type alone (a regex step on its
letter's); a child is put in parentheses only when its level is looser than its position
requires.  Printing walks the tree with an explicit stack of pending pieces (literal text,
or a node and the level its position needs) and writes into one buffer, so it costs time
and memory linear in the printed text: no sub-formula's text is ever built on its own
(a fold memoising every sub-formula's text is quadratic in the depth).  ``limit`` stops
after that many characters, which keeps the labels of messages short for any formula.
"""

from __future__ import annotations

import io
import re

from ldlf import formula as F

__all__ = ["to_str", "short_text", "atom_text", "KEYWORDS"]

#: words that cannot be bare atom names (they are constants)
KEYWORDS = frozenset({"true", "false", "tt", "ff", "last", "end", "start"})
_IDENT = re.compile(r"[a-z_][a-z0-9_]*\Z")

# formula levels, loosest first; regex levels are separate
_EQUIV, _IMPL, _OR, _AND, _BIN, _PREFIX_L, _PRIMARY = 1, 2, 3, 4, 5, 6, 7
_R_UNION, _R_SEQ, _R_ITEM, _R_POST, _R_ATOM = 1, 2, 3, 4, 5

_CONST = {
    F.PropTrue: "true",
    F.PropFalse: "false",
    F.TT: "tt",
    F.FF: "ff",
    F.Last: "last",
    F.End: "end",
    F.Start: "start",
    F.PTrue: "true",
    F.PFalse: "false",
}
_PREFIX = {
    F.Next: "X ",
    F.WeakNext: "WX ",
    F.Eventually: "F ",
    F.Always: "G ",
    F.Yesterday: "Y ",
    F.WeakYesterday: "WY ",
    F.Once: "O ",
    F.Historically: "H ",
    F.Not: "!",
    F.PNot: "!",
}
_BINARY = {
    F.Until: " U ",
    F.Release: " R ",
    F.WeakUntil: " W ",
    F.StrongRelease: " M ",
    F.Since: " S ",
    F.Trigger: " T ",
}
#: n-ary operators: separator, the level each operand needs, the operator's own level
_NARY: dict[type[F.Node], tuple[str, int, int]] = {
    F.And: (" & ", _BIN, _AND),
    F.PAnd: (" & ", _BIN, _AND),
    F.Or: (" | ", _AND, _OR),
    F.POr: (" | ", _AND, _OR),
    F.RSeq: (" ; ", _R_ITEM, _R_SEQ),
    F.RUnion: (" + ", _R_SEQ, _R_UNION),
}
_LEVEL: dict[type[F.Node], int] = {
    **dict.fromkeys(_CONST, _PRIMARY),
    F.Atom: _PRIMARY,
    F.PAtom: _PRIMARY,
    F.FMark: _PRIMARY,
    F.TMark: _PRIMARY,
    **dict.fromkeys(_PREFIX, _PREFIX_L),
    **dict.fromkeys(_BINARY, _BIN),
    **{cls: own for cls, (_, _, own) in _NARY.items()},
    F.Implies: _IMPL,
    F.Equiv: _EQUIV,
    F.Diamond: _PREFIX_L,
    F.Box: _PREFIX_L,
    F.RTest: _R_POST,
    F.RStar: _R_POST,
}

#: a pending piece of output: literal text, or a node with the level its position needs
_Piece = str | tuple[F.Node, int]


def atom_text(name: str) -> str:
    r"""An atom name as written in the syntax: bare when possible, else quoted.

    Unprintable characters other than newline, return and tab (which have their own
    escapes) are written as ``\u{hex}``, which the reader reads back: the text stays
    printable in messages and DOT files (never a raw NUL) and still round-trips.
    """
    if _IDENT.match(name) and name not in KEYWORDS:
        return name
    escaped = (
        name.replace("\\", "\\\\")
        .replace('"', '\\"')
        .replace("\n", "\\n")
        .replace("\r", "\\r")
        .replace("\t", "\\t")
    )
    if not escaped.isprintable():
        escaped = "".join(c if c.isprintable() else f"\\u{{{ord(c):x}}}" for c in escaped)
    return f'"{escaped}"'


def _level(node: F.Node) -> int:
    cls = type(node)
    if cls is F.RProp:  # a step is an atom of the regex when its letter is a primary
        return _R_ATOM if _level(node.args[0]) >= _PRIMARY else _R_ITEM
    try:
        return _LEVEL[cls]
    except KeyError:
        raise TypeError(f"expected a formula node, actually: {cls.__name__}") from None


def _pieces(node: F.Node, atoms: dict[str, str]) -> list[_Piece]:
    """What ``node`` prints as, in order (its own parentheses excluded)."""
    cls = type(node)
    args = node.args
    if cls in _CONST:
        return [_CONST[cls]]
    if cls is F.Atom or cls is F.PAtom:
        name = args[0]
        text = atoms.get(name)
        if text is None:
            text = atoms[name] = atom_text(name)
        return [text]
    if cls in _PREFIX:
        return [_PREFIX[cls], (args[0], _PREFIX_L)]
    if cls in _NARY:
        sep, need, _ = _NARY[cls]
        out: list[_Piece] = []
        for i, a in enumerate(args):
            if i:
                out.append(sep)
            out.append((a, need))
        return out
    if cls in _BINARY:
        return [(args[0], _PREFIX_L), _BINARY[cls], (args[1], _BIN)]
    if cls is F.Implies:
        return [(args[0], _OR), " -> ", (args[1], _IMPL)]
    if cls is F.Equiv:
        return [(args[0], _EQUIV), " <-> ", (args[1], _IMPL)]
    if cls is F.Diamond:
        return ["<", (args[0], 0), ">", (args[1], _PREFIX_L)]
    if cls is F.Box:
        return ["[", (args[0], 0), "]", (args[1], _PREFIX_L)]
    if cls is F.FMark or cls is F.TMark:  # internal to delta: readable, not parseable
        return ["F_{" if cls is F.FMark else "T_{", (args[0], 0), "}"]
    if cls is F.RProp:
        return [(args[0], 0)]
    if cls is F.RTest:
        return [(args[0], _PRIMARY), "?"]
    if cls is F.RStar:
        return [(args[0], _R_POST), "*"]
    raise TypeError(f"expected a formula node, actually: {cls.__name__}")


def to_str(node: F.Node, *, limit: int | None = None) -> str:
    """The text of ``node`` in the formula syntax.

    Args:
        node: any formula, letter or regex node.
        limit: stop after this many characters and end the text with ``…`` (the result
            is then at most ``limit`` characters long and does not parse).

    Example:
        >>> from ldlf import parse
        >>> to_str(parse("G(req -> F grant)"))
        'G (req -> F grant)'
        >>> to_str(parse("G(req -> F grant)"), limit=8)
        'G (req …'
    """
    if not isinstance(node, F.Node):
        raise TypeError(f"expected a formula node, actually: {type(node).__name__}")
    out = io.StringIO()
    size = 0
    atoms: dict[str, str] = {}
    stack: list[_Piece] = [(node, 0)]
    while stack:
        piece = stack.pop()
        if isinstance(piece, str):
            out.write(piece)
            size += len(piece)
            if limit is not None and size >= limit:
                break
            continue
        n, need = piece
        parts = _pieces(n, atoms)
        if _level(n) < need:
            stack.append(")")
            stack.extend(reversed(parts))
            stack.append("(")
        else:
            stack.extend(reversed(parts))
    text = out.getvalue()
    if limit is not None and (stack or len(text) > limit):
        return text[: max(limit - 1, 0)] + "…"
    return text


def short_text(node: F.Node, limit: int = 60) -> str:
    """The node's text for a message: cut to ``limit`` characters, at cost ``O(limit)``.

    Example:
        >>> from ldlf import parse
        >>> short_text(parse("F(a & X b)"), limit=6)
        'F (a …'
    """
    return to_str(node, limit=limit)
