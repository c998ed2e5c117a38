"""``automata.compile``: LTLf/LDLf formula → minimal, complete, canonically numbered DFA.

Two constructions, chosen per formula:

* **monolithic** -- on-the-fly determinisation of LDLf2NFA for the whole formula
  (:mod:`ldlf.automata.construct`), then minimisation;
* **compositional** -- for a top-level conjunction or disjunction (after translation to
  core LDLf in NNF), compile each operand, minimise it, and combine the minimal automata
  two at a time, smallest first, by an on-the-fly product that is minimised again.  The
  intermediate automata stay as small as the minimal automata of the partial
  conjunctions, where the monolithic subset construction may first build every
  combination of the operands' obligations (``GF p1 | … | GF pn``: 2 states instead of 2^n
  explored).  This is the compositional idea that makes Lydia fast, applied only where it
  can pay.

``strategy="auto"`` (the default) takes the compositional route exactly for top-level
∧/∨ of two or more operands, recursively, and the monolithic one elsewhere.
Pure-past (PPLTL) formulas take neither: :mod:`ldlf.automata.past` builds their DFA directly.
"""

from __future__ import annotations

import contextlib
import gc
import heapq
from collections.abc import Iterator
from typing import Literal

from ldlf import formula as F
from ldlf.atoms import atoms as atoms_of
from ldlf.automata.construct import explore
from ldlf.automata.dfa import DFA
from ldlf.automata.flat import Flat
from ldlf.automata.minimize import canonical, refine
from ldlf.automata.ops import combine
from ldlf.automata.past import compile_past
from ldlf.delta import prepare
from ldlf.errors import StateLimitError
from ldlf.past import reading
from ldlf.printer import short_text
from ldlf.reader import parse

__all__ = ["compile", "Strategy"]

Strategy = Literal["auto", "monolithic", "compositional"]


def compile(
    formula: F.Formula | str,
    *,
    max_states: int | None = None,  # noqa: A001
    strategy: Strategy = "auto",
) -> DFA:
    """Compile a formula (or formula text) to its minimal DFA.

    Args:
        formula: an ldlf formula, or text in the formula syntax.
        max_states: give up with :class:`ldlf.AutomatonError` when a construction step
            reaches more states than this (protects against state explosion).
        strategy: ``"auto"``, ``"monolithic"`` or ``"compositional"`` (see the module).

    Returns:
        The minimal complete DFA over the formula's atoms (sorted), numbered canonically.

    Raises:
        ParseError: the text does not parse.
        StateLimitError: the state limit was exceeded (an :class:`ldlf.AutomatonError`).

    Example:
        >>> from ldlf import automata
        >>> dfa = automata.compile("F(a & X b)")
        >>> dfa.num_states, dfa.accepts([{"a"}, {"b"}]), dfa.accepts([{"b"}])
        (3, True, False)
    """
    if strategy not in ("auto", "monolithic", "compositional"):
        raise ValueError(
            f"expected strategy 'auto', 'monolithic' or 'compositional', actually: {strategy!r}"
        )
    f = parse(formula) if isinstance(formula, str) else formula
    if not isinstance(f, F.Formula):
        raise TypeError(f"expected a formula or formula text, actually: {type(f).__name__}")
    if reading(f) == "past":  # PPLTL: the direct deterministic construction (automata/past.py)
        return compile_past(f, max_states=max_states)
    label = short_text(f)
    # the alphabet is the formula's own atoms, also those that simplification removed
    # (e.g. `a M false` is ff): the automaton ignores them but users and products see them
    atoms = tuple(sorted(atoms_of(f)))
    with _no_cyclic_gc():
        core = prepare(f)
        if strategy == "monolithic" or not isinstance(core, (F.And, F.Or)):
            aut = _monolithic(core, atoms, max_states, label)
        else:
            aut = _build(core, atoms, max_states, label)
        return canonical(atoms, aut)


@contextlib.contextmanager
def _no_cyclic_gc() -> Iterator[None]:
    """Pause the cycle collector while an automaton is built.

    A large construction allocates millions of small tuples and lists and frees none of
    them in cycles; every allocation burst would otherwise trigger collections that scan
    everything built so far (15-20 % of the time on 2^18-state automata).  Reference
    counting still frees memory; the previous setting is restored on the way out.
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _monolithic(
    core: F.Formula,
    atoms: tuple[str, ...],
    max_states: int | None,
    label: str,
    index: dict[str, int] | None = None,
) -> Flat:
    return refine(
        explore(core, max_states=max_states, atoms=atoms, prepared=True, label=label, index=index)
    )


def _build(
    core: F.Formula,
    atoms: tuple[str, ...],
    max_states: int | None,
    label: str,
    index: dict[str, int] | None = None,
) -> Flat:
    conj = isinstance(core, F.And)
    index = {a: i for i, a in enumerate(atoms)} if index is None else index  # one per compile
    heap: list[tuple[int, int, Flat]] = []
    for i, part in enumerate(core.args):
        # operands of operands alternate ∧/∨, so this recursion is as deep as that nesting
        d = (
            _build(part, atoms, max_states, label, index)
            if isinstance(part, (F.And, F.Or))
            else _monolithic(
                part, atoms, max_states, f"{label} (operand {short_text(part, 40)})", index
            )
        )
        heap.append((d.num_states, i, d))
    heapq.heapify(heap)
    tick = len(heap)

    def exceeded() -> StateLimitError:
        return StateLimitError(
            f"expected at most {max_states} states, but a product for {label} reached more"
        )

    while len(heap) > 1:
        _, _, a = heapq.heappop(heap)
        _, _, b = heapq.heappop(heap)
        c, _ = combine(a, b, _and if conj else _or, limit=max_states, exceeded=exceeded)
        c = refine(c)
        heapq.heappush(heap, (c.num_states, tick, c))
        tick += 1
    return heap[0][2]


def _and(x: bool, y: bool) -> bool:
    return x and y


def _or(x: bool, y: bool) -> bool:
    return x or y
