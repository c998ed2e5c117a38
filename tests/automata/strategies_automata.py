"""Formula strategies tuned for the automata tests: temporal depth over few atoms.

The shared :mod:`strategies` draws many constant leaves (``tt``, ``ff``, ``true`` ...), so a
good share of its formulas compile to one or two states.  These strategies draw atom leaves
(and ``last`` / ``end`` now and then) under temporal operators and modalities, so that the
automata have several states and the property tests exercise the determinisation.
"""

from __future__ import annotations

from collections.abc import Sequence

from hypothesis import strategies as st

from ldlf.formula import FACTORY, Formula, Prop, Regex

__all__ = ["rich_formulas"]


def _props(atoms: Sequence[str]) -> st.SearchStrategy[Prop]:
    lit = st.sampled_from(
        [FACTORY.patom(a) for a in atoms]
        + [FACTORY.pnot(FACTORY.patom(a)) for a in atoms]
        + [FACTORY.ptrue()]
    )
    return st.one_of(
        lit,
        st.tuples(lit, lit).map(lambda p: FACTORY.pand(*p)),
        st.tuples(lit, lit).map(lambda p: FACTORY.por(*p)),
    )


def _regexes(tests: st.SearchStrategy[Formula], atoms: Sequence[str]) -> st.SearchStrategy[Regex]:
    # deferred keeps the (large, recursive) repr of ``tests`` out of hypothesis' reprs
    deferred: st.SearchStrategy[Formula] = st.deferred(lambda: tests)
    base = st.one_of(
        _props(atoms).map(FACTORY.rprop),
        _props(atoms).map(FACTORY.rprop),
        deferred.map(FACTORY.rtest),
    )

    def extend(children: st.SearchStrategy[Regex]) -> st.SearchStrategy[Regex]:
        return st.one_of(
            st.tuples(children, children).map(lambda r: FACTORY.rseq(*r)),
            st.tuples(children, children).map(lambda r: FACTORY.runion(*r)),
            children.map(FACTORY.rstar),
        )

    return st.recursive(base, extend, max_leaves=4)


def rich_formulas(
    atoms: Sequence[str], *, ltl: bool = True, modal: bool = True, max_leaves: int = 7
) -> st.SearchStrategy[Formula]:
    """Formulas over ``atoms`` with mostly atom leaves and temporal operators."""
    leaves = st.one_of(
        st.sampled_from([FACTORY.atom(a) for a in atoms]),
        st.sampled_from([FACTORY.atom(a) for a in atoms]),
        st.sampled_from([FACTORY.last(), FACTORY.end(), FACTORY.prop_true()]),
    )

    def extend(children: st.SearchStrategy[Formula]) -> st.SearchStrategy[Formula]:
        pairs = st.tuples(children, children)
        options = [
            children.map(FACTORY.not_),
            pairs.map(lambda p: FACTORY.and_(*p)),
            pairs.map(lambda p: FACTORY.or_(*p)),
        ]
        if ltl:
            options += [
                children.map(op)
                for op in (FACTORY.next, FACTORY.weak_next, FACTORY.eventually, FACTORY.always)
            ]
            options += [
                pairs.map(lambda p, op=op: op(*p))  # type: ignore[misc]
                for op in (
                    FACTORY.until,
                    FACTORY.release,
                    FACTORY.weak_until,
                    FACTORY.strong_release,
                )
            ]
        if modal:
            rx = _regexes(children, atoms)
            options += [
                st.tuples(rx, children).map(lambda t: FACTORY.diamond(*t)),
                st.tuples(rx, children).map(lambda t: FACTORY.box(*t)),
            ]
        return st.one_of(options)

    return st.recursive(leaves, extend, max_leaves=max_leaves)
