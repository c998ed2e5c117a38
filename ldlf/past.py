"""Which reading a formula has: pure-past LTL (PPLTL) or LTLf/LDLf.

The rule (README, "Semantics, stated"): a formula that contains a past operator (``Y``,
``WY``, ``O``, ``H``, ``S``, ``T``) or ``start`` is a PPLTL formula; all of it, its atoms
included, is read at the position being evaluated, and a trace is accepted when the formula
holds at its last position.  A formula without one keeps the LTLf/LDLf reading (atoms at
position 0).  A formula with both past and future operators (``X WX F G U R W M <ρ> [ρ]``,
``last``, ``end``) is rejected: the parser reports it at the offending operator, and
:func:`reading` raises :class:`~ldlf.errors.MixedReadingError` for formulas built through the
factory.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

from ldlf import formula as F
from ldlf.errors import MixedReadingError
from ldlf.printer import short_text
from ldlf.traversal import fold

__all__ = ["Reading", "reading", "is_past"]

Reading = Literal["past", "future", "propositional"]

_FUTURE: tuple[type[F.Node], ...] = (
    F.Next,
    F.WeakNext,
    F.Eventually,
    F.Always,
    F.Until,
    F.Release,
    F.WeakUntil,
    F.StrongRelease,
    F.Diamond,
    F.Box,
    F.Last,
    F.End,
    F.FMark,
    F.TMark,
)

# (has a past operator, has a future operator) per node, combined bottom-up
_Kinds = tuple[bool, bool]


def _kinds(n: F.Node, kids: Sequence[_Kinds]) -> _Kinds:
    past = isinstance(n, F.PAST_TYPES) or any(k[0] for k in kids)
    future = isinstance(n, _FUTURE) or any(k[1] for k in kids)
    return past, future


def reading(f: F.Formula) -> Reading:
    """``"past"`` (PPLTL), ``"future"`` (LTLf/LDLf) or ``"propositional"`` (neither: read at 0).

    Raises:
        MixedReadingError: ``f`` has both past and future operators.

    Example:
        >>> from ldlf import parse
        >>> reading(parse("Y true & b")), reading(parse("F b")), reading(parse("b"))
        ('past', 'future', 'propositional')
    """
    past, future = fold(f, _kinds)
    if past and future:
        raise MixedReadingError(
            "expected a pure-past or a future formula, found both past and future operators "
            f"in {short_text(f)!r}: a formula with a past operator is read at the current "
            "position, one without at position 0"
        )
    return "past" if past else "future" if future else "propositional"


def is_past(f: F.Formula) -> bool:
    """Whether ``f`` is a PPLTL formula (has a past operator or ``start``).

    Raises:
        MixedReadingError: ``f`` mixes past and future operators.
    """
    return reading(f) == "past"
