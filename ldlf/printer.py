"""Printing nodes back to the formula syntax, so that ``parse(to_str(f)) is f``.

Printing is a fold that returns the text with its precedence level; a child is put in
parentheses only when its level is looser than its position requires.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from ldlf import formula as F
from ldlf.traversal import fold

__all__ = ["to_str", "atom_text", "KEYWORDS"]

#: words that cannot be bare atom names (they are constants)
KEYWORDS = frozenset({"true", "false", "tt", "ff", "last", "end"})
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
    F.PTrue: "true",
    F.PFalse: "false",
}
_PREFIX = {
    F.Next: "X ",
    F.WeakNext: "WX ",
    F.Eventually: "F ",
    F.Always: "G ",
    F.Not: "!",
    F.PNot: "!",
}
_BINARY = {F.Until: " U ", F.Release: " R ", F.WeakUntil: " W ", F.StrongRelease: " M "}

Text = tuple[str, int]


def atom_text(name: str) -> str:
    """An atom name as written in the syntax: bare when possible, else quoted."""
    if _IDENT.match(name) and name not in KEYWORDS:
        return name
    escaped = (
        name.replace("\\", "\\\\")
        .replace('"', '\\"')
        .replace("\n", "\\n")
        .replace("\r", "\\r")
        .replace("\t", "\\t")
    )
    return f'"{escaped}"'


def _wrap(t: Text, need: int) -> str:
    return t[0] if t[1] >= need else f"({t[0]})"


def _print(node: F.Node, kids: Sequence[Text]) -> Text:
    cls = type(node)
    if cls in _CONST:
        return _CONST[cls], _PRIMARY
    if cls in (F.Atom, F.PAtom):
        return atom_text(node.args[0]), _PRIMARY
    if cls in _PREFIX:
        return _PREFIX[cls] + _wrap(kids[0], _PREFIX_L), _PREFIX_L
    if cls in (F.And, F.PAnd):
        return " & ".join(_wrap(k, _BIN) for k in kids), _AND
    if cls in (F.Or, F.POr):
        return " | ".join(_wrap(k, _AND) for k in kids), _OR
    if cls is F.Implies:
        return f"{_wrap(kids[0], _OR)} -> {_wrap(kids[1], _IMPL)}", _IMPL
    if cls is F.Equiv:
        return f"{_wrap(kids[0], _EQUIV)} <-> {_wrap(kids[1], _IMPL)}", _EQUIV
    if cls in _BINARY:
        return f"{_wrap(kids[0], _PREFIX_L)}{_BINARY[cls]}{_wrap(kids[1], _BIN)}", _BIN
    if cls is F.Diamond:
        return f"<{kids[0][0]}>{_wrap(kids[1], _PREFIX_L)}", _PREFIX_L
    if cls is F.Box:
        return f"[{kids[0][0]}]{_wrap(kids[1], _PREFIX_L)}", _PREFIX_L
    if cls in (F.FMark, F.TMark):  # internal to delta: readable, not parseable
        return f"{'F' if cls is F.FMark else 'T'}_{{{kids[0][0]}}}", _PRIMARY
    if cls is F.RProp:
        return kids[0][0], (_R_ATOM if kids[0][1] >= _PRIMARY else _R_ITEM)
    if cls is F.RTest:
        return _wrap(kids[0], _PRIMARY) + "?", _R_POST
    if cls is F.RStar:
        return _wrap(kids[0], _R_POST) + "*", _R_POST
    if cls is F.RSeq:
        return " ; ".join(_wrap(k, _R_ITEM) for k in kids), _R_SEQ
    if cls is F.RUnion:
        return " + ".join(_wrap(k, _R_SEQ) for k in kids), _R_UNION
    raise TypeError(f"expected a formula node, actually: {cls.__name__}")


def to_str(node: F.Node) -> str:
    """The text of ``node`` in the formula syntax.

    Example:
        >>> from ldlf import parse
        >>> to_str(parse("G(req -> F grant)"))
        'G (req -> F grant)'
    """
    return fold(node, _print)[0]
