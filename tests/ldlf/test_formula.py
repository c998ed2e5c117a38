"""Formula nodes: interned (equal means identical), immutable, canonical n-ary operators."""

from __future__ import annotations

import copy
import pickle

import pytest
from hypothesis import given, settings
from strategies import formulas

from ldlf import formula as F
from ldlf import parse
from ldlf.formula import FACTORY as M

a, b, c = M.atom("a"), M.atom("b"), M.atom("c")


def test_interning() -> None:
    assert M.atom("a") is a
    assert M.until(a, b) is M.until(M.atom("a"), M.atom("b"))
    assert M.until(a, b) is not M.until(b, a)
    assert parse("G(a -> F b)") is M.always(M.implies(a, M.eventually(b)))
    assert M.patom("a") is not a  # letter level and logical level are different nodes
    assert M.diamond(M.rprop(M.patom("a")), M.tt()) is not a


def test_families() -> None:
    assert isinstance(parse("a U b"), F.Formula)
    assert isinstance(M.pand(M.patom("a"), M.patom("b")), F.Prop)
    assert isinstance(M.rstar(M.rprop(M.ptrue())), F.Regex)
    assert not isinstance(M.patom("a"), F.Formula)


@pytest.mark.parametrize(
    "node",
    [M.atom("a"), M.and_(a, b), M.until(a, b), M.tt(), M.patom("a"), M.rstar(M.rprop(M.ptrue()))],
)
def test_nodes_are_immutable(node: F.Node) -> None:
    with pytest.raises(AttributeError, match="immutable"):
        node.args = ()  # type: ignore[misc]
    with pytest.raises(AttributeError, match="immutable"):
        node.extra = 1  # type: ignore[attr-defined]
    with pytest.raises(AttributeError, match="immutable"):
        del node.args
    assert not hasattr(node, "__dict__")


def test_nary_canonical_forms() -> None:
    assert M.and_(a, b) is M.and_(b, a)
    assert M.and_(a, M.and_(b, c)) is M.and_(M.and_(a, b), c) is M.and_(c, b, a)
    assert M.and_(a, a) is a
    assert M.and_(a, M.tt()) is a and M.and_(a, M.ff()) is M.ff()
    assert M.or_(a, M.ff()) is a and M.or_(a, M.tt()) is M.tt()
    assert M.and_() is M.tt() and M.or_() is M.ff()
    assert len(M.and_(a, b, c).args) == 3
    assert M.not_(M.not_(a)) is a
    assert M.not_(M.tt()) is M.ff()
    pa, pb = M.patom("a"), M.patom("b")
    assert M.pand(pa, pb) is M.pand(pb, pa) and M.por(pa, M.pfalse()) is pa
    assert M.pnot(M.pnot(pa)) is pa


def test_regex_canonical_forms() -> None:
    ra, rb = M.rprop(M.patom("a")), M.rprop(M.patom("b"))
    assert M.rseq(ra, M.rseq(rb, ra)) is M.rseq(M.rseq(ra, rb), ra)
    assert M.rseq(ra, rb) is not M.rseq(rb, ra)  # sequence is not commutative
    assert M.runion(ra, rb) is M.runion(rb, ra) is M.runion(ra, rb, ra)
    assert M.rstar(M.rstar(ra)) is M.rstar(ra)
    assert M.rseq(ra) is ra and M.runion(ra) is ra
    with pytest.raises(ValueError, match="expected at least one"):
        M.rseq()


@pytest.mark.parametrize("bad", ["", 3, None])
def test_atom_names_are_checked(bad: object) -> None:
    with pytest.raises(ValueError, match="expected a non-empty atom name"):
        M.atom(bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="expected a non-empty atom name"):
        M.patom(bad)  # type: ignore[arg-type]


def test_children_and_accessors() -> None:
    u = M.until(a, b)
    assert u.children == (a, b) and u.left is a and u.right is b
    d = parse("<a; b>c")
    assert isinstance(d, F.Diamond) and d.arg is c and isinstance(d.regex, F.RSeq)
    assert a.children == () and a.name == "a"


@settings(max_examples=100)
@given(formulas("mixed", ("a", "b"), max_leaves=8))
def test_pickle_and_copy_keep_identity(f: F.Formula) -> None:
    assert pickle.loads(pickle.dumps(f)) is f
    assert copy.deepcopy(f) is f and copy.copy(f) is f


@settings(max_examples=50)
@given(formulas("mixed", ("a", "b"), max_leaves=6), formulas("mixed", ("a", "b"), max_leaves=6))
def test_equality_is_identity_and_order_is_total(f: F.Formula, g: F.Formula) -> None:
    assert (f == g) is (f is g)
    if f is not g:
        assert (f < g) != (g < f)
    assert M.and_(f, g) is M.and_(g, f)


def test_pickling_letters_and_regexes() -> None:
    for node in [
        M.patom("a"),
        M.pnot(M.patom("b")),
        M.rstar(M.rprop(M.ptrue())),
        M.rseq(M.rtest(a), M.rprop(M.patom("b"))),
    ]:
        assert pickle.loads(pickle.dumps(node)) is node


def test_atoms() -> None:
    from ldlf import atoms

    assert atoms(parse("G(req -> F grant) & <a; (b & X c)?>tt")) == {"req", "grant", "a", "b", "c"}
    assert atoms(parse("tt & <true*>end")) == frozenset()
    assert atoms(parse('"red cell" U done')) == {"red cell", "done"}
