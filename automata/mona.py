"""MONA's DFA formats: write the external format, read it and ``mona -w`` output back.

MONA (Klarlund & Møller) builds automata for M2L-Str; LTLf2DFA compiles LTLf and PPLTL
through it.  Two textual forms are in use:

* the **external format** -- what ``mona -xw`` prints and ``export(...)`` writes, read by
  MONA's ``import(...)``, by ``dfa2dot`` and by the MONA DFA library::

      MONA DFA
      number of variables: 2
      variables: A B
      orders: 2 2
      states: 4
      initial: 0
      bdd nodes: 6
      final: -1 -1 -1 1          (per state: 1 accepting, -1 rejecting, 0 don't care)
      behaviour: 0 1 4 5         (per state: its BDD root)
      bdd:
       -1 1 0                    (a leaf: go to state 1)
       0 0 2                     (variable 0, low node, high node)
       ...
      end

* the **listing** of ``mona -w`` (what LTLf2DFA reads): ``DFA for formula with free
  variables: A B``, ``Initial state: 0``, ``Accepting states: ...``, then one line per
  cube, ``State 1: 0X1 -> state 2``.

In M2L-Str MONA's automaton first reads one extra symbol before the string's letters, so its
state 0 has a single successor for every symbol, and that successor is the state of the empty
string.  :func:`to_mona` writes that leading state; :func:`from_mona` steps over it and returns
the minimal, canonically numbered :class:`DFA`, so reading back what LTLf2DFA/MONA built for a
formula gives exactly ``automata.compile`` of it when the languages agree.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from ldlf import formula as F
from ldlf.automata.bdd import MTBDD
from ldlf.automata.dfa import DFA
from ldlf.automata.edges import Edge, dfa_of_diagrams, from_edges
from ldlf.automata.flat import Flat, from_dfa
from ldlf.automata.minimize import canonical, reachable_part, refine
from ldlf.automata.reading import DEFAULT_MAX_STATES, Located
from ldlf.errors import AutomatonError, AutomatonTextError
from ldlf.formula import FACTORY

__all__ = ["to_mona", "from_mona"]

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def to_mona(dfa: DFA) -> str:
    """``dfa`` in MONA's external format (as ``mona -xw`` writes it; ``dfa2dot`` reads it).

    The variables are the atoms (in order, second-order as in M2L-Str); state 0 is MONA's
    leading state, and state q + 1 is the DFA's state q.

    Raises:
        AutomatonError: an atom name is not a MONA identifier (letters, digits, ``_``).

    Example:
        >>> from ldlf import automata
        >>> print(automata.compile("F a").to_mona())  # doctest: +NORMALIZE_WHITESPACE
        MONA DFA
        number of variables: 1
        variables: a
        orders: 2
        states: 3
        initial: 0
        bdd nodes: 3
        final: -1 -1 1
        behaviour: 0 2 1
        bdd:
         -1 1 0
         -1 2 0
         0 0 1
        end
    """
    bad = [a for a in dfa.atoms if not _NAME.match(a)]
    if bad:
        raise AutomatonError(
            f"expected atom names that are MONA identifiers ([A-Za-z_][A-Za-z0-9_]*), "
            f"actually: {bad}"
        )
    n = dfa.num_states
    # rows 0..n-1: the leaves "go to MONA state s + 1"; then the diagram rows, shifted
    leaf_row = list(range(n))

    def ref(c: int) -> int:
        return leaf_row[-1 - c] if c < 0 else n + c

    rows = [f" -1 {s + 1} 0" for s in range(n)]
    rows += [f" {v} {ref(lo)} {ref(hi)}" for v, lo, hi in dfa.nodes]
    behaviour = [leaf_row[dfa.initial]] + [ref(r) for r in dfa.roots]
    final = ["-1"] + ["1" if q in dfa.accepting else "-1" for q in dfa.states]
    lines = [
        "MONA DFA",
        f"number of variables: {len(dfa.atoms)}",
        "variables: " + " ".join(dfa.atoms),
        "orders: " + " ".join("2" for _ in dfa.atoms),
        f"states: {n + 1}",
        "initial: 0",
        f"bdd nodes: {len(rows)}",
        "final: " + " ".join(final),
        "behaviour: " + " ".join(map(str, behaviour)),
        "bdd:",
        *rows,
        "end",
    ]
    return "\n".join(lines) + "\n"


def _cube(names: list[str], bits: str, where: str) -> F.Formula:
    lits = [
        FACTORY.atom(a) if b == "1" else FACTORY.not_(FACTORY.atom(a))
        for a, b in zip(names, bits, strict=True)
        if b != "X"
    ]
    return FACTORY.and_(*lits)


def _names(text: str, rename: Callable[[str], str], at: Located, line: int) -> list[str]:
    names = [rename(v) for v in text.split()]
    bad = [v for v in names if not _NAME.match(v)]
    if bad:
        raise at.error(f"expected MONA variable names, actually: {bad[0]!r}", line)
    return names


def _external(
    lines: list[str], i: int, rename: Callable[[str], str], at: Located, max_states: int
) -> DFA:
    """The automaton of the external format whose fields start at line index ``i``."""
    fields: dict[str, tuple[str, int]] = {}
    while i < len(lines) and lines[i].strip() != "bdd:":
        key, sep, value = lines[i].partition(":")
        if not sep:
            raise at.error(f"expected 'field: value', actually: {lines[i]!r}", i + 1)
        fields[key.strip()] = (value, i + 1)
        i += 1
    for key in ("number of variables", "variables", "states", "final", "behaviour"):
        if key not in fields:
            raise at.error(f"expected a MONA field '{key}:', actually: missing")

    def ints(key: str, what: str, **bounds: int) -> list[int]:
        value, line = fields[key]
        return [at.integer(x, what, line, **bounds) for x in value.split()]

    names = _names(fields["variables"][0], rename, at, fields["variables"][1])
    (nvars,) = ints("number of variables", "the number of variables", low=0) or [-1]
    if nvars != len(names):
        raise at.error(
            f"expected {nvars} names in 'variables:', actually: {len(names)}",
            fields["variables"][1],
        )
    final = ints("final", "a 'final' entry (-1, 0 or 1)", low=-1, high=1)
    behaviour = ints("behaviour", "a BDD row", low=0)
    count = ints("states", "the number of states", low=1)
    line_n = fields["states"][1]
    if len(count) != 1:
        raise at.error(f"expected one number after 'states:', actually: {len(count)}", line_n)
    n = count[0]
    at.states(n, min(len(final), len(behaviour)), max_states, "'states:'", line_n)
    if len(final) != n or len(behaviour) != n:
        raise at.error(
            f"expected {n} entries in MONA's 'final' and 'behaviour', actually: "
            f"{len(final)} and {len(behaviour)}",
            line_n,
        )
    initial = 0
    if "initial" in fields:
        value, at_line = fields["initial"]
        initial = at.integer(value.strip(), "the initial state", at_line, low=0, high=n - 1)
    rows: list[tuple[int, int, int]] = []
    where: list[int] = []
    for j, line in enumerate(lines[i + 1 :], start=i + 2):
        if line.strip() == "end":
            break
        parts = line.split()
        if len(parts) != 3:
            raise at.error(f"expected a BDD row 'var low high', actually: {line!r}", j)
        v = at.integer(parts[0], "a variable index", j, low=-1, high=nvars - 1)
        lo = at.integer(parts[1], "a state" if v == -1 else "a BDD row", j, low=0)
        hi = at.integer(parts[2], "a BDD row", j, low=0)
        if v == -1 and lo >= n:
            raise at.error(f"expected a state in 0..{n - 1} in a BDD leaf, actually: {lo}", j)
        rows.append((v, lo, hi))
        where.append(j)
    else:
        raise at.error("expected MONA's closing 'end', actually: end of text", len(lines))
    for q, r in enumerate(behaviour):
        if r >= len(rows):
            raise at.error(
                f"expected state {q}'s behaviour to be a BDD row in 0..{len(rows) - 1}, "
                f"actually: {r}",
                fields["behaviour"][1],
            )
    for j, (v, lo, hi) in zip(where, rows, strict=True):
        # an ordered diagram: a child tests a later variable, so no row can reach itself
        for child in () if v == -1 else (lo, hi):
            if child >= len(rows) or (rows[child][0] != -1 and rows[child][0] <= v):
                raise at.error(
                    f"expected the children of a BDD row to be rows that test a later "
                    f"variable than {v} (or leaves), actually: {child}",
                    j,
                )
    atoms = sorted(set(names))
    return _diagrams(atoms, [atoms.index(a) for a in names], rows, behaviour, final, initial)


def _diagrams(
    atoms: list[str],
    var_map: list[int],
    rows: list[tuple[int, int, int]],
    behaviour: list[int],
    final: list[int],
    initial: int,
) -> DFA:
    """The DFA of MONA's ordered diagram ``rows``: one pass per row, children first."""
    mgr = MTBDD(len(atoms))
    t, f = mgr.leaf(True), mgr.leaf(False)
    memo_pair: dict[tuple[int, int], int] = {}
    memo_pick: dict[tuple[int, int], int] = {}
    made: dict[int, int] = {}
    # in_order[v]: MONA's variables v, v + 1, ... are in the atoms' order
    in_order = [True] * (len(var_map) + 1)
    for w in range(len(var_map) - 2, -1, -1):
        in_order[w] = in_order[w + 1] and var_map[w] < var_map[w + 1]
    # leaves, then rows by decreasing variable: a child tests a later variable, so it is made
    # first
    for r in sorted(range(len(rows)), key=lambda r: (rows[r][0] != -1, -rows[r][0])):
        v, lo, hi = rows[r]
        if v == -1:
            made[r] = mgr.leaf(lo)
            continue
        a, b, x = made[lo], made[hi], var_map[v]
        if in_order[v]:
            made[r] = mgr.node(x, a, b)  # MONA's order is the atoms' order from v on
            continue
        # otherwise if-then-else by apply: the pairs (low, high), then the atom picks one
        pair = mgr.apply(lambda p, q: (p, q), a, b, memo_pair)
        atom = mgr.node(x, f, t)
        made[r] = mgr.apply(lambda c, pq: pq[1] if c else pq[0], atom, pair, memo_pick)
    roots = [made[r] for r in behaviour]
    accepting = [q for q in range(len(final)) if final[q] == 1]
    return dfa_of_diagrams(mgr, atoms, roots, accepting, initial)


_TRANSITION = re.compile(r"State ([0-9]+):\s*([01X]*)\s*->\s*state ([0-9]+)\Z", re.ASCII)


def _listing(lines: list[str], rename: Callable[[str], str], at: Located, max_states: int) -> DFA:
    head = next(
        (j for j, ln in enumerate(lines) if ln.startswith("DFA for formula with free variables:")),
        None,
    )
    if head is None:
        raise at.error(
            "expected MONA output ('MONA DFA' or 'DFA for formula with free variables:'), "
            "actually: neither (was MONA run with -w or -xw?)"
        )
    names = _names(lines[head].partition(":")[2], rename, at, head + 1)
    initial: tuple[str, int] | None = None
    accepting: tuple[str, int] | None = None
    count: tuple[str, int] | None = None
    found: list[tuple[int, str, str, str]] = []
    for j, line in enumerate(lines, start=1):
        if line.startswith("Initial state:"):
            initial = (line.partition(":")[2].strip(), j)
        elif line.startswith("Accepting states:"):
            accepting = (line.partition(":")[2], j)
        elif line.startswith("Automaton has"):
            words = line.split()
            count = (words[2] if len(words) > 2 else "", j)
        elif line.startswith("State "):
            m = _TRANSITION.match(line.strip())
            if m is None:
                raise at.error(f"expected 'State I: BITS -> state J', actually: {line!r}", j)
            if len(m[2]) != len(names):
                raise at.error(f"expected {len(names)} symbols of 0, 1, X, actually: {m[2]!r}", j)
            found.append((j, m[1], m[2], m[3]))
    if initial is None or accepting is None or count is None:
        raise at.error(
            "expected MONA's 'Initial state:', 'Accepting states:' and 'Automaton has N states' "
            "lines, actually: one is missing"
        )
    n = at.integer(count[0], "the number of states", count[1])
    at.states(n, len(found), max_states, "'Automaton has N states'", count[1])
    q0 = at.integer(initial[0], "the initial state", initial[1], low=0, high=n - 1)
    acc = [
        at.integer(x, "an accepting state", accepting[1], low=0, high=n - 1)
        for x in accepting[0].split()
    ]
    edges: list[Edge] = []
    for j, q, bits, t in found:
        source = at.integer(q, "a state", j, low=0, high=n - 1)
        target = at.integer(t, "a state", j, low=0, high=n - 1)
        where = f"{at.filename or '<string>'}:{j}"
        edges.append((source, _cube(names, bits, where), target, where))
    try:
        return from_edges(sorted(set(names)), n, edges, acc, q0)
    except AutomatonTextError:
        raise
    except AutomatonError as err:  # the cubes of a state overlap or leave a letter out
        raise at.error(str(err)) from None


def from_mona(
    text: str,
    *,
    lower: bool = False,
    filename: str | None = None,
    max_states: int = DEFAULT_MAX_STATES,
) -> DFA:
    """The minimal DFA of an automaton MONA wrote (external format or ``mona -w`` listing).

    MONA's leading state (which reads the extra first symbol of M2L-Str) is stepped over, so
    the result's initial state is that of the empty trace; "don't care" states reject.

    Args:
        text: the output of ``mona -xw`` (or an exported ``.dfa`` file), or of ``mona -w``.
        lower: lower-case MONA's variable names (LTLf2DFA upper-cases the atoms).
        filename: named in error messages (``FILE:LINE: ...``) when given.
        max_states: refuse a text that declares more states than this.

    Raises:
        AutomatonTextError: the text is neither format, or is malformed; the message names
            the file and the line (an :class:`~ldlf.errors.AutomatonError`).
        StateLimitError: the text declares more than ``max_states`` states.

    Example:
        >>> from ldlf import automata
        >>> d = automata.compile("a S b")
        >>> from_mona(d.to_mona()) == d
        True
    """
    lines = [ln.rstrip() for ln in text.splitlines()]
    rename: Callable[[str], str] = str.lower if lower else (lambda s: s)
    first = next((ln.strip() for ln in lines if ln.strip()), "")
    at = Located(filename)
    if first == "MONA DFA":
        skip = next(j for j, ln in enumerate(lines) if ln.strip() == "MONA DFA")
        raw = _external(lines, skip + 1, rename, at, max_states)
    else:
        raw = _listing(lines, rename, at, max_states)
    lead = raw.roots[raw.initial]
    if lead >= 0:
        raise at.error(
            f"expected MONA's initial state {raw.initial} to go to one state on every "
            "symbol (M2L-Str), actually: its successor depends on the symbol"
        )
    tables = from_dfa(raw, {a: i for i, a in enumerate(raw.atoms)})
    start = Flat(tables.var, tables.lo, tables.hi, tables.roots, tables.accepting, -1 - lead)
    return canonical(raw.atoms, refine(reachable_part(start)))
