"""On-the-fly determinisation of LDLf2NFA with symbolic transitions.

An NFA state is a set of NNF formulas (their conjunction); a DFA state is a set of NFA
states -- a DNF of obligations for the rest of the trace.  From the initial state ``{{φ}}``
only reachable states are built.  The transition function of a DFA state D is one
multi-terminal BDD: ``⋁_{c ∈ D} ⋀_{ψ ∈ c} ∂(ψ)``, whose terminals are the successor DFA
states, so a state is expanded in time proportional to the atoms it actually reads, never
to the 2^|atoms| letters.  D accepts iff some c ∈ D has ∂(ψ, ε) for all its ψ.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from automata.bdd import MTBDD
from ldlf import formula as F
from ldlf.atoms import atoms as atoms_of
from ldlf.delta import DNF, DNF_FALSE, DNF_TRUE, Delta, dnf_and, dnf_or, successor_dnf
from ldlf.errors import AutomatonError
from ldlf.nnf import to_nnf
from ldlf.translate import to_ldlf
from ldlf.traversal import fold_keyed

__all__ = ["SymbolicLetters", "Explored", "explore", "core"]


class SymbolicLetters:
    """The letter algebra of ∂ as MTBDDs with DNF terminals (see :mod:`ldlf.delta`)."""

    def __init__(self, mgr: MTBDD, index: dict[str, int]) -> None:
        self.mgr = mgr
        self.index = index
        self._false = mgr.leaf(DNF_FALSE)
        self._true = mgr.leaf(DNF_TRUE)
        self._and: dict[tuple[int, int], int] = {}
        self._or: dict[tuple[int, int], int] = {}
        self._letters: dict[F.Node, int] = {}

    def false(self) -> int:
        return self._false

    def true(self) -> int:
        return self._true

    def successor(self, f: F.Formula) -> int:
        return self.mgr.leaf(successor_dnf(f))

    def and_(self, a: int, b: int) -> int:
        if a == self._false or b == self._false:
            return self._false
        if a == self._true:
            return b
        if b == self._true:
            return a
        return self.mgr.apply(dnf_and, min(a, b), max(a, b), self._and)

    def or_(self, a: int, b: int) -> int:
        if a == self._false:
            return b
        if b == self._false:
            return a
        return self.mgr.apply(dnf_or, min(a, b), max(a, b), self._or)

    def letter(self, p: F.Prop) -> int:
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

        return fold_keyed(p, lambda n: n, lambda n: n.children, build, self._letters)


def _negate_bool(v: DNF) -> DNF:
    return DNF_FALSE if v else DNF_TRUE


@dataclass(frozen=True)
class Explored:
    """The reachable part of the determinised NFA, before minimisation.

    ``roots[i]`` is the transition diagram of state i in ``mgr``; its terminal values are
    state numbers.  State 0 is initial.
    """

    atoms: tuple[str, ...]
    mgr: MTBDD
    roots: tuple[int, ...]
    accepting: tuple[bool, ...]


def core(formula: F.Formula) -> F.Formula:
    """The input of ∂: core LDLf in negation normal form."""
    return to_nnf(to_ldlf(formula))


def explore(formula: F.Formula, *, max_states: int | None = None,
            atoms: Sequence[str] | None = None) -> Explored:
    """Determinise LDLf2NFA of ``formula`` on the fly from its initial state.

    Args:
        formula: any LTLf/LDLf formula.
        max_states: stop with :class:`AutomatonError` when more DFA states are reached.
        atoms: the alphabet (sorted); defaults to the formula's own atoms.

    Raises:
        AutomatonError: the state limit was exceeded.
    """
    f = core(formula)
    names = tuple(sorted(atoms_of(f))) if atoms is None else tuple(atoms)
    mgr = MTBDD(len(names))
    alg = SymbolicLetters(mgr, {a: i for i, a in enumerate(names)})
    delta = Delta(alg)
    init = successor_dnf(f)
    order: list[DNF] = [init]
    number: dict[DNF, int] = {init: 0}
    raw_roots: list[int] = []
    accepting: list[bool] = []
    conj: dict[frozenset[F.Formula], int] = {}
    while len(raw_roots) < len(order):
        state = order[len(raw_roots)]
        root = alg.false()
        for c in state:
            node = conj.get(c)
            if node is None:
                node = alg.true()
                for psi in c:
                    node = alg.and_(node, delta(psi))
                conj[c] = node
            root = alg.or_(root, node)
        raw_roots.append(root)
        accepting.append(any(all(delta.accepts_empty(psi) for psi in c) for c in state))
        for leaf in mgr.leaves(root):
            succ = mgr.value[leaf]
            if succ not in number:
                if max_states is not None and len(order) >= max_states:
                    raise AutomatonError(
                        f"expected at most {max_states} states, but the construction of "
                        f"{_short(formula)} reached more (raise --max-states)")
                number[succ] = len(order)
                order.append(succ)
    memo: dict[int, int] = {}
    roots = tuple(mgr.map_leaves(number.__getitem__, r, memo) for r in raw_roots)
    return Explored(names, mgr, roots, tuple(accepting))


def _short(f: F.Formula, limit: int = 60) -> str:
    text = str(f)
    return text if len(text) <= limit else text[: limit - 1] + "…"

