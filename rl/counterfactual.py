"""Counterfactual experience: one environment transition, replayed in every automaton state.

The goal automata do not influence the environment: from a transition ``(s, a, s')`` whose
new observation has the label ``ℓ``, the product MDP would have moved from *any* joint
automaton state ``q`` to ``δ(q, ℓ)``, with the reward and termination that the wrapper's rules
give that step (Toro Icarte et al., "Reward Machines: Exploiting Reward Function Structure in
Reinforcement Learning", JAIR 2022, Sec. 5.1: counterfactual reasoning, CRM).
:class:`Counterfactual` explores the joint automaton states of a
:class:`~ldlf.rl.product.GoalProduct` once, over the letters a labeler can emit, and turns a batch
of letters into the experience of every state at once, in array gathers:

* :attr:`Counterfactual.acting` -- the joint states in which an agent can act: the states
  after reading a first label at reset, and every successor of an acting state that does not
  end the episode.  Experience is produced for these states (the others never choose an
  action).
* :meth:`Counterfactual.experience` -- for letters ``[N]`` (one per sub-environment), the
  successors ``[N, K]``, goal rewards ``[N, K]`` and automaton-termination flags ``[N, K]``
  of the ``K`` acting states.

The rules are the product's (``reward_on``, ``terminate_on``): the tables are filled from
:meth:`GoalProduct.transition`, the very memo the wrappers step through, so a counterfactual
transition is by construction what the wrapper does when it is in that state (the property
tests check it against the wrappers driven into each state).  The base environment's reward,
termination and truncation are the same for every ``q``; the learner adds them.

Letters are *columns*: an index into :attr:`Counterfactual.letters`, the letter bitmasks over
the product's atoms.  :meth:`for_wrapper` uses the columns of a
:class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper` (its ``last_columns`` after a step) or,
for a :class:`~ldlf.rl.wrapper.TemporalGoalWrapper`, every letter over the goals' atoms (use
:meth:`column` on ``wrapper.label_mask(labels)``).

Several tasks (the reward-machine papers' multi-task setting: one goal set per episode, every
task learning from every transition) are :meth:`concatenate`-d into one table whose joint
states are numbered task after task.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.product import GoalProduct

__all__ = ["Counterfactual", "CounterfactualBatch"]

_MAX_ATOMS = 16  # the default letters are every subset of the atoms


@dataclass(frozen=True)
class CounterfactualBatch:
    """The experience of every acting state for a batch of letters.

    Attributes:
        states: ``[K]`` the acting joint states (ids of :class:`Counterfactual`).
        next_states: ``[N, K]`` the joint state reached from ``states[k]`` on letter ``n``.
        rewards: ``[N, K]`` the goal reward paid (the sum over goals).
        terminated: ``[N, K]`` whether the automata end the episode there.
    """

    states: np.ndarray
    next_states: np.ndarray
    rewards: np.ndarray
    terminated: np.ndarray


class Counterfactual:
    """The joint automaton states of a product and their transitions on every letter.

    Args:
        product: the product of the goal DFAs (e.g. ``wrapper.product``).
        letters: the letter bitmasks (over ``product.atoms``) that can occur, one per column;
            default every subset of the atoms (at most 16 atoms).
        start_letters: the letter masks the reset observation can have (default: any of
            ``letters``); e.g. ``[0]`` when episodes start on an unlabelled state, so that
            states entered only through a terminating step are not counted as acting.

    Attributes:
        product: the product (its memo is shared: exploring here fills the wrapper's memo).
        letters: ``tuple`` of letter masks; column ``c`` is ``letters[c]``.
        num_states: the number of joint states explored (ids ``0..num_states-1``, the ids of
            ``product``; 0 is the state before any letter).
        next: ``[num_states, C]`` successor ids.
        rewards: ``[num_states, C]`` goal reward paid (sum over goals).
        goal_rewards: ``[num_states, C, m]`` what each goal paid.
        terminated: ``[num_states, C]`` the automata end the episode after that step.
        automata: ``[num_states, m]`` the DFA states of each joint state (the wrapper's
            ``"automata"`` observation).
        satisfied: ``[num_states, m]`` which goals are satisfied in each joint state.
        starts: the joint states an episode can start in (after reading the reset label).
        acting: the joint states an agent can act in (sorted).

    Example:
        >>> from ldlf import automata
        >>> p = GoalProduct([automata.compile("!c U b")], [1.0])
        >>> cf = Counterfactual(p, start_letters=[0])   # letters {}, {b}, {c}, {b, c}
        >>> cf.acting.tolist(), cf.automata[cf.acting].tolist()
        ([0], [[0]])
        >>> batch = cf.experience(np.array([0, 1, 2]))   # letters {}, {b}, {c}
        >>> cf.automata[batch.next_states[:, 0]].tolist(), batch.rewards[:, 0].tolist()
        ([[0], [2], [1]], [0.0, 1.0, 0.0])
        >>> batch.terminated[:, 0].tolist()               # {b}: accepted, {c}: lost
        [False, True, True]
    """

    # set only on a table merged from several tasks (see ``concatenate``)
    offsets: np.ndarray
    tasks: tuple[Counterfactual, ...]

    def __init__(
        self,
        product: GoalProduct,
        letters: Sequence[int] | None = None,
        *,
        start_letters: Sequence[int] | None = None,
    ) -> None:
        """Explore every joint state reachable from the initial one over ``letters``."""
        if not isinstance(product, GoalProduct):
            raise TypeError(f"expected a GoalProduct, actually: {type(product).__name__}")
        if letters is None:
            if len(product.atoms) > _MAX_ATOMS:
                raise ConfigError(
                    f"expected at most {_MAX_ATOMS} atoms for the default letters (every "
                    f"subset), actually: {len(product.atoms)}; pass the letters that occur"
                )
            letters = range(1 << len(product.atoms))
        masks = tuple(int(x) for x in letters)
        full = (1 << len(product.atoms)) - 1
        if not masks or any(x < 0 or x & ~full for x in masks):
            raise ConfigError(
                f"expected letter masks in 0..{full} (over the atoms {list(product.atoms)}), "
                f"at least one, actually: {list(masks)}"
            )
        self.product = product
        self.letters: tuple[int, ...] = masks
        self._column = {x: c for c, x in reversed(list(enumerate(masks)))}
        # every joint id from 0 on: the product numbers states as it meets them, so this
        # closes over what is reachable (the ids are the product's, shared with the wrappers)
        rows: list[list[tuple[int, float, np.ndarray, bool]]] = []
        while len(rows) < product.num_explored:
            j = len(rows)
            row = []
            for x in masks:
                k, _, paid, per_goal, _, done, _ = product.transition(j, x)
                row.append((k, paid, per_goal, done))
            rows.append(row)
        n, m, nc = product.num_explored, len(product.dfas), len(masks)
        self.num_states = n
        self.next = np.zeros((n, nc), dtype=np.int64)
        self.rewards = np.zeros((n, nc))
        self.goal_rewards = np.zeros((n, nc, m))
        self.terminated = np.zeros((n, nc), dtype=bool)
        for j, row in enumerate(rows):
            for c, (k, paid, per_goal, done) in enumerate(row):
                self.next[j, c], self.rewards[j, c], self.terminated[j, c] = k, paid, done
                self.goal_rewards[j, c] = per_goal
        self.automata = np.array([product.states(j) for j in range(n)], dtype=np.int64)
        accepting = [d.accepting for d in product.dfas]
        self.satisfied = np.array(
            [[q in a for q, a in zip(product.states(j), accepting, strict=True)] for j in range(n)],
            dtype=bool,
        ).reshape(n, m)
        if start_letters is None:
            self.starts = np.unique(self.next[0])
        else:
            self.starts = np.unique([self.next[0, self.column(x)] for x in start_letters])
        acting = set(self.starts.tolist())
        stack = list(acting)
        while stack:
            j = stack.pop()
            for c in range(nc):
                k = int(self.next[j, c])
                if not self.terminated[j, c] and k not in acting:
                    acting.add(k)
                    stack.append(k)
        self.acting = np.array(sorted(acting), dtype=np.int64)
        for a in (self.next, self.rewards, self.goal_rewards, self.terminated, self.automata):
            a.flags.writeable = False
        self.satisfied.flags.writeable = False

    @classmethod
    def for_wrapper(
        cls, wrapper: Any, start_letters: Sequence[int] | None = None
    ) -> Counterfactual:
        """The counterfactual tables of a wrapper's product.

        For a :class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper` the columns are the
        wrapper's letter columns (``wrapper.column_masks``), so ``wrapper.last_columns`` after
        a step are letters of this table; otherwise every letter over the goals' atoms.
        ``start_letters``: as for the constructor.
        """
        product = getattr(wrapper, "product", None)
        if not isinstance(product, GoalProduct):
            raise TypeError(
                f"expected a product-MDP wrapper (with a GoalProduct .product), actually: "
                f"{type(wrapper).__name__}"
            )
        masks = getattr(wrapper, "column_masks", None)
        return cls(product, masks, start_letters=start_letters)

    @property
    def num_letters(self) -> int:
        """The number of letter columns."""
        return len(self.letters)

    def column(self, mask: int) -> int:
        """The column of letter ``mask`` (its first occurrence in :attr:`letters`).

        Raises:
            ConfigError: a letter that is not among the columns.
        """
        c = self._column.get(int(mask))
        if c is None:
            raise ConfigError(
                f"expected a letter mask among the columns {list(self.letters)}, actually: {mask}"
            )
        return c

    def joint_ids(self, automata: np.ndarray) -> np.ndarray:
        """The joint ids of automaton-state rows ``[N, m]`` (as in the ``"automata"`` obs).

        Raises:
            ConfigError: a row that is not an explored joint state; called on a
                :meth:`concatenate`-d table (use each task's table).
        """
        if hasattr(self, "tasks"):
            raise ConfigError("expected a single task's table, actually: a concatenated table")
        a = np.asarray(automata, dtype=np.int64).reshape(-1, self.automata.shape[1])
        dense = getattr(self, "_dense", None)
        if dense is None:
            # a dense map from the row-major index of the DFA states to the joint id
            self._nvec = np.asarray(self.product.nvec, dtype=np.int64)
            dense = self._dense = np.full(int(np.prod(self._nvec)), -1, dtype=np.int64)
            dense[np.ravel_multi_index(tuple(self.automata.T), tuple(self._nvec))] = np.arange(
                self.num_states
            )
        if a.size and ((a < 0).any() or (a >= self._nvec).any()):
            raise ConfigError(
                f"expected automaton states below {self._nvec.tolist()}, actually: {a}"
            )
        out = dense[np.ravel_multi_index(tuple(a.T), tuple(self._nvec))]
        if (out < 0).any():
            raise ConfigError(
                f"expected explored automaton states, actually: {a[out < 0][0].tolist()}"
            )
        return out

    def experience(self, columns: np.ndarray) -> CounterfactualBatch:
        """The transition of every acting state on each letter column of ``columns`` [N]."""
        cols = np.asarray(columns, dtype=np.int64).reshape(-1)
        if cols.size and (cols.min() < 0 or cols.max() >= self.num_letters):
            raise ConfigError(
                f"expected letter columns in 0..{self.num_letters - 1}, actually: "
                f"min {cols.min()}, max {cols.max()}"
            )
        q = self.acting
        return CounterfactualBatch(
            q,
            self.next[q[None, :], cols[:, None]],
            self.rewards[q[None, :], cols[:, None]],
            self.terminated[q[None, :], cols[:, None]],
        )

    @staticmethod
    def concatenate(tables: Sequence[Counterfactual]) -> Counterfactual:
        """Several tasks over the same letter columns as one table (block-diagonal).

        Task ``i``'s joint state ``j`` gets the id ``offsets[i] + j`` (``offsets`` is the
        attribute of the result); its transitions stay within the task.  ``automata`` and
        ``satisfied`` are not defined across tasks of different shapes: the result's are those
        of a one-column placeholder ``[[task]]`` and ``[[satisfied all]]``.

        Raises:
            ConfigError: no tables, or tables over different letters (their columns must mean
                the same labels; compare ``letters`` of products over the same atoms).
        """
        if not tables:
            raise ConfigError("expected at least one table, actually: none")
        nc = tables[0].num_letters
        if any(t.num_letters != nc for t in tables):
            raise ConfigError(
                f"expected tables over the same letter columns, actually: "
                f"{[t.num_letters for t in tables]} columns"
            )
        out = object.__new__(Counterfactual)
        offsets = np.cumsum([0] + [t.num_states for t in tables])
        out.product = tables[0].product
        out.letters = tables[0].letters
        out._column = dict(tables[0]._column)
        out.num_states = int(offsets[-1])
        out.next = np.concatenate([t.next + o for t, o in zip(tables, offsets, strict=False)])
        out.rewards = np.concatenate([t.rewards for t in tables])
        out.goal_rewards = np.concatenate([t.rewards[..., None] for t in tables])
        out.terminated = np.concatenate([t.terminated for t in tables])
        out.automata = np.concatenate(
            [np.full((t.num_states, 1), i, dtype=np.int64) for i, t in enumerate(tables)]
        )
        out.satisfied = np.concatenate(
            [t.satisfied.all(axis=1, keepdims=True) for t in tables]
        ).astype(bool)
        out.starts = np.concatenate([t.starts + o for t, o in zip(tables, offsets, strict=False)])
        out.acting = np.concatenate([t.acting + o for t, o in zip(tables, offsets, strict=False)])
        out.offsets = offsets[:-1]
        out.tasks = tuple(tables)
        return out
