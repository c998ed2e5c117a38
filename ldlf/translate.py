"""LTLf → LDLf: the standard translation of De Giacomo & Vardi (IJCAI 2013, Sect. 3).

Every LTLf operator becomes its LDLf definition; the ``¬end`` / ``end`` conjuncts keep LTLf
sub-formulas on real positions of the trace::

    p        = <p>tt                      true  = <true>tt      false = ff
    X φ      = <true>(φ ∧ ¬end)           WX φ  = [true](φ ∨ end)
    F φ      = <true*>(φ ∧ ¬end)          G φ   = [true*](φ ∨ end)
    φ U ψ    = <(φ?; true)*>(ψ ∧ ¬end)    φ R ψ = [((¬φ)?; true)*](ψ ∨ end)
    φ W ψ    = φ U ψ ∨ G φ                φ M ψ = ψ U (φ ∧ ψ)
    last     = <true>end                  end   = [true]ff          ¬end = <true>tt
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ldlf import formula as F
from ldlf.errors import LdlfError
from ldlf.formula import FACTORY as M
from ldlf.past import reading
from ldlf.printer import short_text
from ldlf.traversal import fold

__all__ = ["to_ldlf"]


def _true_step() -> F.Regex:
    return M.rprop(M.ptrue())


def _end() -> F.Formula:
    return M.box(_true_step(), M.ff())


def _not_end() -> F.Formula:
    return M.diamond(_true_step(), M.tt())


def _until(a: F.Formula, b: F.Formula) -> F.Formula:
    return M.diamond(M.rstar(M.rseq(M.rtest(a), _true_step())), M.and_(b, _not_end()))


def _always(a: F.Formula) -> F.Formula:
    return M.box(M.rstar(_true_step()), M.or_(a, _end()))


# The fold's results are formulas, regexes or letters, each where the factory expects it.
def _translate(n: F.Node, k: Sequence[Any]) -> Any:
    match n:
        case F.Atom():
            return M.diamond(M.rprop(M.patom(n.name)), M.tt())
        case F.PropTrue():
            return M.diamond(_true_step(), M.tt())
        case F.PropFalse():
            return M.ff()
        case F.Last():
            return M.diamond(_true_step(), _end())
        case F.End():
            return _end()
        case F.Implies():
            return M.or_(M.not_(k[0]), k[1])
        case F.Equiv():
            return M.and_(M.or_(M.not_(k[0]), k[1]), M.or_(M.not_(k[1]), k[0]))
        case F.Next():
            return M.diamond(_true_step(), M.and_(k[0], _not_end()))
        case F.WeakNext():
            return M.box(_true_step(), M.or_(k[0], _end()))
        case F.Eventually():
            return M.diamond(M.rstar(_true_step()), M.and_(k[0], _not_end()))
        case F.Always():
            return _always(k[0])
        case F.Until():
            return _until(k[0], k[1])
        case F.Release():
            return M.box(M.rstar(M.rseq(M.rtest(M.not_(k[0])), _true_step())), M.or_(k[1], _end()))
        case F.WeakUntil():
            return M.or_(_until(k[0], k[1]), _always(k[0]))
        case F.StrongRelease():
            return _until(k[1], M.and_(k[0], k[1]))
        case _:  # core LDLf already: rebuilt on the translated operands
            return M.rebuild(n, list(k)) if k else n


def to_ldlf(f: F.Formula) -> F.Formula:
    """Translate the LTLf sugar of ``f`` into core LDLf (``tt ff ∧ ∨ ¬ <ρ> [ρ]``).

    Raises:
        LdlfError: ``f`` is a pure-past (PPLTL) formula: it is read at the last position,
            which LDLf cannot express; :func:`ldlf.automata.compile` builds its DFA directly.

    Example:
        >>> from ldlf import parse, to_str
        >>> to_str(to_ldlf(parse("F a")))
        '<true*>(<a>tt & <true>tt)'
    """
    if reading(f) == "past":
        raise LdlfError(
            f"expected an LTLf/LDLf formula, found the pure-past formula {short_text(f)!r}: it "
            "has no LDLf translation (compile it with ldlf.automata.compile)"
        )
    return fold(f, _translate)
