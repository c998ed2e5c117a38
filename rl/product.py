"""The synchronous product of the goal DFAs, explored lazily, with rewards and termination.

The product MDP wrappers run one DFA per goal over the same trace of labels.  Their joint
state is a tuple of canonical DFA states; :class:`GoalProduct` numbers the joint states it
meets (0 is the tuple of initial states, before any letter) and memoises, per joint state
and letter bitmask, everything a step of the wrapper needs: the successor, the automaton
observation, the reward paid, the per-goal rewards, the satisfaction flags and the
termination flag.  A wrapper step is therefore one dictionary lookup; the work of stepping
the DFAs (a dense-table lookup per goal) is done once per distinct transition.

Letters are bitmasks over :attr:`GoalProduct.atoms`, the sorted union of the goals' atoms.
A goal over at most :data:`DENSE_TABLE_ATOMS` atoms steps in its dense ``2**atoms`` table;
a goal over more steps its DFA symbolically (:meth:`~ldlf.automata.DFA.step_mask`: a walk of at
most one diagram node per atom, memoised per state and letter), so goals over 30-100 atoms
work: the cost is paid once per distinct (state, letter), see ``benchmarks/wrapper_atoms.py``.
The arrays handed out are shared between steps and read-only, so that they can go into
observations and ``info`` without a copy per step (replay buffers copy what they store).

Reward rules (``reward_on``):

* ``"accepting"`` -- goal i pays ``r_i`` at every step after which its automaton is in an
  accepting state, i.e. the trace read so far satisfies ``φ_i`` (the seed paper's rule);
* ``"enter"`` -- goal i pays ``r_i`` at the steps whose letter moves its automaton from a
  rejecting into an accepting state.

Termination rules (``terminate_on``), checked on the joint state after each step:

* ``"sink_or_accept"`` -- every goal is *decided*: its automaton is in an accepting state or
  in a rejecting sink (e.g. the Sapientino order goal ends on completion and on a wrong
  colour; note that a goal accepting from the start, such as ``G !lava``, counts as decided);
* ``"trap"`` -- every automaton is in a trap state (accepting trap or rejecting sink): the
  rewards can no longer change;
* ``"sink"`` -- some automaton is in a rejecting sink (some goal can no longer be met);
* ``"never"`` -- the automata never end an episode.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from ldlf.automata import DFA
from ldlf.errors import ConfigError
from ldlf.rl.goals import DENSE_TABLE_ATOMS, DFACache, Goal

__all__ = [
    "GoalProduct",
    "REWARD_ON",
    "TERMINATE_ON",
    "Transition",
    "check_rules",
    "DENSE_TABLE_ATOMS",
]

REWARD_ON = ("accepting", "enter")
TERMINATE_ON = ("sink_or_accept", "trap", "sink", "never")


class Transition(NamedTuple):
    """One memoised step of the product on one letter (the arrays are shared, read-only)."""

    #: the successor's joint id
    next: int
    #: ``[m]`` the DFA states of the successor (the ``"automata"`` observation)
    automata: np.ndarray
    #: the reward paid by the goals (sum over goals)
    reward: float
    #: ``[m]`` what each goal paid
    goal_rewards: np.ndarray
    #: ``[m]`` which goals are satisfied in the successor
    satisfied: np.ndarray
    #: the termination rule ends the episode in the successor
    done: bool
    #: the successor's memo of transitions by letter mask (``GoalProduct.succ[next]``)
    successors: dict[int, Transition]


def check_rules(reward_on: str, terminate_on: str) -> None:
    """Raise :class:`~ldlf.ConfigError` unless both are rule names of the module docstring.

    Example:
        >>> check_rules("enter", "never")
        >>> check_rules("accept", "never")
        Traceback (most recent call last):
        ...
        ldlf.errors.ConfigError: expected reward_on in ('accepting', 'enter'), actually: 'accept'
    """
    if reward_on not in REWARD_ON:
        raise ConfigError(f"expected reward_on in {REWARD_ON}, actually: {reward_on!r}")
    if terminate_on not in TERMINATE_ON:
        raise ConfigError(f"expected terminate_on in {TERMINATE_ON}, actually: {terminate_on!r}")


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


class GoalProduct:
    """The lazily explored product of goal DFAs (see the module docstring).

    Args:
        dfas: one DFA per goal.
        rewards: one reward per goal.
        reward_on: ``"accepting"`` or ``"enter"``.
        terminate_on: ``"sink_or_accept"``, ``"trap"``, ``"sink"`` or ``"never"``.
        tables: the dense table of each DFA, or None for a DFA to be stepped symbolically
            (when not given: a table for DFAs over at most :data:`DENSE_TABLE_ATOMS`
            atoms, symbolic steps for the others).

    Example:
        >>> from ldlf import automata
        >>> p = GoalProduct([automata.compile("F a")], [1.0])
        >>> t = p.transition(0, p.letter_mask({"a"}))
        >>> t.automata.tolist(), t.reward, t.satisfied.tolist(), t.done
        ([1], 1.0, [True], True)
    """

    def __init__(
        self,
        dfas: Sequence[DFA],
        rewards: Sequence[float],
        *,
        reward_on: str = "accepting",
        terminate_on: str = "sink_or_accept",
        tables: Sequence[np.ndarray | None] | None = None,
    ) -> None:
        """Set up the product (no joint state beyond the initial one is built yet)."""
        check_rules(reward_on, terminate_on)
        if len(dfas) != len(rewards) or not dfas:
            raise ConfigError(
                f"expected one reward per DFA, at least one DFA, actually: "
                f"{len(dfas)} DFAs and {len(rewards)} rewards"
            )
        self.dfas: tuple[DFA, ...] = tuple(dfas)
        self.rewards: np.ndarray = _readonly(np.array(rewards, dtype=np.float64))
        self.reward_on = reward_on
        self.terminate_on = terminate_on
        self.atoms: tuple[str, ...] = tuple(sorted({a for d in self.dfas for a in d.atoms}))
        #: atom name -> its bit in a letter mask over :attr:`atoms`
        self.bits: dict[str, int] = {a: 1 << i for i, a in enumerate(self.atoms)}
        self.nvec: np.ndarray = _readonly(
            np.array([d.num_states for d in self.dfas], dtype=np.int64)
        )
        if tables is None:
            tables = [d.table() if len(d.atoms) <= DENSE_TABLE_ATOMS else None for d in self.dfas]
        if len(tables) != len(self.dfas):
            raise ValueError(
                f"expected one table (or None) per DFA, actually: {len(tables)} for "
                f"{len(self.dfas)} DFAs"
            )
        self._tables: list[list[list[int]] | None] = [
            None if t is None else np.asarray(t).tolist() for t in tables
        ]
        # per goal, the bit of the union mask of each of its atoms (to project letters)
        self._proj: list[tuple[tuple[int, int], ...]] = [
            tuple((self.bits[a], 1 << j) for j, a in enumerate(d.atoms)) for d in self.dfas
        ]
        self._accepting = [d.accepting for d in self.dfas]
        self._sinks = [d.sinks for d in self.dfas]
        self._traps = [frozenset(q for q in d.states if d.is_trap(q)) for d in self.dfas]
        self._ids: dict[tuple[int, ...], int] = {}
        self._tuples: list[tuple[int, ...]] = []
        self._arrays: list[np.ndarray] = []
        #: per joint id, the memoised transitions by letter mask (read by the wrappers)
        self.succ: list[dict[int, Transition]] = []
        self._id(tuple(d.initial for d in self.dfas))

    @classmethod
    def of_goals(
        cls,
        goals: Sequence[Goal],
        cache: DFACache,
        *,
        reward_on: str = "accepting",
        terminate_on: str = "sink_or_accept",
    ) -> GoalProduct:
        """The product of resolved goals, with the dense tables kept by ``cache`` (or None)."""
        return cls(
            [g.dfa for g in goals],
            [g.reward for g in goals],
            reward_on=reward_on,
            terminate_on=terminate_on,
            tables=[cache.step_table(g.formula) for g in goals],
        )

    def _id(self, states: tuple[int, ...]) -> int:
        j = self._ids.get(states)
        if j is None:
            j = self._ids[states] = len(self._tuples)
            self._tuples.append(states)
            self._arrays.append(_readonly(np.array(states, dtype=np.int64)))
            self.succ.append({})
        return j

    def joint_of(self, states: Sequence[int]) -> int:
        """The joint id of the DFA states ``states`` (numbered now if not met yet).

        Example:
            >>> from ldlf import automata
            >>> p = GoalProduct([automata.compile("F a")], [1.0])
            >>> p.joint_of([0]), p.joint_of([1]), p.states(1)
            (0, 1, (1,))
        """
        t = tuple(int(q) for q in states)
        if len(t) != len(self.dfas) or any(
            not 0 <= q < d.num_states for q, d in zip(t, self.dfas, strict=True)
        ):
            raise ConfigError(
                f"expected one state per goal within {self.nvec.tolist()}, actually: {list(t)}"
            )
        return self._id(t)

    def satisfied(self, states: Sequence[int]) -> np.ndarray:
        """Which goals accept in the joint state ``states``, ``[m]`` bool."""
        return np.array([q in a for q, a in zip(states, self._accepting, strict=True)])

    @property
    def num_explored(self) -> int:
        """The number of joint states met so far."""
        return len(self._tuples)

    def states(self, joint: int) -> tuple[int, ...]:
        """The DFA states of joint state ``joint``."""
        return self._tuples[joint]

    def letter_mask(self, letter: Sequence[str] | set[str] | frozenset[str]) -> int:
        """The mask of a letter over :attr:`atoms` (other atoms are ignored)."""
        if isinstance(letter, str):
            raise TypeError(f"expected a letter as a set of atom names, actually: {letter!r}")
        bits = self.bits
        return sum(bits.get(a, 0) for a in set(letter))

    def done(self, states: Sequence[int]) -> bool:
        """Whether the termination rule ends an episode in the joint state ``states``."""
        rule = self.terminate_on
        if rule == "never":
            return False
        if rule == "sink":
            return any(q in s for q, s in zip(states, self._sinks, strict=True))
        if rule == "trap":
            return all(q in t for q, t in zip(states, self._traps, strict=True))
        return all(
            q in a or q in s for q, a, s in zip(states, self._accepting, self._sinks, strict=True)
        )

    def transition(self, joint: int, mask: int) -> Transition:
        """Step every DFA of joint state ``joint`` on the letter ``mask``; memoised."""
        t = self.succ[joint].get(mask)
        if t is not None:
            return t
        before = self._tuples[joint]
        after = []
        for q, table, proj, dfa in zip(before, self._tables, self._proj, self.dfas, strict=True):
            local = 0
            for union_bit, bit in proj:
                if mask & union_bit:
                    local |= bit
            after.append(dfa.step_mask(q, local) if table is None else table[q][local])
        nxt = tuple(after)
        sat = np.array([q in a for q, a in zip(nxt, self._accepting, strict=True)])
        if self.reward_on == "enter":
            was = np.array([q in a for q, a in zip(before, self._accepting, strict=True)])
            paying = sat & ~was
        else:
            paying = sat
        per_goal = np.where(paying, self.rewards, 0.0)
        j = self._id(nxt)
        t = Transition(
            j,
            self._arrays[j],
            float(per_goal.sum()),
            _readonly(per_goal),
            _readonly(sat),
            self.done(nxt),
            self.succ[j],
        )
        self.succ[joint][mask] = t
        return t
