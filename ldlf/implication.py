"""A cheap, sound, incomplete test of implication between NNF core-LDLf formulas.

``Implication.implies(x, y)`` returning True means x ⇒ y on every trace and position;
False means "not known".  The compiler uses it to drop disjuncts (and conjuncts) that are
implied by others, so that on-the-fly determinisation does not build exponentially many
states that minimisation would merge anyway (e.g. ``p1 U (p2 U …)``: the right argument of
an until implies the until).

Rules (each a valid law of LDLf on finite traces):

* x ⇒ x;  ff ⇒ y;  x ⇒ tt;  ∧/∨ decomposed in the usual way;
* ψ ⇒ <ρ*>ψ (zero iterations) and [ρ*]ψ ⇒ ψ;
* <ρ*>A ⇒ <ρ*>B if A ⇒ <ρ*>B, and [ρ*]A ⇒ [ρ*]B if [ρ*]A ⇒ B (star is transitive);
* <p>χ ⇒ <q>ω and [q]χ ⇒ [p]ω when the letter p implies q and χ ⇒ ω;
* <p>χ ⇒ ¬end (``<true>tt``): a letter is read; <ρ*>χ ⇒ ¬end when χ ⇒ ¬end.
"""

from __future__ import annotations

from ldlf import formula as F

__all__ = ["Implication"]

_MAX_DEPTH = 64  # beyond this nesting, answer "unknown" (keeps the check shallow)


def _letter_implies(p: F.Prop, q: F.Prop) -> bool:
    if p is q or isinstance(q, F.PTrue) or isinstance(p, F.PFalse):
        return True
    if isinstance(p, F.PAnd):
        return any(_letter_implies(a, q) for a in p.args)
    if isinstance(q, F.POr):
        return any(_letter_implies(p, b) for b in q.args)
    if isinstance(q, F.PAnd):
        return all(_letter_implies(p, b) for b in q.args)
    if isinstance(p, F.POr):
        return all(_letter_implies(a, q) for a in p.args)
    return False


def _is_not_end(f: F.Formula) -> bool:
    return (
        isinstance(f, F.Diamond)
        and isinstance(f.regex, F.RProp)
        and isinstance(f.regex.prop, F.PTrue)
        and isinstance(f.arg, F.TT)
    )


class Implication:
    """Memoised sound implication checks (one instance per compilation)."""

    def __init__(self) -> None:
        self._memo: dict[tuple[F.Formula, F.Formula], bool] = {}
        # the DNF reductions compare the same conjunctions again and again (every union of
        # two diagram terminals): their answers and sort keys are kept per conjunction
        self._conj_memo: dict[tuple[frozenset[F.Formula], frozenset[F.Formula]], bool] = {}
        self._conj_keys: dict[frozenset[F.Formula], tuple[int, list[tuple[int, str, bytes]]]] = {}

    def implies(self, x: F.Formula, y: F.Formula, depth: int = 0) -> bool:
        """True only if ``x`` implies ``y`` (False: unknown)."""
        key = (x, y)
        r = self._memo.get(key)
        if r is not None:
            return r
        if x is y or isinstance(y, F.TT) or isinstance(x, F.FF):
            return True
        if depth > _MAX_DEPTH:
            return False
        if r is None:
            self._memo[key] = False  # guards against cycles through the same pair
            r = self._check(x, y, depth + 1)
            self._memo[key] = r
        return r

    def _check(self, x: F.Formula, y: F.Formula, d: int) -> bool:
        imp = self.implies
        if isinstance(y, F.And):
            return all(imp(x, b, d) for b in y.args)
        if isinstance(x, F.Or):
            return all(imp(a, y, d) for a in x.args)
        if isinstance(x, F.And) and any(imp(a, y, d) for a in x.args):
            return True
        if isinstance(y, F.Or) and any(imp(x, b, d) for b in y.args):
            return True
        if _is_not_end(y):
            if isinstance(x, F.Diamond):
                r = x.regex
                if isinstance(r, F.RProp):
                    return True
                if isinstance(r, F.RStar):
                    return imp(x.arg, y, d)
            return False
        if isinstance(y, F.Diamond) and isinstance(y.regex, F.RStar):
            if imp(x, y.arg, d):
                return True
            # <ρ*>A ⇒ <ρ*>B when A ⇒ <ρ*>B  (<ρ*><ρ*>B = <ρ*>B)
            if isinstance(x, F.Diamond) and x.regex is y.regex and imp(x.arg, y, d):
                return True
        if isinstance(x, F.Box) and isinstance(x.regex, F.RStar):
            if imp(x.arg, y, d):
                return True
            # [ρ*]A ⇒ [ρ*]B when [ρ*]A ⇒ B  ([ρ*]A = [ρ*][ρ*]A)
            if isinstance(y, F.Box) and x.regex is y.regex and imp(x, y.arg, d):
                return True
        if (
            isinstance(x, F.Diamond)
            and isinstance(y, F.Diamond)
            and isinstance(x.regex, F.RProp)
            and isinstance(y.regex, F.RProp)
        ):
            return _letter_implies(x.regex.prop, y.regex.prop) and imp(x.arg, y.arg, d)
        if (
            isinstance(x, F.Box)
            and isinstance(y, F.Box)
            and isinstance(x.regex, F.RProp)
            and isinstance(y.regex, F.RProp)
        ):
            return _letter_implies(y.regex.prop, x.regex.prop) and imp(x.arg, y.arg, d)
        if (
            type(x) is type(y)
            and isinstance(x, (F.Diamond, F.Box))
            and isinstance(y, (F.Diamond, F.Box))
            and x.regex is y.regex
        ):
            return imp(x.arg, y.arg, d)
        return False

    def conj_implies(self, c: frozenset[F.Formula], e: frozenset[F.Formula]) -> bool:
        """Does the conjunction ``c`` imply the conjunction ``e``?"""
        key = (c, e)
        r = self._conj_memo.get(key)
        if r is None:
            r = self._conj_memo[key] = self._conj_check(c, e)
        return r

    def _conj_check(self, c: frozenset[F.Formula], e: frozenset[F.Formula]) -> bool:
        if e <= c:
            return True
        imp = self.implies
        if len(c) == 1 and len(e) == 1:  # the common case, without generators
            (a,) = c
            (b,) = e
            return imp(a, b)
        return all(b in c or any(imp(a, b) for a in c) for b in e)

    def reduce_conj(self, c: frozenset[F.Formula]) -> frozenset[F.Formula]:
        """``c`` without conjuncts implied by the others."""
        if len(c) <= 1:
            return c
        imp = self.implies
        kept: list[F.Formula] = []
        for a in sorted(c, key=_key):
            if any(imp(k, a) for k in kept):
                continue  # implied by a kept conjunct
            kept = [k for k in kept if not imp(a, k)]
            kept.append(a)
        return frozenset(kept)

    def reduce(self, dnf: frozenset[frozenset[F.Formula]]) -> frozenset[frozenset[F.Formula]]:
        """An equivalent DNF without redundant conjuncts or disjuncts.

        Greedy, in a fixed order: a disjunct that implies a kept one is dropped, and a new
        disjunct evicts the kept ones that imply it.  Every dropped disjunct implies a kept
        one (implication is transitive), so the meaning is unchanged.
        """
        if len(dnf) <= 1 and all(len(c) <= 1 for c in dnf):
            return dnf
        conjs = sorted({self.reduce_conj(c) for c in dnf}, key=self._conj_key)
        return self._absorb_into([], conjs)

    def union(
        self, a: frozenset[frozenset[F.Formula]], b: frozenset[frozenset[F.Formula]]
    ) -> frozenset[frozenset[F.Formula]]:
        """The reduced disjunction of two reduced DNFs (only cross pairs are compared)."""
        if not a:
            return b
        if not b:
            return a
        key = self._conj_key
        return self._absorb_across(sorted(a, key=key), sorted(b - a, key=key))

    def _conj_key(self, c: frozenset[F.Formula]) -> tuple[int, list[tuple[int, str, bytes]]]:
        k = self._conj_keys.get(c)
        if k is None:
            k = self._conj_keys[c] = _conj_key(c)
        return k

    def _absorb_into(
        self, kept: list[frozenset[F.Formula]], new: list[frozenset[F.Formula]]
    ) -> frozenset[frozenset[F.Formula]]:
        imp = self.conj_implies
        for c in new:
            if any(imp(c, k) for k in kept):
                continue
            kept = [k for k in kept if not imp(k, c)]
            kept.append(c)
        return frozenset(kept)

    def _absorb_across(
        self, kept: list[frozenset[F.Formula]], new: list[frozenset[F.Formula]]
    ) -> frozenset[frozenset[F.Formula]]:
        """:meth:`_absorb_into` when ``new`` is reduced: only pairs across are compared.

        Every pair of a reduced DNF was compared (both ways, answered False and
        memoised) when it was reduced, so comparing a new disjunct with the new ones kept
        before it changes nothing: the result is that of :meth:`_absorb_into`, at the cost
        of ``len(kept) * len(new)`` checks instead of ``(len(kept) + len(new))^2``.
        """
        imp = self.conj_implies
        alive = list(kept)
        added: list[frozenset[F.Formula]] = []
        for c in new:
            if any(imp(c, k) for k in alive):
                continue
            alive = [k for k in alive if not imp(k, c)]
            added.append(c)
        return frozenset(alive + added)


def _key(f: F.Formula) -> tuple[int, str, bytes]:
    return f.sort_key


def _conj_key(c: frozenset[F.Formula]) -> tuple[int, list[tuple[int, str, bytes]]]:
    return (len(c), sorted(x.sort_key for x in c))
