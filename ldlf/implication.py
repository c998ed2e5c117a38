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
    return (isinstance(f, F.Diamond) and isinstance(f.regex, F.RProp)
            and isinstance(f.regex.prop, F.PTrue) and isinstance(f.arg, F.TT))


class Implication:
    """Memoised sound implication checks (one instance per compilation)."""

    def __init__(self) -> None:
        self._memo: dict[tuple[F.Formula, F.Formula], bool] = {}

    def implies(self, x: F.Formula, y: F.Formula, depth: int = 0) -> bool:
        """True only if ``x`` implies ``y`` (False: unknown)."""
        if x is y or isinstance(y, F.TT) or isinstance(x, F.FF):
            return True
        if depth > _MAX_DEPTH:
            return False
        key = (x, y)
        r = self._memo.get(key)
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
        if (isinstance(x, F.Diamond) and isinstance(y, F.Diamond)
                and isinstance(x.regex, F.RProp) and isinstance(y.regex, F.RProp)):
            return _letter_implies(x.regex.prop, y.regex.prop) and imp(x.arg, y.arg, d)
        if (isinstance(x, F.Box) and isinstance(y, F.Box)
                and isinstance(x.regex, F.RProp) and isinstance(y.regex, F.RProp)):
            return _letter_implies(y.regex.prop, x.regex.prop) and imp(x.arg, y.arg, d)
        if (type(x) is type(y) and isinstance(x, (F.Diamond, F.Box))
                and x.regex is y.regex):
            return imp(x.arg, y.arg, d)
        return False

    def reduce(self, dnf: frozenset[frozenset[F.Formula]]) -> frozenset[frozenset[F.Formula]]:
        """An equivalent DNF without conjuncts implied by others, nor disjuncts that imply
        another disjunct."""
        if len(dnf) <= 1 and all(len(c) <= 1 for c in dnf):
            return dnf
        imp = self.implies
        conjs = []
        for c in dnf:
            if len(c) <= 1:
                conjs.append(c)
                continue
            items = sorted(c, key=F.Node.sort_key.fget)  # type: ignore[attr-defined]
            kept = [a for i, a in enumerate(items)
                    if not any(j != i and imp(b, a) and not (imp(a, b) and j > i)
                               for j, b in enumerate(items))]
            conjs.append(frozenset(kept))
        conjs = sorted(set(conjs), key=lambda c: (len(c), sorted(x.sort_key for x in c)))
        out: list[frozenset[F.Formula]] = []
        for i, c in enumerate(conjs):
            # c implies another disjunct e (every element of e is implied by c): drop c;
            # of two equivalent disjuncts the first one is kept
            absorbed = any(
                all(any(imp(a, b) for a in c) for b in e)
                and not (j > i and all(any(imp(b, a) for b in e) for a in c))
                for j, e in enumerate(conjs) if j != i)
            if not absorbed:
                out.append(c)
        return frozenset(out)
