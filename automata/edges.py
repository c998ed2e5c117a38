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
from ldlf.errors import AutomatonError, ParseError
from ldlf.printer import atom_text
from ldlf.reader import parse
from ldlf.traversal import fold, subnodes

__all__ = ["from_json", "from_edges", "Edge"]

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
    nodes: list[tuple[int, int, int]] = []
    memo: dict[int, int] = {}
    flat = tuple(mgr.export(r, int, nodes, memo) for r in roots)
    return DFA(atoms, tuple(nodes), flat, frozenset(accepting), initial)


def _field(data: dict[str, Any], name: str, kind: type | tuple[type, ...], what: str) -> Any:
    if name not in data:
        raise AutomatonError(f"expected a field '{name}' ({what}), actually: missing")
    value = data[name]
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise AutomatonError(f"expected '{name}' to be {what}, actually: {value!r}"[:300])
    return value


def _state(value: Any, n: int, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < n:
        raise AutomatonError(f"expected {where} to be a state in 0..{n - 1}, actually: {value!r}")
    return value


def from_json(text: str) -> DFA:
    """Read the JSON that :meth:`DFA.to_json` writes (the same automaton, same numbering).

    Fields: ``atoms`` (sorted distinct names), ``num_states``, ``initial``, ``accepting`` and
    ``transitions`` (``{"source", "guard", "target"}``, guards in the formula syntax).

    Raises:
        AutomatonError: the text is not JSON, or a field is missing or wrong; the message
            names the field (``transitions[3].guard``) and says what was expected.

    Example:
        >>> from ldlf import automata
        >>> d = automata.compile("G(req -> F grant)")
        >>> from_json(d.to_json()) == d
        True
    """
    try:
        data = json.loads(text)
    except json.JSONDecodeError as bad:
        raise AutomatonError(
            f"expected JSON text, actually: {bad.msg} at line {bad.lineno} column {bad.colno}"
        ) from None
    if not isinstance(data, dict):
        raise AutomatonError(f"expected a JSON object, actually: {type(data).__name__}")
    atoms = _field(data, "atoms", list, "a list of atom names")
    if not all(isinstance(a, str) and a for a in atoms):
        raise AutomatonError(f"expected 'atoms' to be non-empty strings, actually: {atoms!r}")
    if atoms != sorted(set(atoms)):
        raise AutomatonError(f"expected 'atoms' sorted and distinct, actually: {atoms!r}")
    n = _field(data, "num_states", int, "a positive number of states")
    if n < 1:
        raise AutomatonError(f"expected 'num_states' to be at least 1, actually: {n}")
    initial = _state(_field(data, "initial", int, "a state number"), n, "'initial'")
    accepting = _field(data, "accepting", list, "a list of state numbers")
    acc = [_state(q, n, f"accepting[{i}]") for i, q in enumerate(accepting)]
    transitions = _field(data, "transitions", list, "a list of edges")
    edges: list[Edge] = []
    for i, e in enumerate(transitions):
        where = f"transitions[{i}]"
        if not isinstance(e, dict):
            raise AutomatonError(f"expected {where} to be an object, actually: {e!r}")
        for key in ("source", "guard", "target"):
            if key not in e:
                raise AutomatonError(f"expected a field '{key}' in {where}, actually: missing")
        source = _state(e["source"], n, f"{where}.source")
        target = _state(e["target"], n, f"{where}.target")
        if not isinstance(e["guard"], str):
            raise AutomatonError(
                f"expected {where}.guard to be formula text, actually: {e['guard']!r}"
            )
        try:
            guard = parse(e["guard"])
        except ParseError as err:
            raise AutomatonError(
                f"expected {where}.guard to be a propositional formula, actually: "
                f"{e['guard']!r} ({err.message} at column {err.column})"
            ) from None
        if not all(isinstance(x, _PROPOSITIONAL) for x in subnodes(guard)):
            raise AutomatonError(
                f"expected {where}.guard to be a propositional formula, actually: {e['guard']!r}"
            )
        edges.append((source, guard, target, f"{where}.guard"))
    return from_edges(atoms, n, edges, acc, initial)
