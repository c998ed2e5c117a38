"""Hypothesis strategies for formulas, regexes, letters and traces (shared by all test suites).

Every node is built through :data:`ldlf.formula.FACTORY`, so the generated formulas are the
interned, canonical nodes the parser would produce.  Sizes are bounded by ``max_leaves`` so
that the reference semantics and the automata stay fast on them.

Kinds of formulas (``formulas(kind=...)``):

* ``"ltlf"``  -- atoms, the constants, the boolean connectives and X, WX, F, G, U, R, W, M;
* ``"ldlf"``  -- atoms, the constants, the boolean connectives and ``<ρ>φ`` / ``[ρ]φ``;
* ``"core"``  -- core LDLf of De Giacomo & Vardi: ``tt``, ``ff``, ``!``, ``&``, ``|``,
  ``<ρ>φ``, ``[ρ]φ`` (no atoms, no LTLf sugar; regex steps are still propositional);
* ``"mixed"`` -- everything above (every operator and every regex form);
* ``"past"``  -- pure-past LTL: atoms, ``true false tt ff start``, the boolean connectives
  and Y, WY, O, H, S, T; every generated formula has a past operator (a formula without one
  is wrapped in ``Y``), so it is read in the PPLTL way.

Usage from any test module (``tests/`` is on ``sys.path`` through ``tests/conftest.py``)::

    from strategies import formulas, traces

    @given(formulas(kind="mixed", atoms=("a", "b")), traces(("a", "b")))
    def test_something(f, t): ...
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator, Sequence

from hypothesis import strategies as st

from ldlf.formula import FACTORY, Formula, Prop, Regex

__all__ = ["ATOMS", "KINDS", "props", "regexes", "formulas", "letters", "traces", "all_traces"]

ATOMS: tuple[str, ...] = ("a", "b", "c")
KINDS = ("ltlf", "ldlf", "core", "mixed", "past")

_UNARY_LTL: tuple[Callable[[Formula], Formula], ...] = (
    FACTORY.next,
    FACTORY.weak_next,
    FACTORY.eventually,
    FACTORY.always,
)
_BINARY_LTL: tuple[Callable[[Formula, Formula], Formula], ...] = (
    FACTORY.until,
    FACTORY.release,
    FACTORY.weak_until,
    FACTORY.strong_release,
)
_UNARY_PAST: tuple[Callable[[Formula], Formula], ...] = (
    FACTORY.yesterday,
    FACTORY.weak_yesterday,
    FACTORY.once,
    FACTORY.historically,
)
_BINARY_PAST: tuple[Callable[[Formula, Formula], Formula], ...] = (FACTORY.since, FACTORY.trigger)
_SUGAR: tuple[Callable[[Formula, Formula], Formula], ...] = (FACTORY.implies, FACTORY.equiv)


def props(atoms: Sequence[str] = ATOMS, max_leaves: int = 4) -> st.SearchStrategy[Prop]:
    """Propositional letter formulas over ``atoms`` (PAtom, PTrue, PFalse, PNot, PAnd, POr)."""
    base = st.one_of(
        st.sampled_from([FACTORY.patom(a) for a in atoms]),
        st.sampled_from([FACTORY.ptrue(), FACTORY.pfalse()]),
    )

    def extend(children: st.SearchStrategy[Prop]) -> st.SearchStrategy[Prop]:
        return st.one_of(
            children.map(FACTORY.pnot),
            st.lists(children, min_size=2, max_size=3).map(lambda ps: FACTORY.pand(*ps)),
            st.lists(children, min_size=2, max_size=3).map(lambda ps: FACTORY.por(*ps)),
        )

    return st.recursive(base, extend, max_leaves=max_leaves)


def regexes(
    tests: st.SearchStrategy[Formula], atoms: Sequence[str] = ATOMS, max_leaves: int = 4
) -> st.SearchStrategy[Regex]:
    """Regexes whose steps are letter formulas over ``atoms`` and whose tests come from ``tests``.

    Every regex form is generated: a step, a test ``φ?``, ``;``, ``+`` and ``*``.
    """
    # deferred keeps the repr of ``tests`` (often a large recursive strategy) out of the
    # reprs hypothesis builds while validating
    test_formulas: st.SearchStrategy[Formula] = st.deferred(lambda: tests)
    base = st.one_of(
        props(atoms, max_leaves=3).map(FACTORY.rprop),
        test_formulas.map(FACTORY.rtest),
    )

    def extend(children: st.SearchStrategy[Regex]) -> st.SearchStrategy[Regex]:
        return st.one_of(
            st.lists(children, min_size=2, max_size=3).map(lambda rs: FACTORY.rseq(*rs)),
            st.lists(children, min_size=2, max_size=3).map(lambda rs: FACTORY.runion(*rs)),
            children.map(FACTORY.rstar),
        )

    return st.recursive(base, extend, max_leaves=max_leaves)


def _leaves(kind: str, atoms: Sequence[str]) -> st.SearchStrategy[Formula]:
    if kind == "core":
        return st.sampled_from([FACTORY.tt(), FACTORY.ff()])
    if kind == "past":
        past_constants = [
            FACTORY.prop_true(),
            FACTORY.prop_false(),
            FACTORY.tt(),
            FACTORY.ff(),
            FACTORY.start(),
        ]
        return st.sampled_from([FACTORY.atom(a) for a in atoms] * 3 + past_constants)
    constants = [
        FACTORY.prop_true(),
        FACTORY.prop_false(),
        FACTORY.tt(),
        FACTORY.ff(),
        FACTORY.last(),
        FACTORY.end(),
    ]
    # about three leaves in four are atoms: constants fold away (a & ff = ff) and make
    # small automata; atoms first, so that examples shrink towards atoms
    repeat = max(1, -(-3 * len(constants) // max(len(atoms), 1)))
    return st.sampled_from([FACTORY.atom(a) for a in atoms] * repeat + constants)


def formulas(
    kind: str = "mixed", atoms: Sequence[str] = ATOMS, max_leaves: int = 8
) -> st.SearchStrategy[Formula]:
    """Random formulas of one of :data:`KINDS` over ``atoms``, with at most ``max_leaves`` leaves.

    Args:
        kind: ``"ltlf"``, ``"ldlf"``, ``"core"`` or ``"mixed"`` (see the module docstring).
        atoms: the atom names to draw from.
        max_leaves: bound on the size (hypothesis ``st.recursive`` leaves).
    """
    if kind not in KINDS:
        raise ValueError(f"expected a kind in {KINDS}, actually: {kind!r}")
    ltl = kind in ("ltlf", "mixed")
    modal = kind in ("ldlf", "core", "mixed")
    past = kind == "past"
    full_boolean = kind != "core"

    def extend(children: st.SearchStrategy[Formula]) -> st.SearchStrategy[Formula]:
        pairs = st.tuples(children, children)
        options: list[st.SearchStrategy[Formula]] = [
            children.map(FACTORY.not_),
            st.lists(children, min_size=2, max_size=3).map(lambda fs: FACTORY.and_(*fs)),
            st.lists(children, min_size=2, max_size=3).map(lambda fs: FACTORY.or_(*fs)),
        ]
        if full_boolean:
            options.append(st.tuples(st.sampled_from(_SUGAR), pairs).map(lambda t: t[0](*t[1])))
        if ltl:  # two branches each for the unary and the binary operators
            options += [
                st.tuples(st.sampled_from(ops), children).map(lambda t: t[0](t[1]))
                for ops in (_UNARY_LTL[:2], _UNARY_LTL[2:])
            ]
            options += [
                st.tuples(st.sampled_from(ops), pairs).map(lambda t: t[0](*t[1]))
                for ops in (_BINARY_LTL[:2], _BINARY_LTL[2:])
            ]
        if past:
            options += [
                st.tuples(st.sampled_from(_UNARY_PAST), children).map(lambda t: t[0](t[1])),
                st.tuples(st.sampled_from(_BINARY_PAST), pairs).map(lambda t: t[0](*t[1])),
            ]
        if modal:
            rx = regexes(children, atoms, max_leaves=4)
            options += [
                st.tuples(rx, children).map(lambda t: FACTORY.diamond(*t)),
                st.tuples(rx, children).map(lambda t: FACTORY.box(*t)),
            ]
        return st.one_of(options)

    tree = st.recursive(_leaves(kind, atoms), extend, max_leaves=max_leaves)
    if past:  # deferred: keeps the recursive strategy's huge repr out of hypothesis' way
        return st.deferred(lambda: tree).map(_make_past)
    return tree


def _make_past(f: Formula) -> Formula:
    from ldlf.past import is_past

    return f if is_past(f) else FACTORY.yesterday(f)


def letters(atoms: Sequence[str] = ATOMS) -> st.SearchStrategy[frozenset[str]]:
    """One letter: the set of atoms (from ``atoms``) that are true."""
    return st.frozensets(st.sampled_from(tuple(atoms)))


def traces(
    atoms: Sequence[str] = ATOMS, max_len: int = 6, min_len: int = 0
) -> st.SearchStrategy[list[frozenset[str]]]:
    """Finite traces over ``atoms`` of length ``min_len..max_len`` (the empty trace included)."""
    return st.lists(letters(atoms), min_size=min_len, max_size=max_len)


def all_traces(atoms: Sequence[str], max_len: int) -> Iterator[list[frozenset[str]]]:
    """Every trace over ``atoms`` of length 0..max_len, shortest first (for exhaustive tests)."""
    alphabet = [
        frozenset(c) for r in range(len(atoms) + 1) for c in itertools.combinations(atoms, r)
    ]
    for length in range(max_len + 1):
        for word in itertools.product(alphabet, repeat=length):
            yield list(word)
