"""Temporal goals for the product-MDP wrappers: resolving goal lists and caching DFAs.

A *goal* is a named LTLf/LDLf formula with a reward.  The wrappers accept goals as a
reward-specification file (docs/design.md, "Reward specification files"), or as a list whose items
are :class:`~ldlf.spec.RewardSpec` objects or ``(formula, reward)`` pairs (formula text or a
parsed :class:`~ldlf.Formula`).  :func:`resolve_goals` turns any of these into
:class:`Goal` objects, each with its minimal DFA taken from a :class:`DFACache`.

Caching: compiling is deterministic and canonical (the same formula gives the same DFA,
numbered the same way, in every process), so a cache can only save time, never change a
result.  :data:`DEFAULT_DFA_CACHE` is the process-wide cache the wrappers use when they are
given none; pass your own ``DFACache()`` to isolate (or to bound) the memory it holds.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ldlf import automata
from ldlf.automata import DFA
from ldlf.errors import ConfigError
from ldlf.formula import Formula
from ldlf.reader import parse
from ldlf.spec import RewardSpec, load_spec

#: goals over more atoms than this step symbolically instead of in a dense 2**atoms table
DENSE_TABLE_ATOMS = 12

__all__ = [
    "DFACache",
    "DEFAULT_DFA_CACHE",
    "Goal",
    "GoalItem",
    "Goals",
    "GoalViews",
    "resolve_goals",
]

#: one item of a goal list
GoalItem = RewardSpec | tuple[str | Formula, float]
#: what the wrappers accept as ``goals``
Goals = str | Path | Sequence[GoalItem]


class DFACache:
    """Compiled minimal DFAs (and their dense tables), keyed by formula.

    Formulas are interned nodes, so equal formulas are one key; text is parsed once and
    remembered too.  Share one cache between the environments of a vector (or rely on
    :data:`DEFAULT_DFA_CACHE`) so that each formula is compiled once per process.

    Example:
        >>> cache = DFACache()
        >>> cache.dfa("F a") is cache.dfa(parse("F a"))
        True
        >>> cache.table("F a").tolist()
        [[0, 1], [1, 1]]
    """

    def __init__(self) -> None:
        """An empty cache."""
        self._text: dict[str, Formula] = {}
        self._dfas: dict[Formula, DFA] = {}
        self._tables: dict[Formula, np.ndarray] = {}

    def formula(self, formula: str | Formula) -> Formula:
        """``formula`` parsed (text) or as given (a Formula).

        Raises:
            ldlf.ParseError: the text does not parse.
            TypeError: neither text nor a Formula.
        """
        if isinstance(formula, Formula):
            return formula
        if not isinstance(formula, str):
            raise TypeError(
                f"expected a formula as text or an ldlf Formula, actually: "
                f"{type(formula).__name__} {formula!r}"
            )
        f = self._text.get(formula)
        if f is None:
            f = self._text[formula] = parse(formula)
        return f

    def dfa(self, formula: str | Formula) -> DFA:
        """The minimal DFA of ``formula``, compiled on first use."""
        f = self.formula(formula)
        d = self._dfas.get(f)
        if d is None:
            d = self._dfas[f] = automata.compile(f)
        return d

    def table(self, formula: str | Formula) -> np.ndarray:
        """The read-only dense transition table ``[num_states, 2**len(atoms)]`` of the DFA."""
        f = self.formula(formula)
        t = self._tables.get(f)
        if t is None:
            t = self.dfa(f).table()
            t.flags.writeable = False
            self._tables[f] = t
        return t

    def step_table(self, formula: str | Formula) -> np.ndarray | None:
        """The dense table when the DFA has at most ``DENSE_TABLE_ATOMS`` atoms, else None.

        None tells :class:`~ldlf.rl.product.GoalProduct` to step that DFA symbolically: a dense
        table over 30 atoms would have 2**30 columns per state.
        """
        if len(self.dfa(formula).atoms) > DENSE_TABLE_ATOMS:
            return None
        return self.table(formula)

    def __len__(self) -> int:
        """The number of compiled formulas."""
        return len(self._dfas)

    def clear(self) -> None:
        """Forget everything (the next requests compile again)."""
        self._text.clear()
        self._dfas.clear()
        self._tables.clear()


#: the cache the wrappers use when given ``dfa_cache=None`` (one per process; results never
#: depend on it, see the module docstring)
DEFAULT_DFA_CACHE = DFACache()


@dataclass(frozen=True)
class Goal:
    """A resolved goal: name, formula, reward and minimal DFA.

    Attributes:
        name: unique among the goals of one wrapper.
        formula: the parsed formula.
        reward: paid on the steps the wrapper's ``reward_on`` rule selects.
        dfa: the minimal, canonically numbered DFA of ``formula``.
    """

    name: str
    formula: Formula
    reward: float
    dfa: DFA


def _reward(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"expected a numeric reward for {where}, actually: {value!r}")
    r = float(value)
    if not math.isfinite(r):
        raise ConfigError(f"expected a finite reward for {where}, actually: {value!r}")
    return r


def _items(goals: Goals) -> Sequence[object]:
    if isinstance(goals, str | Path):
        return load_spec(goals)
    if not isinstance(goals, Iterable):
        raise TypeError(
            f"expected goals as a spec-file path or a list of RewardSpec / "
            f"(formula, reward) pairs, actually: {type(goals).__name__}"
        )
    return list(goals)


def resolve_goals(goals: Goals, cache: DFACache | None = None) -> list[Goal]:
    """Goals from a spec-file path or a list of ``RewardSpec`` / ``(formula, reward)`` items.

    Args:
        goals: a spec-file path (``str`` or ``Path``), or a non-empty list whose items are
            :class:`~ldlf.spec.RewardSpec` or ``(formula, reward)`` pairs; a pair's name is
            ``goal<i>`` (its 0-based position).
        cache: where DFAs come from; :data:`DEFAULT_DFA_CACHE` when None.

    Returns:
        One :class:`Goal` per item, in order.

    Raises:
        ValueError: no goals, duplicate names, a non-finite reward.
        TypeError: an item that is neither a RewardSpec nor a ``(formula, reward)`` pair.
        ldlf.SpecError / ldlf.ParseError: a bad spec file or formula text.

    Example:
        >>> [(g.name, g.reward, g.dfa.num_states) for g in resolve_goals([("F a", 2.0)])]
        [('goal0', 2.0, 2)]
    """
    cache = DEFAULT_DFA_CACHE if cache is None else cache
    items = _items(goals)
    if not items:
        raise ConfigError("expected at least one goal, actually: an empty goal list")
    out: list[Goal] = []
    for i, item in enumerate(items):
        if isinstance(item, RewardSpec):
            name, formula, reward = item.name, item.formula, item.reward
        elif isinstance(item, tuple | list) and len(item) == 2:
            name = f"goal{i}"
            formula = cache.formula(item[0])
            reward = _reward(item[1], f"goal {i}")
        else:
            raise TypeError(
                f"expected goal {i} as a RewardSpec or a (formula, reward) pair, "
                f"actually: {type(item).__name__} {item!r}"
            )
        out.append(Goal(name, formula, reward, cache.dfa(formula)))
    names = [g.name for g in out]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise ConfigError(f"expected distinct goal names, actually: {dup} repeated")
    return out


class GoalViews:
    """Read-only views of a wrapper's goals, shared by the single and the vector wrapper.

    The class using it sets ``self.goals`` (a sequence of :class:`Goal`).
    """

    goals: Sequence[Goal]

    @property
    def dfas(self) -> tuple[DFA, ...]:
        """One minimal DFA per goal, in goal order."""
        return tuple(g.dfa for g in self.goals)

    @property
    def goal_names(self) -> tuple[str, ...]:
        """The goal names, in goal order."""
        return tuple(g.name for g in self.goals)

    @property
    def goal_rewards(self) -> tuple[float, ...]:
        """The reward ``r_i`` of each goal (``info["goal_rewards"]`` is what a step paid)."""
        return tuple(g.reward for g in self.goals)
