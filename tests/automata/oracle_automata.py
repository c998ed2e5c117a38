"""Independent oracles for the automata tests: explicit letters, brute force, reference semantics.

Everything here works on explicit letters (frozensets of atom names) and uses a DFA only
through :meth:`ldlf.automata.DFA.step`, ``initial`` and ``accepting``, so it checks the compiler
without sharing any of its symbolic machinery (decision diagrams, guards, minimisation).

* :func:`letters` -- every letter over the atoms, in the canonical order of the numbering
  (atoms in sorted order, the first atom most significant, "false" before "true");
* :func:`truth_table` -- the reference semantics (``ldlf.semantics.holds_at``) on every trace
  up to a length, with one evaluation per longest trace (truth at position i of a trace is
  truth on its suffix from i, so the traces of the longest length cover all shorter ones);
* :func:`moore_partition` -- Moore's partition refinement over explicit letters;
* :func:`bfs_numbering` -- the canonical breadth-first numbering, recomputed;
* :func:`residual_dfa` -- a DFA built from the reference semantics alone: states are
  classes of traces by their observed future behaviour (an L*-style table);
* :func:`residual_classes` -- a lower bound on the size of *any* DFA for a formula, from the
  reference semantics only (distinct residual languages, observed on a finite table).
"""

from __future__ import annotations

import itertools
import random
from collections.abc import Iterator, Sequence

from ldlf.automata import DFA
from ldlf.formula import Formula
from ldlf.past import is_past
from ldlf.semantics import holds_at

Letter = frozenset[str]
Word = tuple[Letter, ...]

__all__ = [
    "Letter",
    "Word",
    "letters",
    "words",
    "truth_table",
    "dfa_table",
    "mismatches",
    "moore_partition",
    "bfs_numbering",
    "residual_classes",
    "shortest_accepted_brute",
    "ResidualDFA",
    "residual_dfa",
]


def letters(atoms: Sequence[str]) -> list[Letter]:
    """Every letter over ``atoms`` in canonical order: the bit vector (atoms[0] in L, atoms[1]
    in L, ...) in lexicographic order, so {} comes first and the first atom varies slowest."""
    atoms = sorted(atoms)
    out = []
    for bits in itertools.product((False, True), repeat=len(atoms)):
        out.append(frozenset(a for a, b in zip(atoms, bits, strict=True) if b))
    return out


def words(atoms: Sequence[str], max_len: int) -> Iterator[Word]:
    """Every trace over ``atoms`` of length 0..max_len, shortest first."""
    alphabet = letters(atoms)
    for n in range(max_len + 1):
        yield from itertools.product(alphabet, repeat=n)


def truth_table(f: Formula, atoms: Sequence[str], max_len: int) -> dict[Word, bool]:
    """The reference semantics of ``f`` on every trace over ``atoms`` up to ``max_len``.

    For a pure-past formula entry i of ``holds_at`` is the truth on the prefix of i letters
    (not on the suffix from i), so the longest traces cover the shorter ones by prefixes.
    """
    out: dict[Word, bool] = {}
    past = is_past(f)
    for w in itertools.product(letters(atoms), repeat=max_len):
        vec = holds_at(f, list(w))
        for i, value in enumerate(vec):
            out.setdefault(w[:i] if past else w[i:], bool(value))
    return out


def dfa_table(dfa: DFA, atoms: Sequence[str], max_len: int) -> dict[Word, bool]:
    """Acceptance by ``dfa`` of every trace up to ``max_len`` (a walk of the trace tree)."""
    alphabet = letters(atoms)
    out: dict[Word, bool] = {}
    stack: list[tuple[Word, int]] = [((), dfa.initial)]
    while stack:
        w, q = stack.pop()
        out[w] = q in dfa.accepting
        if len(w) < max_len:
            for x in alphabet:
                stack.append(((*w, x), dfa.step(q, x)))
    return out


def mismatches(
    dfa: DFA, f: Formula, atoms: Sequence[str], max_len: int, limit: int = 5
) -> list[tuple[list[set[str]], bool, bool]]:
    """Traces where the automaton and the reference semantics disagree:
    ``(trace, automaton says, semantics says)``, shortest first."""
    want = truth_table(f, atoms, max_len)
    got = dfa_table(dfa, atoms, max_len)
    bad = sorted((w for w in want if want[w] != got[w]), key=len)[:limit]
    return [([set(x) for x in w], got[w], want[w]) for w in bad]


def moore_partition(dfa: DFA, alphabet: Sequence[Letter]) -> list[int]:
    """Block numbers of the states of ``dfa`` under language equivalence, by Moore's
    refinement over explicit letters (using ``dfa.step`` only)."""
    block = [int(q in dfa.accepting) for q in dfa.states]
    count = len(set(block))
    while True:
        sigs: dict[tuple[int, ...], int] = {}
        new = []
        for q in dfa.states:
            sig = (block[q], *(block[dfa.step(q, x)] for x in alphabet))
            new.append(sigs.setdefault(sig, len(sigs)))
        block = new
        if len(sigs) == count:
            return block
        count = len(sigs)


def bfs_numbering(dfa: DFA, alphabet: Sequence[Letter]) -> list[int]:
    """The states of ``dfa`` in breadth-first order from the initial state, successors in
    the order of the first letter (of ``alphabet``) leading to them."""
    order = [dfa.initial]
    seen = {dfa.initial}
    i = 0
    while i < len(order):
        for x in alphabet:
            t = dfa.step(order[i], x)
            if t not in seen:
                seen.add(t)
                order.append(t)
        i += 1
    return order


def residual_classes(f: Formula, atoms: Sequence[str], prefix_len: int, suffix_len: int) -> int:
    """The number of distinct residuals ``u⁻¹L(f)`` over prefixes ``u`` up to ``prefix_len``,
    told apart by suffixes up to ``suffix_len`` -- from the reference semantics only.

    Two prefixes with different rows have different residual languages, so every DFA for
    ``f`` has at least this many states; with long enough prefixes and suffixes it is the
    exact size of the minimal DFA.
    """
    table = truth_table(f, atoms, prefix_len + suffix_len)
    suffixes = list(words(atoms, suffix_len))
    rows = {tuple(table[u + v] for v in suffixes) for u in words(atoms, prefix_len)}
    return len(rows)


def shortest_accepted_brute(dfa: DFA, atoms: Sequence[str], max_len: int) -> Word | None:
    """A shortest trace up to ``max_len`` accepted by ``dfa``, by enumeration (None if none)."""
    for w in words(atoms, max_len):
        q = dfa.initial
        for x in w:
            q = dfa.step(q, x)
        if q in dfa.accepting:
            return w
    return None


class ResidualDFA:
    """A DFA whose states are residual languages of a formula, observed through ``evaluate``.

    Starting from the empty trace, every access word ``u`` and letter ``x`` are explored
    breadth-first; the row of ``u·x`` is the truth of ``f`` on ``u·x·v`` for every test
    suffix ``v``.  A new row is a new state.  Rows that differ are different residuals, so
    ``num_states`` is a lower bound on the size of every DFA for ``f``; the states are
    pairwise distinguishable, so the automaton is minimal for its own language, which is
    ``L(f)`` once the suffixes tell every residual apart (see :func:`residual_dfa`).

    Attributes:
        atoms: the alphabet; delta: ``delta[q][i]`` the successor on ``letters(atoms)[i]``;
        access: a shortest trace reaching each state; suffixes: the test suffixes.
    """

    def __init__(
        self, f: Formula, atoms: Sequence[str], suffixes: Sequence[Word], max_states: int = 5_000
    ) -> None:
        from ldlf.semantics import evaluate

        self.atoms = tuple(sorted(atoms))
        alphabet = letters(self.atoms)
        self.suffixes = [(), *(v for v in dict.fromkeys(suffixes) if v)]

        def row(u: Word) -> tuple[bool, ...]:
            return tuple(evaluate(f, list(u + v)) for v in self.suffixes)

        first = row(())
        number = {first: 0}
        self.access: list[Word] = [()]
        self._accepts: list[bool] = [first[0]]  # suffixes[0] is the empty trace
        self.delta: list[list[int]] = []
        i = 0
        while i < len(self.access):
            u = self.access[i]
            out = []
            for x in alphabet:
                r = row((*u, x))
                if r not in number:
                    if len(number) >= max_states:
                        raise RuntimeError(f"more than {max_states} residuals")
                    number[r] = len(self.access)
                    self.access.append((*u, x))
                    self._accepts.append(r[0])
                out.append(number[r])
            self.delta.append(out)
            i += 1
        self._index = {x: k for k, x in enumerate(alphabet)}

    @property
    def num_states(self) -> int:
        return len(self.access)

    @property
    def states(self) -> range:
        return range(self.num_states)

    @property
    def initial(self) -> int:
        return 0

    @property
    def accepting(self) -> frozenset[int]:
        return frozenset(q for q in self.states if self._accepts[q])

    def step(self, q: int, letter: Letter) -> int:
        return self.delta[q][self._index[frozenset(letter) & frozenset(self.atoms)]]


def residual_dfa(
    f: Formula,
    atoms: Sequence[str],
    check_len: int,
    *,
    samples: int = 0,
    sample_len: int = 0,
    seed: int = 0,
    max_rounds: int = 30,
) -> ResidualDFA:
    """The residual automaton of ``f`` (see :class:`ResidualDFA`), from the semantics alone.

    The test suffixes start as the traces of length 0 and 1; whenever the automaton
    disagrees with ``evaluate`` on a trace -- every trace up to ``check_len``, and
    ``samples`` random traces of length up to ``sample_len`` -- every suffix of the
    shortest such trace is added (as in Angluin's L*, with suffix-closed counterexamples)
    and the automaton rebuilt.  The result agrees with the semantics on all those traces.
    """
    from ldlf.semantics import evaluate

    atoms = tuple(sorted(atoms))
    truth = truth_table(f, atoms, check_len)
    rnd = random.Random(seed)
    alphabet = letters(atoms)
    for _ in range(samples):
        w = tuple(rnd.choice(alphabet) for _ in range(rnd.randint(0, sample_len)))
        if w not in truth:
            truth[w] = evaluate(f, list(w))
    suffixes: list[Word] = list(words(atoms, 1))
    for _ in range(max_rounds):
        hyp = ResidualDFA(f, atoms, suffixes)
        bad = [w for w in truth if truth[w] != (_run(hyp, w) in hyp.accepting)]
        if not bad:
            return hyp
        w = min(bad, key=len)
        suffixes += [w[i:] for i in range(len(w))]
    raise RuntimeError(f"no consistent residual automaton after {max_rounds} rounds")


def _run(dfa: ResidualDFA, w: Word) -> int:
    q = dfa.initial
    for x in w:
        q = dfa.step(q, x)
    return q
