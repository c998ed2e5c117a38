"""DFAs from lists of guarded edges: our JSON read back, and the builder behind it.

:func:`from_json` reads what :func:`~ldlf.automata.export.to_json` writes; :func:`from_edges`
builds a DFA from guarded edges (also used by the MONA reader).

Guards are propositional formulas in the formula syntax (what :meth:`DFA.transitions` and
:func:`~ldlf.automata.export.to_json` print).  Each guard becomes a decision diagram over the
sorted atoms; the edges of a state must cover every letter exactly once (complete and
deterministic), and the state's transition diagram is exported in state order, so a JSON file
written by ``to_json`` reads back as the same :class:`DFA`: same numbering, same rows.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

from ldlf import formula as F
from ldlf.automata.bdd import MTBDD
from ldlf.automata.dfa import DFA
from ldlf.automata.reading import DEFAULT_MAX_STATES, MAX_DIGITS, Located
from ldlf.errors import AutomatonError, AutomatonTextError, ParseError
from ldlf.printer import atom_text
from ldlf.reader import parse
from ldlf.traversal import fold, subnodes

__all__ = ["from_json", "from_edges", "dfa_of_diagrams", "Edge"]

#: (source state, guard, target state, where): ``where`` names the edge in error messages
Edge = tuple[int, F.Formula, int, str]

_OVERLAP = ("overlap",)
_PROPOSITIONAL = (
    F.Atom,
    F.PropTrue,
    F.PropFalse,
    F.TT,
    F.FF,
    F.Not,
    F.And,
    F.Or,
    F.Implies,
    F.Equiv,
)


def _guard_diagram(mgr: MTBDD, index: dict[str, int], g: F.Formula, where: str) -> int:
    t, f = mgr.leaf(True), mgr.leaf(False)
    memo_and: dict[tuple[int, int], int] = {}
    memo_or: dict[tuple[int, int], int] = {}
    memo_not: dict[int, int] = {}

    def conv(n: F.Node, k: Sequence[int]) -> int:
        match n:
            case F.Atom():
                if n.name not in index:
                    raise AutomatonError(
                        f"{where}: expected a guard over the atoms "
                        f"{[atom_text(a) for a in index]}, actually: atom {atom_text(n.name)}"
                    )
                return mgr.node(index[n.name], f, t)
            case F.PropTrue() | F.TT():
                return t
            case F.PropFalse() | F.FF():
                return f
            case F.Not():
                return mgr.map_leaves(lambda x: not x, k[0], memo_not)
            case F.And():
                acc = k[0]
                for x in k[1:]:
                    acc = mgr.apply(lambda a, b: bool(a and b), acc, x, memo_and)
                return acc
            case F.Or():
                acc = k[0]
                for x in k[1:]:
                    acc = mgr.apply(lambda a, b: bool(a or b), acc, x, memo_or)
                return acc
            case F.Implies():
                return mgr.apply(lambda a, b: bool(not a or b), k[0], k[1], {})
            case F.Equiv():
                return mgr.apply(lambda a, b: a == b, k[0], k[1], {})
        raise AutomatonError(
            f"{where}: expected a propositional guard, actually: {type(n).__name__} in {str(g)!r}"
        )

    return fold(g, conv)


def _letter_text(mgr: MTBDD, root: int, value: object, atoms: Sequence[str]) -> str:
    for cube, v in mgr.paths(root):
        if v == value:
            return "{" + ", ".join(atom_text(atoms[i]) for i, b in sorted(cube.items()) if b) + "}"
    return "{}"  # pragma: no cover - the value was found among the leaves


def from_edges(
    atoms: Sequence[str],
    num_states: int,
    edges: Sequence[Edge],
    accepting: Sequence[int],
    initial: int = 0,
) -> DFA:
    """The DFA with these guarded edges (each state's guards must partition the letters).

    Raises:
        AutomatonError: a guard is not propositional over ``atoms``, or the guards of a state
            overlap or leave a letter out (the message names the edge or state and a letter).
    """
    atoms = tuple(atoms)
    index = {a: i for i, a in enumerate(atoms)}
    mgr = MTBDD(len(atoms))
    roots = [mgr.leaf(None) for _ in range(num_states)]
    for source, guard, target, where in edges:
        g = _guard_diagram(mgr, index, guard, where)

        def put(gv: object, cur: object, target: int = target) -> object:
            if not gv:
                return cur
            return target if cur is None else _OVERLAP

        new = mgr.apply(put, g, roots[source], {})
        if _OVERLAP in {mgr.value[x] for x in mgr.leaves(new)}:
            raise AutomatonError(
                f"{where}: expected the guards of state {source} to be disjoint, actually: "
                f"they overlap on the letter {_letter_text(mgr, new, _OVERLAP, atoms)}"
            )
        roots[source] = new
    for q, r in enumerate(roots):
        if None in {mgr.value[x] for x in mgr.leaves(r)}:
            raise AutomatonError(
                f"expected the guards of state {q} to cover every letter, actually: no edge "
                f"for the letter {_letter_text(mgr, r, None, atoms)}"
            )
    return dfa_of_diagrams(mgr, atoms, roots, accepting, initial)


def dfa_of_diagrams(
    mgr: MTBDD,
    atoms: Sequence[str],
    roots: Sequence[int],
    accepting: Sequence[int],
    initial: int = 0,
) -> DFA:
    """The DFA whose state q goes by the diagram ``roots[q]`` (terminals: state numbers)."""
    nodes: list[tuple[int, int, int]] = []
    memo: dict[int, int] = {}
    flat = tuple(mgr.export(r, int, nodes, memo) for r in roots)
    return DFA(tuple(atoms), tuple(nodes), flat, frozenset(accepting), initial)


def _field(
    data: dict[str, Any], name: str, kind: type | tuple[type, ...], what: str, at: Located
) -> Any:
    if name not in data:
        raise at.error(f"expected a field '{name}' ({what}), actually: missing")
    value = data[name]
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise at.error(f"expected '{name}' to be {what}, actually: {_shown(value)}")
    return value


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:80] + "…"


def _state(value: Any, n: int, where: str, at: Located) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < n:
        raise at.error(f"expected {where} to be a state in 0..{n - 1}, actually: {_shown(value)}")
    return value


def _integer(text: str) -> int:
    """A JSON integer; one of more than ``MAX_DIGITS`` digits is refused, not converted."""
    if len(text.lstrip("-")) > MAX_DIGITS:
        raise ValueError(f"a number of more than {MAX_DIGITS} digits: {text[:40]}…")
    return int(text)


def from_json(
    text: str, *, filename: str | None = None, max_states: int = DEFAULT_MAX_STATES
) -> DFA:
    """Read the JSON that :meth:`DFA.to_json` writes (the same automaton, same numbering).

    Fields: ``atoms`` (sorted distinct names), ``num_states``, ``initial``, ``accepting`` and
    ``transitions`` (``{"source", "guard", "target"}``, guards in the formula syntax).

    Args:
        text: the JSON text.
        filename: named in error messages (``FILE:LINE: ...``) when given.
        max_states: refuse a text that declares more states than this.

    Raises:
        AutomatonTextError: the text is not JSON, or a field is missing or wrong; the
            message names the file, the line where JSON does not parse, and the field
            (``transitions[3].guard``) with what was expected.
        StateLimitError: ``num_states`` is above ``max_states``.

    Example:
        >>> from ldlf import automata
        >>> d = automata.compile("G(req -> F grant)")
        >>> from_json(d.to_json()) == d
        True
    """
    at = Located(filename)
    try:
        data = json.loads(text, parse_int=_integer)
    except json.JSONDecodeError as bad:
        raise at.error(
            f"expected JSON text, actually: {bad.msg} at column {bad.colno}", bad.lineno
        ) from None
    except RecursionError:  # the decoder's own nesting guard: no Python frames are lost
        raise at.error("expected JSON text, actually: brackets nested too deeply") from None
    except ValueError as bad:  # a number too long, or a float json cannot convert
        raise at.error(f"expected JSON numbers, actually: {bad}") from None
    if not isinstance(data, dict):
        raise at.error(f"expected a JSON object, actually: {type(data).__name__}")
    atoms = _field(data, "atoms", list, "a list of atom names", at)
    if not all(isinstance(a, str) and a for a in atoms):
        raise at.error(f"expected 'atoms' to be non-empty strings, actually: {_shown(atoms)}")
    if atoms != sorted(set(atoms)):
        raise at.error(f"expected 'atoms' sorted and distinct, actually: {_shown(atoms)}")
    n = _field(data, "num_states", int, "a positive number of states", at)
    transitions = _field(data, "transitions", list, "a list of edges", at)
    # every state of a complete automaton has an edge of its own
    at.states(n, len(transitions), max_states, "'num_states'", 0)
    initial = _state(_field(data, "initial", int, "a state number", at), n, "'initial'", at)
    accepting = _field(data, "accepting", list, "a list of state numbers", at)
    acc = [_state(q, n, f"accepting[{i}]", at) for i, q in enumerate(accepting)]
    edges: list[Edge] = []
    for i, e in enumerate(transitions):
        where = f"transitions[{i}]"
        if not isinstance(e, dict):
            raise at.error(f"expected {where} to be an object, actually: {_shown(e)}")
        for key in ("source", "guard", "target"):
            if key not in e:
                raise at.error(f"expected a field '{key}' in {where}, actually: missing")
        source = _state(e["source"], n, f"{where}.source", at)
        target = _state(e["target"], n, f"{where}.target", at)
        if not isinstance(e["guard"], str):
            raise at.error(
                f"expected {where}.guard to be formula text, actually: {_shown(e['guard'])}"
            )
        try:
            guard = parse(e["guard"])
        except ParseError as err:
            raise at.error(
                f"expected {where}.guard to be a propositional formula, actually: "
                f"{_shown(e['guard'])} ({err.message} at column {err.column})"
            ) from None
        if not all(isinstance(x, _PROPOSITIONAL) for x in subnodes(guard)):
            raise at.error(
                f"expected {where}.guard to be a propositional formula, actually: "
                f"{_shown(e['guard'])}"
            )
        edges.append((source, guard, target, f"{where}.guard"))
    try:
        return from_edges(atoms, n, edges, acc, initial)
    except AutomatonTextError:
        raise
    except AutomatonError as err:  # the guards of a state overlap or leave a letter out
        raise at.error(str(err)) from None
