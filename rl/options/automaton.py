"""Options derived from the goal automaton: one per edge between distinct automaton states.

This is the option set of hierarchical reward-machine learning (HRM, Toro Icarte et al.,
"Reward Machines", JAIR 2022, Sec. 5.2), built from a compiled LTLf/LDLf goal instead of a
hand-written machine.  The product MDP of :class:`~ldlf.rl.wrapper.TemporalGoalWrapper` has
states ``(s, q)``: an environment state and the joint state ``q`` of the goal automata.  For
every non-final ``q`` and every ``q' != q`` that some letter leads to, the option
``q -> q'`` has

* initiation set: the product states whose automaton state is ``q``;
* subgoal: the letters of the edge's guard (those that move ``q`` to ``q'``); entering one
  pays the option the pseudo-reward ``success_reward``;
* termination: on *any* change of the automaton state (success, or another edge taken:
  pseudo-reward ``failure_reward``) and at the end of the episode.

Since an option's subgoal is a property of the letter only, one environment transition
``(s, a, s', letter)`` tells every option what its pseudo-reward and termination would have
been (:meth:`AutomatonTable.outcomes`), whatever automaton state the agent was really in:
the options are learned off-policy from all experience (:mod:`ldlf.rl.options.hrm`).

The joint automaton is laid out as dense arrays over letter masks (:class:`AutomatonTable`),
explored from the product's initial state with the rules of :class:`~ldlf.rl.product.
GoalProduct` (same rewards, same termination), so the table and the wrappers agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ldlf.automata import DFA
from ldlf.rl.product import GoalProduct

__all__ = [
    "AutomatonOption",
    "AutomatonTable",
    "OptionOutcomes",
    "automaton_options",
    "option_outcomes",
    "MAX_TABLE_ATOMS",
]

#: the table has ``2**atoms`` columns: more atoms than this is refused
MAX_TABLE_ATOMS = 16


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class AutomatonTable:
    """The reachable joint automaton of some goals as dense arrays over letter masks.

    Joint states are numbered as :class:`~ldlf.rl.product.GoalProduct` numbers them (0 is
    the tuple of initial states); letters are bitmasks over :attr:`atoms` (bit ``i`` is
    ``atoms[i]``).

    Attributes:
        product: the explored product.
        atoms: the sorted union of the goals' atoms.
        next: ``[num_states, 2**len(atoms)]`` successor joint state.
        reward: ``[num_states, 2**len(atoms)]`` goal reward paid on that transition.
        done: ``[num_states]`` whether entering the state ends an episode (the product's
            termination rule).
        satisfied: ``[num_states]`` whether every goal is satisfied in the state.
        nvec: the number of states of each goal's DFA.
    """

    product: GoalProduct
    atoms: tuple[str, ...]
    next: np.ndarray
    reward: np.ndarray
    done: np.ndarray
    satisfied: np.ndarray
    nvec: np.ndarray

    @classmethod
    def from_dfas(
        cls,
        dfas: Sequence[DFA],
        rewards: Sequence[float] | None = None,
        *,
        reward_on: str = "accepting",
        terminate_on: str = "sink_or_accept",
    ) -> AutomatonTable:
        """Explore the product of ``dfas`` (rewards default to 1 each) on every letter.

        Example:
            >>> from ldlf import automata
            >>> t = AutomatonTable.from_dfas([automata.compile("F(a & X F b)")])
            >>> t.atoms, t.num_states, t.next[0].tolist()
            (('a', 'b'), 3, [0, 1, 0, 1])
        """
        rewards = [1.0] * len(dfas) if rewards is None else list(rewards)
        product = GoalProduct(dfas, rewards, reward_on=reward_on, terminate_on=terminate_on)
        return cls.from_product(product)

    @classmethod
    def from_product(cls, product: GoalProduct) -> AutomatonTable:
        """Explore every joint state of ``product`` reachable on some letters.

        Raises:
            ValueError: more than :data:`MAX_TABLE_ATOMS` atoms.
        """
        k = len(product.atoms)
        if k > MAX_TABLE_ATOMS:
            raise ValueError(f"expected goals over at most {MAX_TABLE_ATOMS} atoms, actually: {k}")
        rows: list[list[int]] = []
        paid: list[list[float]] = []
        done: list[bool] = [product.done(product.states(0))]
        frontier = 0
        while frontier < product.num_explored:
            nxt_row, paid_row = [], []
            for mask in range(1 << k):
                j, _, reward, _, _, is_done, _ = product.transition(frontier, mask)
                nxt_row.append(j)
                paid_row.append(reward)
                if j == len(done):
                    done.append(bool(is_done))
            rows.append(nxt_row)
            paid.append(paid_row)
            frontier += 1
        accepting = [d.accepting for d in product.dfas]
        satisfied = [
            all(q in a for q, a in zip(product.states(j), accepting, strict=True))
            for j in range(product.num_explored)
        ]
        return cls(
            product,
            product.atoms,
            _readonly(np.array(rows, dtype=np.int64)),
            _readonly(np.array(paid, dtype=np.float64)),
            _readonly(np.array(done, dtype=bool)),
            _readonly(np.array(satisfied, dtype=bool)),
            product.nvec,
        )

    @property
    def num_states(self) -> int:
        """The number of reachable joint states."""
        return int(self.next.shape[0])

    def states_of(self, joint: int) -> tuple[int, ...]:
        """The DFA states of a joint state."""
        return self.product.states(joint)

    def joint_lookup(self) -> np.ndarray:
        """``lookup[ravel_multi_index(states, nvec)]`` = joint id, -1 where unreachable.

        Turns the wrappers' ``"automata"`` observations ``[B, m]`` into joint ids with one
        gather (see :meth:`joint_of`).
        """
        lookup = np.full(int(np.prod(self.nvec)), -1, dtype=np.int64)
        for j in range(self.num_states):
            lookup[np.ravel_multi_index(self.states_of(j), tuple(self.nvec))] = j
        return lookup

    def joint_of(self, automata: np.ndarray) -> np.ndarray:
        """Joint ids ``[B]`` of automaton-state rows ``[B, m]`` (as the wrappers observe them).

        Raises:
            ValueError: a row that is not a reachable joint state.
        """
        lookup = self.__dict__.get("_lookup")
        if lookup is None:
            lookup = self.joint_lookup()
            object.__setattr__(self, "_lookup", lookup)
        a = np.asarray(automata, dtype=np.int64).reshape(-1, len(self.nvec))
        if a.size and ((a < 0) | (a >= self.nvec)).any():
            bad = a[int(np.flatnonzero(((a < 0) | (a >= self.nvec)).any(axis=1))[0])].tolist()
            raise ValueError(
                f"expected automaton states below {self.nvec.tolist()}, actually: {bad}"
            )
        ids = lookup[np.ravel_multi_index(a.T, tuple(self.nvec))]
        if ids.size and ids.min() < 0:
            bad = a[int(np.flatnonzero(ids < 0)[0])].tolist()
            raise ValueError(f"expected reachable automaton states, actually: {bad}")
        return ids

    def letter_weights(self, atoms: Sequence[str]) -> np.ndarray:
        """Per column of a labeler over ``atoms``, its bit in this table's letters (0: unused).

        ``labels @ weights`` turns a boolean label matrix ``[B, len(atoms)]`` into masks.
        """
        bits = self.product.bits
        return np.array([bits.get(a, 0) for a in atoms], dtype=np.int64)

    def mask_of(self, letter: set[str] | frozenset[str]) -> int:
        """The mask of a letter (a set of atom names; others ignored)."""
        return self.product.letter_mask(letter)


@dataclass(frozen=True)
class AutomatonOption:
    """The option of one automaton edge ``source -> target`` (joint ids, ``source != target``).

    Attributes:
        index: position in the option set.
        source: the joint state where it may start.
        target: the joint state that is its subgoal.
        guard: the letters of the edge, as a formula (for one goal, the DFA's guard text).
        name: ``"q<source>-><target>"`` in the goals' own DFA state numbers (for several
            goals, tuples: ``"q(0,0)->(1,0)"``); the joint ids are the product's.
    """

    index: int
    source: int
    target: int
    guard: str
    name: str


def _state_text(table: AutomatonTable, joint: int) -> str:
    states = table.states_of(joint)
    return str(states[0]) if len(states) == 1 else "(" + ",".join(map(str, states)) + ")"


def _guard_text(table: AutomatonTable, source: int, target: int) -> str:
    dfas = table.product.dfas
    if len(dfas) == 1:
        (q,), (q2,) = table.states_of(source), table.states_of(target)
        parts = [g for g, t in dfas[0].transitions(q) if t == q2]
        if len(parts) == 1:
            return parts[0]
        return " | ".join(f"({g})" if " | " in g else g for g in parts)
    letters = []
    for mask in np.flatnonzero(table.next[source] == target).tolist():
        atoms = [a for i, a in enumerate(table.atoms) if mask >> i & 1]
        letters.append("{" + ", ".join(atoms) + "}")
    return "letters " + " ".join(letters)


def automaton_options(table: AutomatonTable) -> tuple[AutomatonOption, ...]:
    """One option per edge ``q -> q'`` (``q' != q``) out of every state that does not end
    the episode, ordered by source then target (by their DFA states).

    Example:
        >>> from ldlf import automata
        >>> t = AutomatonTable.from_dfas([automata.compile("F(a & X F b)")])
        >>> [(o.name, o.guard) for o in automaton_options(t)]
        [('q0->1', 'a'), ('q1->2', 'b')]
    """
    out: list[AutomatonOption] = []
    order = sorted(range(table.num_states), key=table.states_of)
    for q in order:
        if table.done[q]:
            continue
        for q2 in sorted(set(table.next[q].tolist()) - {q}, key=table.states_of):
            name = f"q{_state_text(table, q)}->{_state_text(table, q2)}"
            out.append(AutomatonOption(len(out), q, q2, _guard_text(table, q, q2), name))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class OptionOutcomes:
    """What a batch of letters means to every option (arrays ``[B, num_options]``).

    Attributes:
        pseudo_reward: ``success_reward`` where the letter is the option's subgoal,
            ``failure_reward`` where it moves the option's source state elsewhere,
            ``step_reward`` otherwise.
        success: the letter moves the option's source to its target.
        terminate: the letter moves the option's source state (to any other state).
    """

    pseudo_reward: np.ndarray
    success: np.ndarray
    terminate: np.ndarray


def option_outcomes(
    table: AutomatonTable,
    options: Sequence[AutomatonOption],
    masks: np.ndarray,
    *,
    success_reward: float = 1.0,
    failure_reward: float = 0.0,
    step_reward: float = 0.0,
) -> OptionOutcomes:
    """Pseudo-rewards and terminations of every option for a batch of letter masks ``[B]``.

    Example:
        >>> from ldlf import automata
        >>> t = AutomatonTable.from_dfas([automata.compile("F(a & X F b)")])
        >>> out = option_outcomes(t, automaton_options(t), np.array([0, 1, 2]))
        >>> out.pseudo_reward.tolist(), out.terminate.tolist()
        ([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [[False, False], [True, False], [False, True]])
    """
    source = np.array([o.source for o in options], dtype=np.int64)
    target = np.array([o.target for o in options], dtype=np.int64)
    m = np.asarray(masks, dtype=np.int64).reshape(-1, 1)
    nxt = table.next[source[None, :], m]  # [B, O]
    success = nxt == target[None, :]
    terminate = nxt != source[None, :]
    reward = np.where(success, success_reward, np.where(terminate, failure_reward, step_reward))
    return OptionOutcomes(reward, success, terminate)
