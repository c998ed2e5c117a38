"""The formula tree: immutable, interned (hash-consed) nodes for LTLf, LDLf, regexes and letters.

Three families of nodes, kept apart by type:

* :class:`Formula` -- the logical level: atoms, the constants ``true``/``false``/``tt``/``ff``/
  ``last``/``end``/``start``, the logical connectives, the LTLf operators (sugar over LDLf),
  the LDLf modalities ``<ρ>φ`` / ``[ρ]φ`` and the pure-past operators (``Y WY O H S T``).
  At this level an atom ``p`` means ``<p>tt`` (in a pure-past formula: ``p`` holds now).
* :class:`Prop` -- propositional formulas over one letter, the steps of regular expressions.
* :class:`Regex` -- regular expressions over letters and tests.

Every node is built through :data:`FACTORY` (an explicit :class:`NodeFactory`), so two equal
formulas are the same object: equality is identity and hashing is O(1).  The interning table
holds its nodes weakly, so it never needs to be reset and is invisible to the semantics.
n-ary ``And``/``Or`` (and their letter-level twins, and regex union) are flattened, deduplicated
and sorted by a deterministic structural key, and the neutral/absorbing logical constants
``tt``/``ff`` are folded, so these constructors already perform the light, meaning-preserving
simplifications that keep the tree canonical.
"""

from __future__ import annotations

import hashlib
import weakref
from collections.abc import Iterable, Sequence
from typing import Any, ClassVar

from ldlf.source import SURROGATE

__all__ = [
    "Node",
    "Formula",
    "Prop",
    "Regex",
    "Atom",
    "PropTrue",
    "PropFalse",
    "TT",
    "FF",
    "Last",
    "End",
    "Not",
    "And",
    "Or",
    "Implies",
    "Equiv",
    "Next",
    "WeakNext",
    "Eventually",
    "Always",
    "Until",
    "Release",
    "WeakUntil",
    "StrongRelease",
    "Yesterday",
    "WeakYesterday",
    "Once",
    "Historically",
    "Since",
    "Trigger",
    "Start",
    "PAST_TYPES",
    "Diamond",
    "Box",
    "FMark",
    "TMark",
    "PAtom",
    "PTrue",
    "PFalse",
    "PNot",
    "PAnd",
    "POr",
    "RProp",
    "RTest",
    "RSeq",
    "RUnion",
    "RStar",
    "NodeFactory",
    "FACTORY",
]


class Node:
    """Base of every interned node.  Do not instantiate directly: use the factory functions."""

    __slots__ = ("args", "_key", "__weakref__")
    args: tuple[Any, ...]
    _key: tuple[int, str, bytes]
    #: rank used first when ordering operands of commutative operators
    RANK: ClassVar[int] = 50

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"{type(self).__name__} nodes are immutable")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"{type(self).__name__} nodes are immutable")

    @property
    def children(self) -> tuple[Node, ...]:
        """The sub-nodes (formulas, regexes, letters), in order."""
        return tuple(a for a in self.args if isinstance(a, Node))

    @property
    def sort_key(self) -> tuple[int, str, bytes]:
        """Deterministic structural key (same in every process) used to order operands."""
        return self._key

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        # Pickle through the (iterative) printer and parser, so deep formulas never hit the
        # recursion limit of pickle and the unpickled node is interned again.
        from ldlf.printer import to_str
        from ldlf.reader import _unpickle

        return (_unpickle, (type(self).__name__, to_str(self)))

    def __repr__(self) -> str:
        from ldlf.printer import to_str

        return f"{type(self).__name__}({to_str(self)!r})"

    def __str__(self) -> str:
        from ldlf.printer import to_str

        return to_str(self)

    def __lt__(self, other: Node) -> bool:
        return self._key < other._key


class Formula(Node):
    """A formula of the logical level (LTLf and LDLf)."""

    __slots__ = ()


class Prop(Node):
    """A propositional formula over one letter (a step of a regular expression)."""

    __slots__ = ()


class Regex(Node):
    """A regular expression over letters and tests."""

    __slots__ = ()


# --- logical level -------------------------------------------------------------------------
class Atom(Formula):
    """An atomic proposition ``p``; at the logical level it means ``<p>tt``."""

    __slots__ = ()
    RANK = 0

    @property
    def name(self) -> str:
        """The atom's name."""
        return self.args[0]


class PropTrue(Formula):
    """``true``: some letter is there (the trace has not ended); means ``<true>tt``."""

    __slots__ = ()
    RANK = 1


class PropFalse(Formula):
    """``false``: means ``<false>tt``, equivalent to ``ff``."""

    __slots__ = ()
    RANK = 1


class TT(Formula):
    """``tt``: logical truth (also on the empty trace)."""

    __slots__ = ()
    RANK = 1


class FF(Formula):
    """``ff``: logical falsity."""

    __slots__ = ()
    RANK = 1


class Last(Formula):
    """``last``: the current position is the last one (``<true>end``)."""

    __slots__ = ()
    RANK = 1


class End(Formula):
    """``end``: the trace is over (``[true]ff``)."""

    __slots__ = ()
    RANK = 1


class _Unary(Formula):
    __slots__ = ()

    @property
    def arg(self) -> Formula:
        return self.args[0]


class _Binary(Formula):
    __slots__ = ()

    @property
    def left(self) -> Formula:
        return self.args[0]

    @property
    def right(self) -> Formula:
        return self.args[1]


class Not(_Unary):
    """Logical negation."""

    __slots__ = ()
    RANK = 2


class And(Formula):
    """n-ary logical conjunction (operands canonically ordered, at least two)."""

    __slots__ = ()
    RANK = 10


class Or(Formula):
    """n-ary logical disjunction (operands canonically ordered, at least two)."""

    __slots__ = ()
    RANK = 11


class Implies(_Binary):
    """Implication ``φ -> ψ`` (sugar: ``!φ | ψ``)."""

    __slots__ = ()
    RANK = 12


class Equiv(_Binary):
    """Equivalence ``φ <-> ψ``."""

    __slots__ = ()
    RANK = 13


class Next(_Unary):
    """Strong next ``X φ``: there is a next position and φ holds there."""

    __slots__ = ()
    RANK = 20


class WeakNext(_Unary):
    """Weak next ``WX φ``: if there is a next position, φ holds there."""

    __slots__ = ()
    RANK = 21


class Eventually(_Unary):
    """``F φ``: φ holds at some position from here on."""

    __slots__ = ()
    RANK = 22


class Always(_Unary):
    """``G φ``: φ holds at every position from here on."""

    __slots__ = ()
    RANK = 23


class Until(_Binary):
    """``φ U ψ``: ψ holds at some position and φ at every position before it."""

    __slots__ = ()
    RANK = 24


class Release(_Binary):
    """``φ R ψ``: the dual of until, ``!(!φ U !ψ)``."""

    __slots__ = ()
    RANK = 25


class WeakUntil(_Binary):
    """``φ W ψ``: ``φ U ψ`` or ``G φ``."""

    __slots__ = ()
    RANK = 26


class StrongRelease(_Binary):
    """``φ M ψ``: ``φ R ψ`` and φ holds at some position."""

    __slots__ = ()
    RANK = 27


# --- pure-past LTL (PPLTL) ------------------------------------------------------------------
# The past duals of the LTLf operators.  A formula with any of them is read at the position
# being evaluated (see :mod:`ldlf.past`), not at position 0.
class Yesterday(_Unary):
    """Strong yesterday ``Y φ``: there is a previous position and φ holds there."""

    __slots__ = ()
    RANK = 32


class WeakYesterday(_Unary):
    """Weak yesterday ``WY φ``: if there is a previous position, φ holds there."""

    __slots__ = ()
    RANK = 33


class Once(_Unary):
    """``O φ``: φ held at some position up to now (the past dual of ``F``)."""

    __slots__ = ()
    RANK = 34


class Historically(_Unary):
    """``H φ``: φ held at every position up to now (the past dual of ``G``)."""

    __slots__ = ()
    RANK = 35


class Since(_Binary):
    """``φ S ψ``: ψ held at some position up to now, and φ at every position after it."""

    __slots__ = ()
    RANK = 36


class Trigger(_Binary):
    """``φ T ψ`` (past release, "triggered"): ψ held back to the last position where φ held.

    ψ held at every position up to now back to and including the last position where φ
    held, or at every position if φ never held (the dual of ``S``: ``¬(¬φ S ¬ψ)``).
    """

    __slots__ = ()
    RANK = 37


class Start(Formula):
    """``start``: there is no previous position (``WY ff``)."""

    __slots__ = ()
    RANK = 1


#: the node types that make a formula pure-past
PAST_TYPES: tuple[type[Formula], ...] = (
    Yesterday,
    WeakYesterday,
    Once,
    Historically,
    Since,
    Trigger,
    Start,
)


class _Modal(Formula):
    __slots__ = ()

    @property
    def regex(self) -> Regex:
        return self.args[0]

    @property
    def arg(self) -> Formula:
        return self.args[1]


class Diamond(_Modal):
    """``<ρ>φ``: some ρ-path from here ends where φ holds."""

    __slots__ = ()
    RANK = 30


class Box(_Modal):
    """``[ρ]φ``: every ρ-path from here ends where φ holds."""

    __slots__ = ()
    RANK = 31


class FMark(_Unary):
    """The auxiliary ``F_ψ`` of LDLf2NFA (∂ = false, E(F_ψ) = ψ); never produced by the parser."""

    __slots__ = ()
    RANK = 40


class TMark(_Unary):
    """The auxiliary ``T_ψ`` of LDLf2NFA (∂ = true, E(T_ψ) = ψ); never produced by the parser."""

    __slots__ = ()
    RANK = 41


# --- letter level --------------------------------------------------------------------------
class PAtom(Prop):
    """A letter-level atom: true in the letters that contain it."""

    __slots__ = ()
    RANK = 0

    @property
    def name(self) -> str:
        """The atom's name."""
        return self.args[0]


class PTrue(Prop):
    """``true`` at the letter level: every letter."""

    __slots__ = ()
    RANK = 1


class PFalse(Prop):
    """``false`` at the letter level: no letter."""

    __slots__ = ()
    RANK = 1


class PNot(Prop):
    """Negation of a letter formula."""

    __slots__ = ()
    RANK = 2

    @property
    def arg(self) -> Prop:
        """The negated letter formula."""
        return self.args[0]


class PAnd(Prop):
    """n-ary conjunction of letter formulas (canonically ordered, at least two)."""

    __slots__ = ()
    RANK = 10


class POr(Prop):
    """n-ary disjunction of letter formulas (canonically ordered, at least two)."""

    __slots__ = ()
    RANK = 11


# --- regexes -------------------------------------------------------------------------------
class RProp(Regex):
    """One step reading a letter that satisfies a propositional formula."""

    __slots__ = ()
    RANK = 0

    @property
    def prop(self) -> Prop:
        """The letter formula the step reads."""
        return self.args[0]


class RTest(Regex):
    """A test ``φ?``: stays in place if φ holds."""

    __slots__ = ()
    RANK = 1

    @property
    def arg(self) -> Formula:
        """The formula tested."""
        return self.args[0]


class RSeq(Regex):
    """Sequence ``ρ1 ; … ; ρn`` (n ≥ 2, flattened)."""

    __slots__ = ()
    RANK = 2


class RUnion(Regex):
    """Choice ``ρ1 + … + ρn`` (n ≥ 2, flattened, deduplicated, canonically ordered)."""

    __slots__ = ()
    RANK = 3


class RStar(Regex):
    """Kleene star ``ρ*``."""

    __slots__ = ()
    RANK = 4

    @property
    def arg(self) -> Regex:
        """The repeated regex."""
        return self.args[0]


def _digest(cls: type[Node], args: tuple[Any, ...]) -> bytes:
    h = hashlib.blake2b(cls.__name__.encode(), digest_size=10)
    for a in args:
        if isinstance(a, Node):
            h.update(a._key[2])
        else:
            h.update(b"\x00" + str(a).encode() + b"\x00")
    return h.digest()


class NodeFactory:
    """The one place where nodes are created: it interns them, so equal means identical.

    The table is a weak-value dictionary: nodes nobody references disappear from it, so it
    carries no state that could change a result.
    """

    def __init__(self) -> None:
        self._table: weakref.WeakValueDictionary[tuple[Any, ...], Node] = (
            weakref.WeakValueDictionary()
        )

    def make(self, cls: type[Node], *args: Any) -> Any:
        """Return the unique node ``cls(*args)`` (args already canonical)."""
        key = (cls, *args)
        node = self._table.get(key)
        if node is None:
            node = object.__new__(cls)
            object.__setattr__(node, "args", args)
            name = args[0] if args and isinstance(args[0], str) else ""
            object.__setattr__(node, "_key", (cls.RANK, name, _digest(cls, args)))
            self._table[key] = node
        return node

    def __len__(self) -> int:
        return len(self._table)

    def rebuild(self, node: Node, args: Sequence[Any]) -> Any:
        """``node`` with its children replaced by ``args``, built canonically.

        Example:
            >>> f = FACTORY.and_(FACTORY.atom("b"), FACTORY.atom("a"))
            >>> str(f), str(FACTORY.rebuild(f, [FACTORY.atom("c"), FACTORY.tt()]))
            ('a & b', 'c')
        """
        builder = _BUILDERS.get(type(node))
        if builder is None:  # leaves: atoms, constants
            return node
        return getattr(self, builder)(*args)

    # -- logical level --------------------------------------------------------------------
    def atom(self, name: str) -> Atom:
        """The atom ``name``; raises ValueError on an empty name or one UTF-8 cannot encode."""
        if not isinstance(name, str) or not name:
            raise ValueError(f"expected a non-empty atom name, actually: {name!r}")
        if SURROGATE.search(name):
            raise ValueError(f"expected an atom name of Unicode characters, actually: {name!r}")
        return self.make(Atom, name)

    def tt(self) -> TT:
        """The constant ``tt``."""
        return self.make(TT)

    def ff(self) -> FF:
        """The constant ``ff``."""
        return self.make(FF)

    def prop_true(self) -> PropTrue:
        """The constant ``true``."""
        return self.make(PropTrue)

    def prop_false(self) -> PropFalse:
        """The constant ``false``."""
        return self.make(PropFalse)

    def last(self) -> Last:
        """The constant ``last``."""
        return self.make(Last)

    def end(self) -> End:
        """The constant ``end``."""
        return self.make(End)

    def not_(self, f: Formula) -> Formula:
        """``!f``, with double negations and negated constants folded."""
        if isinstance(f, Not):
            return f.arg
        if isinstance(f, TT):
            return self.ff()
        if isinstance(f, FF):
            return self.tt()
        return self.make(Not, f)

    def and_(self, *fs: Formula) -> Formula:
        """The conjunction of ``fs`` (flattened, deduplicated, ordered; ``tt``/``ff`` folded)."""
        return self._nary(And, TT, FF, fs)

    def or_(self, *fs: Formula) -> Formula:
        """The disjunction of ``fs`` (flattened, deduplicated, ordered; ``tt``/``ff`` folded)."""
        return self._nary(Or, FF, TT, fs)

    def _nary(self, cls: type[Node], unit: type[Node], zero: type[Node], fs: Iterable[Node]) -> Any:
        seen: dict[Node, None] = {}
        stack = list(fs)
        stack.reverse()
        while stack:
            f = stack.pop()
            if isinstance(f, cls):
                stack.extend(reversed(f.args))
            elif isinstance(f, zero):
                return f
            elif not isinstance(f, unit):
                seen[f] = None
        if not seen:
            return self.make(unit)
        if len(seen) == 1:
            return next(iter(seen))
        return self.make(cls, *sorted(seen, key=_sort_key))

    def implies(self, a: Formula, b: Formula) -> Implies:
        """``a -> b``."""
        return self.make(Implies, a, b)

    def equiv(self, a: Formula, b: Formula) -> Equiv:
        """``a <-> b``."""
        return self.make(Equiv, a, b)

    def next(self, f: Formula) -> Next:
        """``X f``."""
        return self.make(Next, f)

    def weak_next(self, f: Formula) -> WeakNext:
        """``WX f``."""
        return self.make(WeakNext, f)

    def eventually(self, f: Formula) -> Eventually:
        """``F f``."""
        return self.make(Eventually, f)

    def always(self, f: Formula) -> Always:
        """``G f``."""
        return self.make(Always, f)

    def until(self, a: Formula, b: Formula) -> Until:
        """``a U b``."""
        return self.make(Until, a, b)

    def release(self, a: Formula, b: Formula) -> Release:
        """``a R b``."""
        return self.make(Release, a, b)

    def weak_until(self, a: Formula, b: Formula) -> WeakUntil:
        """``a W b``."""
        return self.make(WeakUntil, a, b)

    def strong_release(self, a: Formula, b: Formula) -> StrongRelease:
        """``a M b``."""
        return self.make(StrongRelease, a, b)

    def yesterday(self, f: Formula) -> Yesterday:
        """``Y f``."""
        return self.make(Yesterday, f)

    def weak_yesterday(self, f: Formula) -> WeakYesterday:
        """``WY f``."""
        return self.make(WeakYesterday, f)

    def once(self, f: Formula) -> Once:
        """``O f``."""
        return self.make(Once, f)

    def historically(self, f: Formula) -> Historically:
        """``H f``."""
        return self.make(Historically, f)

    def since(self, a: Formula, b: Formula) -> Since:
        """``a S b``."""
        return self.make(Since, a, b)

    def trigger(self, a: Formula, b: Formula) -> Trigger:
        """``a T b`` (past release)."""
        return self.make(Trigger, a, b)

    def start(self) -> Start:
        """``start``."""
        return self.make(Start)

    def diamond(self, r: Regex, f: Formula) -> Formula:
        # <ρ>ff = ff and <false>φ = ff: no path, or a path to nowhere
        """``<r>f``; ``ff`` when ``f`` is ``ff`` or ``r`` is the step ``false``."""
        if isinstance(f, FF) or (isinstance(r, RProp) and isinstance(r.prop, PFalse)):
            return self.ff()
        return self.make(Diamond, r, f)

    def box(self, r: Regex, f: Formula) -> Formula:
        # [ρ]tt = tt and [false]φ = tt: vacuous
        """``[r]f``; ``tt`` when ``f`` is ``tt`` or ``r`` is the step ``false``."""
        if isinstance(f, TT) or (isinstance(r, RProp) and isinstance(r.prop, PFalse)):
            return self.tt()
        return self.make(Box, r, f)

    def fmark(self, f: Formula) -> FMark:
        """The auxiliary mark ``F_f``."""
        return self.make(FMark, f)

    def tmark(self, f: Formula) -> TMark:
        """The auxiliary mark ``T_f``."""
        return self.make(TMark, f)

    # -- letter level ---------------------------------------------------------------------
    def patom(self, name: str) -> PAtom:
        """The letter-level atom ``name``; raises ValueError on an empty name."""
        if not isinstance(name, str) or not name:
            raise ValueError(f"expected a non-empty atom name, actually: {name!r}")
        return self.make(PAtom, name)

    def ptrue(self) -> PTrue:
        """The letter-level ``true``."""
        return self.make(PTrue)

    def pfalse(self) -> PFalse:
        """The letter-level ``false``."""
        return self.make(PFalse)

    def pnot(self, p: Prop) -> Prop:
        """``!p`` at the letter level, with double negations and constants folded."""
        if isinstance(p, PNot):
            return p.arg
        if isinstance(p, PTrue):
            return self.pfalse()
        if isinstance(p, PFalse):
            return self.ptrue()
        return self.make(PNot, p)

    def pand(self, *ps: Prop) -> Prop:
        """The conjunction of letter formulas (flattened, deduplicated, ordered)."""
        return self._nary(PAnd, PTrue, PFalse, ps)

    def por(self, *ps: Prop) -> Prop:
        """The disjunction of letter formulas (flattened, deduplicated, ordered)."""
        return self._nary(POr, PFalse, PTrue, ps)

    # -- regexes --------------------------------------------------------------------------
    def rprop(self, p: Prop) -> RProp:
        """The one-step regex reading a letter that satisfies ``p``."""
        return self.make(RProp, p)

    def rtest(self, f: Formula) -> RTest:
        """The test ``f?``."""
        return self.make(RTest, f)

    def rseq(self, *rs: Regex) -> Regex:
        """The sequence ``r1 ; … ; rn`` (flattened); raises ValueError when empty."""
        items: list[Regex] = []
        for r in rs:
            items.extend(r.args if isinstance(r, RSeq) else (r,))
        if len(items) == 1:
            return items[0]
        if not items:
            raise ValueError("expected at least one regex in a sequence")
        return self.make(RSeq, *items)

    def runion(self, *rs: Regex) -> Regex:
        """The choice ``r1 + … + rn`` (flattened, deduplicated, ordered); ValueError when empty."""
        seen: dict[Regex, None] = {}
        stack = list(reversed(rs))
        while stack:
            r = stack.pop()
            if isinstance(r, RUnion):
                stack.extend(reversed(r.args))
            else:
                seen[r] = None
        if not seen:
            raise ValueError("expected at least one regex in a choice")
        if len(seen) == 1:
            return next(iter(seen))
        return self.make(RUnion, *sorted(seen, key=_sort_key))

    def rstar(self, r: Regex) -> RStar:
        """``r*`` (``r**`` is ``r*``)."""
        if isinstance(r, RStar):
            return r
        return self.make(RStar, r)


_BUILDERS: dict[type[Node], str] = {
    Not: "not_",
    And: "and_",
    Or: "or_",
    Implies: "implies",
    Equiv: "equiv",
    Next: "next",
    WeakNext: "weak_next",
    Eventually: "eventually",
    Always: "always",
    Until: "until",
    Release: "release",
    WeakUntil: "weak_until",
    StrongRelease: "strong_release",
    Yesterday: "yesterday",
    WeakYesterday: "weak_yesterday",
    Once: "once",
    Historically: "historically",
    Since: "since",
    Trigger: "trigger",
    Diamond: "diamond",
    Box: "box",
    FMark: "fmark",
    TMark: "tmark",
    PNot: "pnot",
    PAnd: "pand",
    POr: "por",
    RProp: "rprop",
    RTest: "rtest",
    RSeq: "rseq",
    RUnion: "runion",
    RStar: "rstar",
}


def _sort_key(n: Node) -> tuple[int, str, bytes]:
    return n._key


#: The default factory, used by the parser and every transformation.
FACTORY = NodeFactory()
