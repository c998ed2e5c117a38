"""Negation normal form, for LTLf and LDLf alike.

Negations are pushed inwards through the duals (¬X = WX¬, ¬F = G¬, ¬U = R with negated
arguments, ¬W = M, ¬<ρ>φ = [ρ]¬φ, ...) and into the tests of regular expressions, until
they rest on atoms only.  A formula in core LDLf (as produced by :func:`~ldlf.to_ldlf`)
therefore has no negation at all in NNF: this is the input of the ∂ function.

Pure-past formulas (PPLTL) have their own duals: ¬Y = WY¬, ¬O = H¬, ¬(φ S ψ) = ¬φ T ¬ψ,
¬start = Y tt; and since every position of the past reading carries a letter (or is the
empty trace's, where ``true`` holds too), ¬true is ``ff`` there, not ``end``.

Letters (the propositional steps of regexes) are left as they are: negation inside a letter
is ordinary Boolean negation over one interpretation and needs no normal form.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from ldlf import formula as F
from ldlf.formula import FACTORY as M
from ldlf.past import reading
from ldlf.traversal import fold_keyed

__all__ = ["to_nnf"]

Item = tuple[F.Node, bool]  # (node, positive?)

_SELF_DUAL_FREE = (F.TT, F.FF, F.PropTrue, F.PropFalse, F.Last, F.End, F.Atom)


def _children(item: Item) -> Sequence[Item]:
    n, pos = item
    match n:
        case F.Not():
            return [(n.arg, not pos)]
        case F.And() | F.Or():
            return [(c, pos) for c in n.args]
        case F.Implies():
            return [(n.left, not pos), (n.right, pos)]
        case F.Equiv():
            return [(n.left, True), (n.right, True), (n.left, False), (n.right, False)]
        case (
            F.Next()
            | F.WeakNext()
            | F.Eventually()
            | F.Always()
            | F.Until()
            | F.Release()
            | F.WeakUntil()
            | F.StrongRelease()
            | F.Yesterday()
            | F.WeakYesterday()
            | F.Once()
            | F.Historically()
            | F.Since()
            | F.Trigger()
        ):
            return [(c, pos) for c in n.args]
        case F.Diamond() | F.Box():
            return [(n.regex, True), (n.arg, pos)]
        case F.RTest():
            return [(n.arg, True)]
        case F.RSeq() | F.RUnion() | F.RStar():
            return [(c, True) for c in n.args]
        case F.FMark() | F.TMark():
            if not pos:
                raise ValueError("expected no negation above an auxiliary F/T mark")
            return [(n.arg, True)]
        case _:
            return []


_DUAL: dict[type[F.Node], tuple[Callable[..., F.Formula], Callable[..., F.Formula]]] = {
    F.Next: (M.next, M.weak_next),
    F.WeakNext: (M.weak_next, M.next),
    F.Eventually: (M.eventually, M.always),
    F.Always: (M.always, M.eventually),
    F.Until: (M.until, M.release),
    F.Release: (M.release, M.until),
    F.WeakUntil: (M.weak_until, M.strong_release),
    F.StrongRelease: (M.strong_release, M.weak_until),
    F.Diamond: (M.diamond, M.box),
    F.Box: (M.box, M.diamond),
    F.Yesterday: (M.yesterday, M.weak_yesterday),
    F.WeakYesterday: (M.weak_yesterday, M.yesterday),
    F.Once: (M.once, M.historically),
    F.Historically: (M.historically, M.once),
    F.Since: (M.since, M.trigger),
    F.Trigger: (M.trigger, M.since),
}


def _combine_past(item: Item, k: Sequence[Any]) -> Any:
    n, pos = item
    if not pos and isinstance(n, F.PropTrue):  # read at a position: ¬true never holds
        return M.ff()
    return _combine(item, k)


# The fold's results are formulas, regexes or letters, each where the factory expects it.
def _combine(item: Item, k: Sequence[Any]) -> Any:
    n, pos = item
    cls = type(n)
    if cls in _DUAL:
        build = _DUAL[cls][0 if pos else 1]
        return build(*k)
    match n:
        case F.Not():
            return k[0]
        case F.And():
            return M.and_(*k) if pos else M.or_(*k)
        case F.Or():
            return M.or_(*k) if pos else M.and_(*k)
        case F.Implies():
            return M.or_(k[0], k[1]) if pos else M.and_(k[0], k[1])
        case F.Equiv():
            a, b, na, nb = k
            if pos:
                return M.and_(M.or_(na, b), M.or_(a, nb))
            return M.or_(M.and_(a, nb), M.and_(na, b))
        case F.TT():
            return n if pos else M.ff()
        case F.FF():
            return n if pos else M.tt()
        case F.PropTrue():  # ¬true holds exactly at the end
            return n if pos else M.end()
        case F.PropFalse():
            return n if pos else M.tt()
        case F.End():  # ¬end: there is a current letter
            return n if pos else M.prop_true()
        case F.Last():  # ¬last: at the end, or a next position exists
            return n if pos else M.or_(M.end(), M.next(M.prop_true()))
        case F.Start():  # ¬start: there is a previous position
            return n if pos else M.yesterday(M.tt())
        case F.Atom():
            return n if pos else M.make(F.Not, n)
        case _:  # regexes and marks rebuilt on their operands; letters stay as they are
            return M.rebuild(n, list(k)) if k else n


def to_nnf(f: F.Formula) -> F.Formula:
    """Negation normal form of ``f`` (negations only on atoms; none at all in core LDLf).

    Raises:
        MixedReadingError: ``f`` (built through the factory) mixes past and future operators.

    Example:
        >>> from ldlf import parse, to_str
        >>> to_str(to_nnf(parse("!(a U b)"))), to_str(to_nnf(parse("!(a S Y b)")))
        ('!a R !b', '!a T WY !b')
    """
    root: Item = (f, True)
    combine = _combine_past if reading(f) == "past" else _combine
    return fold_keyed(root, lambda it: it, _children, combine, {})
