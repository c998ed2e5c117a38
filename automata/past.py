"""Pure-past formulas (PPLTL) compiled by the direct deterministic construction.

A PPLTL formula is read at the current position, and its value there depends only on the
current letter and on the values at the previous position of a few sub-formulas: the
argument of every ``Y``/``WY``, and every ``S``, ``T``, ``O``, ``H`` itself (their
recursive characterisations: ``φ S ψ = ψ ∨ (φ ∧ Y(φ S ψ))``, ``φ T ψ = ψ ∧ (φ ∨ WY(φ T ψ))``,
``O φ = φ ∨ Y O φ``, ``H φ = φ ∧ WY H φ``).  So the state after a prefix is the truth vector
of those sub-formulas (plus the formula itself, which decides acceptance, and one bit saying
whether a letter has been read at all): the automaton is deterministic by construction, with
no subset construction.  The initial state is the vector at the empty trace's virtual
position (:mod:`ldlf.semantics`: atoms, ``Y``, ``S``, ``O`` false; ``WY``, ``T``, ``H``,
``start`` true).

Transitions are symbolic: for one state, the new value of every sub-formula is a BDD over
the letter's atoms, and the successor is one multi-terminal diagram whose terminals are the
new vectors.  Only reachable vectors are built; the result is minimised and numbered like
every other automaton (:func:`ldlf.automata.minimize.minimize`).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable

from ldlf import formula as F
from ldlf.atoms import atoms as atoms_of
from ldlf.automata.bdd import MTBDD
from ldlf.automata.dfa import DFA
from ldlf.automata.memory import check_memory
from ldlf.automata.minimize import minimize
from ldlf.errors import StateLimitError
from ldlf.printer import short_text
from ldlf.traversal import subnodes

__all__ = ["compile_past"]

#: a state: (a letter has been read, value of each memory sub-formula)
_State = tuple[bool, ...]


def _memory(nodes: list[F.Node], root: F.Node) -> list[F.Node]:
    """The sub-formulas whose previous value the next step reads, and the root."""
    keep: dict[F.Node, None] = {}
    for n in nodes:
        if isinstance(n, F.Yesterday | F.WeakYesterday):
            keep[n.arg] = None
        elif isinstance(n, F.Since | F.Trigger | F.Once | F.Historically):
            keep[n] = None
    keep[root] = None
    return list(keep)


def _virtual(nodes: list[F.Node]) -> dict[F.Node, bool]:
    """Every sub-formula's value at the virtual position before the first letter."""
    val: dict[F.Node, bool] = {}
    for n in nodes:  # children first
        k = [val[c] for c in n.children]
        match n:
            case F.Atom() | F.PropFalse() | F.FF() | F.Yesterday() | F.Since() | F.Once():
                val[n] = False
            case F.PropTrue() | F.TT() | F.WeakYesterday() | F.Trigger() | F.Historically():
                val[n] = True
            case F.Start():
                val[n] = True
            case F.Not():
                val[n] = not k[0]
            case F.And():
                val[n] = all(k)
            case F.Or():
                val[n] = any(k)
            case F.Implies():
                val[n] = (not k[0]) or k[1]
            case F.Equiv():
                val[n] = k[0] == k[1]
            case _:
                raise TypeError(f"expected a pure-past formula node, actually: {type(n).__name__}")
    return val


class _Builder:
    """The symbolic successor of a state: one BDD per sub-formula, then a vector diagram."""

    def __init__(self, f: F.Formula, atoms: tuple[str, ...]) -> None:
        self.mgr = MTBDD(len(atoms))
        self.index = {a: i for i, a in enumerate(atoms)}
        self.nodes = subnodes(f)
        self.memory = _memory(self.nodes, f)
        self.slot = {m: i + 1 for i, m in enumerate(self.memory)}  # slot 0: a letter was read
        self.true = self.mgr.leaf(True)
        self.false = self.mgr.leaf(False)
        self._memos: dict[str, dict[tuple[int, int], int]] = {}
        self._not_memo: dict[int, int] = {}

    def initial(self) -> _State:
        val = _virtual(self.nodes)
        return (False, *(val[m] for m in self.memory))

    def _apply(self, name: str, fn: Callable[[object, object], Hashable], a: int, b: int) -> int:
        return self.mgr.apply(fn, a, b, self._memos.setdefault(name, {}))

    def _and(self, a: int, b: int) -> int:
        return self._apply("and", lambda x, y: bool(x and y), a, b)

    def _or(self, a: int, b: int) -> int:
        return self._apply("or", lambda x, y: bool(x or y), a, b)

    def _not(self, a: int) -> int:
        return self.mgr.map_leaves(lambda x: not x, a, self._not_memo)

    def _const(self, value: bool) -> int:
        return self.true if value else self.false

    def successor(self, state: _State) -> int:
        """The diagram over the letter whose terminals are the successor states."""
        read = state[0]

        def prev(n: F.Node) -> bool:
            return state[self.slot[n]]

        bdd: dict[F.Node, int] = {}
        for n in self.nodes:
            k = [bdd[c] for c in n.children]
            match n:
                case F.Atom():
                    bdd[n] = self.mgr.node(self.index[n.name], self.false, self.true)
                case F.PropTrue() | F.TT():
                    bdd[n] = self.true
                case F.PropFalse() | F.FF():
                    bdd[n] = self.false
                case F.Not():
                    bdd[n] = self._not(k[0])
                case F.And():
                    acc = k[0]
                    for x in k[1:]:
                        acc = self._and(acc, x)
                    bdd[n] = acc
                case F.Or():
                    acc = k[0]
                    for x in k[1:]:
                        acc = self._or(acc, x)
                    bdd[n] = acc
                case F.Implies():
                    bdd[n] = self._or(self._not(k[0]), k[1])
                case F.Equiv():
                    bdd[n] = self._apply("equiv", lambda x, y: x == y, k[0], k[1])
                case F.Yesterday():  # the new position is real; the previous one too?
                    bdd[n] = self._const(read and prev(n.arg))
                case F.WeakYesterday():
                    bdd[n] = self._const((not read) or prev(n.arg))
                case F.Start():
                    bdd[n] = self._const(not read)
                case F.Since():  # ψ ∨ (φ ∧ Y(φ S ψ)); at the virtual position S is false
                    bdd[n] = self._or(k[1], self._and(k[0], self._const(prev(n))))
                case F.Trigger():  # ψ ∧ (φ ∨ WY(φ T ψ)); at the virtual position T is true
                    bdd[n] = self._and(k[1], self._or(k[0], self._const(prev(n))))
                case F.Once():
                    bdd[n] = self._or(k[0], self._const(prev(n)))
                case F.Historically():
                    bdd[n] = self._and(k[0], self._const(prev(n)))
                case _:
                    raise TypeError(
                        f"expected a pure-past formula node, actually: {type(n).__name__}"
                    )
        # the new vector in one n-ary walk: only whole vectors become terminals
        return self.mgr.apply_all(_read, [bdd[m] for m in self.memory])


def _read(values: tuple[object, ...]) -> _State:
    """The state after a letter: one has been read, then the memory's new values."""
    return (True, *(bool(v) for v in values))


def compile_past(f: F.Formula, *, max_states: int | None = None) -> DFA:
    """The minimal DFA of a pure-past formula (accepting where it holds after the prefix).

    Args:
        f: a PPLTL formula (see :mod:`ldlf.past`).
        max_states: give up with :class:`ldlf.StateLimitError` beyond this many vectors.

    Example:
        >>> from ldlf import parse
        >>> dfa = compile_past(parse("office & Y(!office S coffee)"))
        >>> dfa.num_states, dfa.accepts([{"coffee"}, {"office"}]), dfa.accepts([{"office"}])
        (4, True, False)
    """
    atoms = tuple(sorted(atoms_of(f)))
    b = _Builder(f, atoms)
    root_slot = b.slot[f]
    start = b.initial()
    number: dict[_State, int] = {start: 0}
    order = [start]
    raw: list[int] = []
    visited: set[int] = set()
    while len(raw) < len(order):
        node = b.successor(order[len(raw)])
        raw.append(node)
        for leaf in b.mgr.new_leaves(node, visited):
            s = b.mgr.value[leaf]
            if s not in number:
                if max_states is not None and len(order) >= max_states:
                    raise StateLimitError(
                        f"expected at most {max_states} states, but the past construction "
                        f"for {short_text(f)!r} reached more"
                    )
                check_memory(len(order))
                number[s] = len(order)
                order.append(s)
    memo: dict[int, int] = {}
    roots = tuple(b.mgr.map_leaves(number.__getitem__, r, memo) for r in raw)
    accepting = tuple(s[root_slot] for s in order)
    return minimize(atoms, b.mgr, roots, accepting, reachable=True)
