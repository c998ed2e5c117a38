"""The reference semantics of LTLf and LDLf on finite traces, straight from the definitions.

This module is the yardstick every other part of the project is tested against, so it
follows the textbook definitions as literally as possible and shares nothing with the
translation (:mod:`ldlf.translate`) or the automata:

* LDLf (De Giacomo & Vardi, IJCAI 2013, Sect. 3): a regular expression ρ denotes a
  reachability relation ``R_ρ`` over the positions ``0..n`` of a trace of ``n`` letters
  (position ``n`` is the end of the trace).  A test ``φ?`` is ``{(i, i) | φ holds at i}``, a
  propositional step ``p`` is ``{(i, i+1) | i < n, letter_i ⊨ p}``, ``;`` is composition,
  ``+`` union and ``*`` the reflexive-transitive closure.  ``<ρ>φ`` holds at ``i`` iff φ
  holds at some ``j`` with ``(i, j) ∈ R_ρ``; ``[ρ]φ`` iff φ holds at every such ``j``.
* LTLf operators are evaluated by their own LTLf definitions (with quantifiers over the
  positions ``[i, n)``), not through their LDLf translation, so comparing this module with
  :func:`ldlf.to_ldlf` tests two independent things.

* Pure-past LTL (PPLTL, :mod:`ldlf.past`): a formula with a past operator is read at a
  position, and a trace of ``n ≥ 1`` letters satisfies it when it holds at position
  ``n - 1``.  With ``i`` the position and letters ``w_0 … w_{n-1}``::

      p at i        iff p ∈ w_i                  true, tt at i: always;  false, ff: never
      Y φ at i      iff i ≥ 1 and φ at i-1       WY φ at i iff i = 0 or φ at i-1
      start at i    iff i = 0
      φ S ψ at i    iff ∃ j ≤ i: ψ at j and ∀ k ∈ (j, i]: φ at k
      φ T ψ at i    iff ∀ j ≤ i: ψ at j or ∃ k ∈ (j, i]: φ at k
      O φ = true S φ  (∃ j ≤ i: φ at j)          H φ = false T φ  (∀ j ≤ i: φ at j)

  The **empty trace** has no last position: the formula is read at a virtual position
  ``-1`` before the first letter, where no atom is true and no earlier position exists --
  so atoms, ``Y``, ``S`` and ``O`` are false there; ``WY``, ``T``, ``H`` and ``start`` are
  true (their definitions quantify over no position), and the Boolean connectives are
  classical: exactly one of φ and ¬φ accepts the empty trace, as for every other trace.
  (This is also LTLf2DFA's reading: it evaluates at ``max($)`` with no position in ``$``.)

Every subformula is evaluated once, bottom-up over the shared DAG (an iterative fold, no
Python recursion): a formula becomes a boolean vector over the positions ``0..n``, a letter
formula a vector over ``0..n-1`` and a regular expression an ``(n+1) × (n+1)`` boolean
matrix.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from ldlf import formula as F
from ldlf.past import reading
from ldlf.traversal import fold

__all__ = ["evaluate", "holds_at", "Trace"]

#: A finite trace: a sequence of letters, each the collection of the atoms true there (or a
#: mapping ``{atom: truth value}``).
Trace = Iterable[Iterable[str] | Mapping[str, object]]

_Vec = np.ndarray  # shape (n+1,) for formulas, (n,) for letter formulas
_Mat = np.ndarray  # shape (n+1, n+1) for regular expressions


def _letters(trace: Trace) -> list[frozenset[str]]:
    if isinstance(trace, str | bytes):
        raise TypeError(
            "expected a trace as a sequence of letters (sets of atom names), "
            f"actually: {type(trace).__name__} {trace!r}"
        )
    out: list[frozenset[str]] = []
    for k, letter in enumerate(trace):
        if isinstance(letter, str | bytes):
            # a bare string is ambiguous (one atom, or a set of characters?): refuse it
            raise TypeError(
                f"expected letter {k} as a set of atom names, actually: "
                f"{type(letter).__name__} {letter!r} (write {{{letter!r}}})"
            )
        try:
            if isinstance(letter, Mapping):  # an assignment {atom: truth value}
                out.append(frozenset(name for name, value in letter.items() if value))
            else:
                out.append(frozenset(letter))
        except TypeError:
            raise TypeError(
                f"expected letter {k} as a set of atom names, actually: "
                f"{type(letter).__name__} {letter!r}"
            ) from None
    return out


def _matmul(a: _Mat, b: _Mat) -> _Mat:
    """Boolean relation composition: (i, k) iff (i, j) ∈ a and (j, k) ∈ b for some j."""
    # A float product counts the j's, so "> 0" is exact.  einsum without optimisation runs
    # numpy's own single-threaded loop: BLAS threads, on a busy machine, made the same
    # product ten times slower.
    return np.einsum("ij,jk->ik", a.astype(np.float32), b.astype(np.float32), optimize=False) > 0


def _star(m: _Mat) -> _Mat:
    """Reflexive-transitive closure: (I ∪ M)^k for k large enough, by repeated squaring."""
    closure = np.eye(m.shape[0], dtype=bool) | m
    while True:
        nxt = _matmul(closure, closure)
        if np.array_equal(nxt, closure):
            return closure
        closure = nxt


class _Evaluator:
    """Evaluates every node of a formula DAG over one trace (see the module docstring)."""

    def __init__(self, letters: Sequence[frozenset[str]]) -> None:
        self.letters = letters
        self.n = len(letters)
        self.positions = self.n + 1
        # position n is the end of the trace: no letter there
        self.inside = np.arange(self.positions) < self.n

    # -- helpers ---------------------------------------------------------------------------
    def _vec(self, value: bool) -> _Vec:
        return np.full(self.positions, value, dtype=bool)

    def _until(self, phi: _Vec, psi: _Vec) -> _Vec:
        """φ U ψ at i iff ∃ j ∈ [i, n): ψ(j) ∧ ∀ k ∈ [i, j): φ(k)."""
        n = self.n
        out = self._vec(False)
        for i in range(n):
            # all_before[j - i] = ∀ k ∈ [i, j) φ(k), for j = i..n-1
            all_before = np.concatenate(([True], np.logical_and.accumulate(phi[i:n])[:-1]))
            out[i] = bool(np.any(psi[i:n] & all_before))
        return out

    def _release(self, phi: _Vec, psi: _Vec) -> _Vec:
        """φ R ψ at i iff ∀ j ∈ [i, n): ψ(j) ∨ ∃ k ∈ [i, j): φ(k)."""
        n = self.n
        out = self._vec(True)
        for i in range(n):
            some_before = np.concatenate(([False], np.logical_or.accumulate(phi[i:n])[:-1]))
            out[i] = bool(np.all(psi[i:n] | some_before))
        return out

    def _eventually(self, phi: _Vec) -> _Vec:
        """F φ at i iff ∃ j ∈ [i, n): φ(j)."""
        return np.array([bool(np.any(phi[i : self.n])) for i in range(self.positions)], dtype=bool)

    def _always(self, phi: _Vec) -> _Vec:
        """G φ at i iff ∀ j ∈ [i, n): φ(j)."""
        return np.array([bool(np.all(phi[i : self.n])) for i in range(self.positions)], dtype=bool)

    def _next(self, phi: _Vec, weak: bool) -> _Vec:
        """X φ at i iff i+1 < n ∧ φ(i+1);  WX φ at i iff i+1 ≥ n ∨ φ(i+1)."""
        out = self._vec(weak)
        # the positions i with i + 1 < n (i.e. i < n - 1) read φ at i + 1
        out[: max(self.n - 1, 0)] = phi[1 : self.n]
        return out

    def _letter_atom(self, name: str) -> _Vec:
        return np.array([name in letter for letter in self.letters], dtype=bool)

    # -- one case per node type --------------------------------------------------------------
    def __call__(self, node: F.Node, kids: Sequence[Any]) -> Any:
        match node:
            # logical level: vectors over positions 0..n
            case F.Atom():  # p = <p>tt: there is a letter and p is in it
                return np.concatenate((self._letter_atom(node.name), [False]))
            case F.PropTrue():
                return self.inside.copy()
            case F.PropFalse() | F.FF():
                return self._vec(False)
            case F.TT():
                return self._vec(True)
            case F.End():
                return ~self.inside
            case F.Last():
                return np.arange(self.positions) == self.n - 1
            case F.Not():
                return ~kids[0]
            case F.And():
                return np.logical_and.reduce(kids)
            case F.Or():
                return np.logical_or.reduce(kids)
            case F.Implies():
                return ~kids[0] | kids[1]
            case F.Equiv():
                return kids[0] == kids[1]
            case F.Next():
                return self._next(kids[0], weak=False)
            case F.WeakNext():
                return self._next(kids[0], weak=True)
            case F.Eventually():
                return self._eventually(kids[0])
            case F.Always():
                return self._always(kids[0])
            case F.Until():
                return self._until(kids[0], kids[1])
            case F.Release():
                return self._release(kids[0], kids[1])
            case F.WeakUntil():  # φ W ψ = (φ U ψ) ∨ G φ
                return self._until(kids[0], kids[1]) | self._always(kids[0])
            case F.StrongRelease():  # φ M ψ = ψ U (φ ∧ ψ)
                return self._until(kids[1], kids[0] & kids[1])
            case F.Diamond():  # ∃ j: (i, j) ∈ R_ρ ∧ φ(j)
                rel, phi = kids
                return np.any(rel & phi[np.newaxis, :], axis=1)
            case F.Box():  # ∀ j: (i, j) ∈ R_ρ → φ(j)
                rel, phi = kids
                return np.all(~rel | phi[np.newaxis, :], axis=1)
            # letter level: vectors over the letters 0..n-1
            case F.PAtom():
                return self._letter_atom(node.name)
            case F.PTrue():
                return np.ones(self.n, dtype=bool)
            case F.PFalse():
                return np.zeros(self.n, dtype=bool)
            case F.PNot():
                return ~kids[0]
            case F.PAnd():
                return np.logical_and.reduce(kids)
            case F.POr():
                return np.logical_or.reduce(kids)
            # regular expressions: relations over positions 0..n
            case F.RProp():  # {(i, i+1) | i < n, letter_i ⊨ p}
                rel = np.zeros((self.positions, self.positions), dtype=bool)
                idx = np.flatnonzero(kids[0])
                rel[idx, idx + 1] = True
                return rel
            case F.RTest():  # {(i, i) | φ(i)}
                return np.diag(kids[0])
            case F.RSeq():
                rel = kids[0]
                for nxt in kids[1:]:
                    rel = _matmul(rel, nxt)
                return rel
            case F.RUnion():
                return np.logical_or.reduce(kids)
            case F.RStar():
                return _star(kids[0])
        raise TypeError(
            f"expected an LTLf/LDLf formula node, actually: {type(node).__name__} "
            "(FMark/TMark are internal to delta and have no trace semantics)"
        )


class _PastEvaluator:
    """Evaluates a PPLTL formula at the virtual position -1 and the positions 0..n-1.

    Vectors are indexed by ``k = i + 1``: entry 0 is the empty prefix (position -1), entry
    ``k`` the position ``k - 1``, i.e. the prefix of ``k`` letters.
    """

    def __init__(self, letters: Sequence[frozenset[str]]) -> None:
        self.letters = letters
        self.size = len(letters) + 1

    def _exists_since(self, phi: _Vec, psi: _Vec) -> _Vec:
        """At k: ∃ j ∈ [1, k]: ψ(j) ∧ ∀ m ∈ (j, k]: φ(m)."""
        out = np.zeros(self.size, dtype=bool)
        for k in range(1, self.size):
            out[k] = any(psi[j] and all(phi[j + 1 : k + 1]) for j in range(1, k + 1))
        return out

    def _all_trigger(self, phi: _Vec, psi: _Vec) -> _Vec:
        """At k: ∀ j ∈ [1, k]: ψ(j) ∨ ∃ m ∈ (j, k]: φ(m)."""
        out = np.ones(self.size, dtype=bool)
        for k in range(1, self.size):
            out[k] = all(psi[j] or any(phi[j + 1 : k + 1]) for j in range(1, k + 1))
        return out

    def __call__(self, node: F.Node, kids: Sequence[Any]) -> Any:
        size = self.size
        match node:
            case F.Atom():  # no letter at the virtual position
                return np.array(
                    [False] + [node.name in letter for letter in self.letters], dtype=bool
                )
            case F.PropTrue() | F.TT():
                return np.ones(size, dtype=bool)
            case F.PropFalse() | F.FF():
                return np.zeros(size, dtype=bool)
            case F.Not():
                return ~kids[0]
            case F.And():
                return np.logical_and.reduce(kids)
            case F.Or():
                return np.logical_or.reduce(kids)
            case F.Implies():
                return ~kids[0] | kids[1]
            case F.Equiv():
                return kids[0] == kids[1]
            case F.Yesterday():  # i ≥ 1, i.e. k ≥ 2, and φ at k - 1
                return np.array([k >= 2 and bool(kids[0][k - 1]) for k in range(size)])
            case F.WeakYesterday():
                return np.array([k < 2 or bool(kids[0][k - 1]) for k in range(size)])
            case F.Start():  # i ≤ 0: no previous position
                return np.arange(size) < 2
            case F.Since():
                return self._exists_since(kids[0], kids[1])
            case F.Trigger():
                return self._all_trigger(kids[0], kids[1])
            case F.Once():
                return self._exists_since(np.ones(size, dtype=bool), kids[0])
            case F.Historically():
                return self._all_trigger(np.zeros(size, dtype=bool), kids[0])
        raise TypeError(
            f"expected a pure-past formula node, actually: {type(node).__name__}"
        )  # pragma: no cover - reading() has ruled future nodes out


def _as_formula(formula: F.Formula | str) -> F.Formula:
    if isinstance(formula, str):
        from ldlf.reader import parse

        return parse(formula)
    if not isinstance(formula, F.Formula):
        raise TypeError(f"expected a Formula (or formula text), actually: {type(formula).__name__}")
    return formula


def holds_at(formula: F.Formula | str, trace: Trace) -> list[bool]:
    """The truth value of ``formula`` at every position ``0..n`` of a trace of ``n`` letters.

    Position ``n`` is the end of the trace (where ``end`` holds and no letter is read).
    For a pure-past formula (see :mod:`ldlf.past`) entry ``k`` is the truth after the first
    ``k`` letters: entry 0 at the empty trace's virtual position, entry ``k`` at position
    ``k - 1``.

    Args:
        formula: a formula node, or formula text (parsed with :func:`ldlf.parse`).
        trace: the letters, each an iterable (e.g. a set) of the names of the true atoms,
            or a mapping from atom names to truth values.

    Returns:
        ``n + 1`` booleans.

    Raises:
        TypeError: the trace or a letter is not an iterable of names (a bare string is
            refused as ambiguous), or the formula contains internal marker nodes.
        MixedReadingError: the formula mixes past and future operators.

    Example:
        >>> holds_at("last", [{"a"}, {"b"}, set()])
        [False, False, True, False]
        >>> holds_at("a U b", [{"a"}, {"b"}])
        [True, True, False]
    """
    f = _as_formula(formula)
    letters = _letters(trace)
    evaluator = _PastEvaluator(letters) if reading(f) == "past" else _Evaluator(letters)
    values = fold(f, evaluator)
    return [bool(v) for v in values]


def evaluate(formula: F.Formula | str, trace: Trace) -> bool:
    """Whether a finite trace satisfies a formula.

    An LTLf/LDLf formula must hold at position 0; a pure-past (PPLTL) formula at the last
    position (on the empty trace: at the virtual position before it, see the module).

    Args:
        formula: a formula node, or formula text (parsed with :func:`ldlf.parse`).
        trace: the letters, each an iterable (e.g. a set) of the names of the true atoms,
            or a mapping from atom names to truth values; the trace may be empty.

    Returns:
        ``True`` iff the trace is a model of the formula.

    Raises:
        TypeError: the trace or a letter is not an iterable of names.

    Example:
        >>> evaluate("F(a & X b)", [{"a"}, {"b"}])
        True
        >>> evaluate("<(a + b)*; c>tt", [{"a"}, {"b"}, {"c"}])
        True
        >>> evaluate("a", []), evaluate("G a", []), evaluate("WX a", [])
        (False, True, True)
        >>> evaluate("b", [{"b"}, {}]), evaluate("Y true & b", [{"b"}, {}])
        (True, False)
        >>> evaluate("Y true & b", [{}, {"b"}]), evaluate("H a", []), evaluate("a S b", [])
        (True, True, False)
    """
    f = _as_formula(formula)
    values = holds_at(f, trace)
    return values[-1] if reading(f) == "past" else values[0]
