"""On-the-fly determinisation of LDLf2NFA with symbolic transitions.

An NFA state is a set of NNF formulas (their conjunction); a DFA state is a set of NFA
states -- a DNF of obligations for the rest of the trace.  From the initial state ``{{φ}}``
only reachable states are built.  The transition function of a DFA state D is one
multi-terminal BDD: ``⋁_{c ∈ D} ⋀_{ψ ∈ c} ∂(ψ)``, whose terminals are the successor DFA
states, so a state is expanded in time proportional to the atoms it actually reads, never
to the 2^|atoms| letters.  D accepts iff some c ∈ D has ∂(ψ, ε) for all its ψ.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ldlf import formula as F
from ldlf.atoms import atoms as atoms_of
from ldlf.automata.bdd import MTBDD
from ldlf.automata.flat import Flat, from_diagrams
from ldlf.automata.search import Discovery
from ldlf.delta import (
    DNF,
    DNF_FALSE,
    DNF_TRUE,
    Delta,
    dnf_and,
    dnf_or,
    prepare,
    successor_dnf,
)
from ldlf.errors import StateLimitError
from ldlf.implication import Implication
from ldlf.printer import short_text
from ldlf.traversal import fold

__all__ = ["SymbolicLetters", "explore"]


class SymbolicLetters:
    """The letter algebra of ∂ as MTBDDs with DNF terminals (see :mod:`ldlf.delta`)."""

    def __init__(
        self, mgr: MTBDD, index: Mapping[str, int], implication: Implication | None = None
    ) -> None:
        self.mgr = mgr
        self.index = index
        self._implication = implication
        self._reduce = implication.reduce if implication is not None else (lambda d: d)
        self._reduced: dict[DNF, DNF] = {}
        self._unions: dict[tuple[DNF, DNF], DNF] = {}
        self._false = mgr.leaf(DNF_FALSE)
        self._true = mgr.leaf(DNF_TRUE)
        self._and: dict[tuple[int, int], int] = {}
        self._or: dict[tuple[int, int], int] = {}
        self._letters: dict[F.Node, int] = {}

    def false(self) -> int:
        """The diagram of the constant false (no successor on any letter)."""
        return self._false

    def true(self) -> int:
        """The diagram of the constant true (accepting on every letter)."""
        return self._true

    def successor(self, f: F.Formula) -> int:
        """On every letter: the obligation ``f`` for the rest of the trace."""
        # reduced like every other terminal: then every terminal of every diagram is
        # reduced (∧ reduces its results, ∨ of reduced DNFs is reduced), and a state's
        # successors need no reduction of their own
        return self.mgr.leaf(self.canonical(successor_dnf(f)))

    def and_(self, a: int, b: int) -> int:
        """The pointwise conjunction of two diagrams."""
        if a == self._false or b == self._false:
            return self._false
        if a == self._true:
            return b
        if b == self._true:
            return a
        return self.mgr.apply(self._leaf_and, min(a, b), max(a, b), self._and)

    def or_(self, a: int, b: int) -> int:
        """The pointwise disjunction of two diagrams."""
        if a == self._false:
            return b
        if b == self._false:
            return a
        return self.mgr.apply(self._leaf_or, min(a, b), max(a, b), self._or)

    def canonical(self, d: DNF) -> DNF:
        """The reduced form of a DNF (cached)."""
        r = self._reduced.get(d)
        if r is None:
            r = self._reduce(d)
            self._reduced[d] = r
        return r

    def _leaf_and(self, a: DNF, b: DNF) -> DNF:
        # terminals are kept reduced, so equal obligations share one terminal and the
        # diagrams stay as small as the automaton they describe
        return self.canonical(dnf_and(a, b))

    def _leaf_or(self, a: DNF, b: DNF) -> DNF:
        # both operands are reduced already: only pairs across them need comparing
        if self._implication is None:
            return dnf_or(a, b)
        key = (a, b)
        r = self._unions.get(key)
        if r is None:
            r = self._implication.union(a, b)
            self._unions[key] = r
        return r

    def letter(self, p: F.Prop) -> int:
        """The diagram true on the letters that satisfy ``p`` and false elsewhere."""

        def build(n: F.Node, k: Sequence[int]) -> int:
            match n:
                case F.PAtom():
                    return self.mgr.node(self.index[n.name], self._false, self._true)
                case F.PTrue():
                    return self._true
                case F.PFalse():
                    return self._false
                case F.PNot():
                    return self.mgr.map_leaves(_negate_bool, k[0], {})
                case F.PAnd():
                    acc = k[0]
                    for x in k[1:]:
                        acc = self.and_(acc, x)
                    return acc
                case _:
                    acc = k[0]
                    for x in k[1:]:
                        acc = self.or_(acc, x)
                    return acc

        return fold(p, build, self._letters)


def _depth(n: F.Node, k: Sequence[int]) -> int:
    return 1 + max(k, default=0)


def _negate_bool(v: DNF) -> DNF:
    return DNF_FALSE if v else DNF_TRUE


def explore(
    formula: F.Formula,
    *,
    max_states: int | None = None,
    atoms: Sequence[str] | None = None,
    prepared: bool = False,
    label: str | None = None,
    index: Mapping[str, int] | None = None,
) -> Flat:
    """Determinise LDLf2NFA of ``formula`` on the fly from its initial state.

    Args:
        formula: any LTLf/LDLf formula.
        max_states: stop with :class:`ldlf.StateLimitError` when more DFA states are reached.
        atoms: the alphabet (sorted); defaults to the formula's own atoms.
        prepared: ``formula`` is already the output of :func:`ldlf.delta.prepare`.
        label: how error messages name the formula (default: its text).
        index: ``atoms`` by position, when the caller already has it.

    Returns:
        The reachable automaton (not minimised), state 0 initial, variables numbered by
        the position of their atom in ``atoms``.

    Raises:
        StateLimitError: the state limit was exceeded (an :class:`ldlf.AutomatonError`).
    """
    f = formula if prepared else prepare(formula)
    names = tuple(sorted(atoms_of(f))) if atoms is None else tuple(atoms)
    mgr = MTBDD(len(names))
    implication = Implication()
    # the caller's index of ``atoms`` when given: the operands of one compilation share it
    # (built per operand, a conjunction of n atoms cost n^2)
    alg = SymbolicLetters(
        mgr, {a: i for i, a in enumerate(names)} if index is None else index, implication
    )
    delta = Delta(alg)
    init = alg.canonical(successor_dnf(f))
    label_text = label or short_text(formula)
    found: Discovery[DNF] = Discovery(
        init,
        max_states,
        lambda: StateLimitError(
            f"expected at most {max_states} states, but the construction of "
            f"{label_text} reached more"
        ),
    )
    raw_roots: list[int] = []
    accepting: list[bool] = []
    conj: dict[frozenset[F.Formula], int] = {}  # a conjunction's diagram
    empty: dict[frozenset[F.Formula], bool] = {}  # does it hold on the empty trace?
    depths: dict[F.Node, int] = {}
    visited: set[int] = set()
    for _, state in found:
        root = alg.false()
        accepts = False
        for c in state:
            node = conj.get(c)
            if node is None:
                node = alg.true()
                # outermost obligations first: the ∂ of an inner one is mostly part of the
                # ∂ of an outer one and is absorbed there, while in another order the
                # partial conjunctions can grow exponentially (G(q | F(q | F …)))
                for psi in sorted(c, key=lambda g: (-fold(g, _depth, depths), g.sort_key)):
                    node = alg.and_(node, delta(psi))
                conj[c] = node
                empty[c] = all(delta.accepts_empty(psi) for psi in c)
            root = alg.or_(root, node)
            accepts = accepts or empty[c]
        raw_roots.append(root)
        accepting.append(accepts)
        for leaf in mgr.new_leaves(root, visited):
            found.number(mgr.value[leaf])  # already reduced: the successor state itself
    return from_diagrams(mgr, raw_roots, accepting, 0, found.ids.__getitem__)
