"""Tabular Q-learning over the product MDP, with or without counterfactual experience (CRM).

The table is ``Q[s, q, a]``: ``s`` the index of the (discrete) base observation, ``q`` the
global joint automaton state of :class:`~ldlf.rl.agents.offpolicy.ProductTasks`, ``a`` the action.
Every vector step of every task is one batch of transitions ``(s, q, a, r, s', q')``; the
update is one-step Q-learning (Watkins 1989)::

    Q[s, q, a] += α (r + γ (1 - terminated) max_b Q[s', q', b] - Q[s, q, a])

Truncated steps (a time limit) are bootstrapped; terminated ones are not.  With
``counterfactual=True`` (CRM, Toro Icarte et al. JAIR 2022, Sec. 5.1) each transition updates
``Q[s, q_k, a]`` for *every* acting automaton state ``q_k`` of every task, with the successor,
reward and termination the wrapper's rules give from ``q_k`` on the same letter
(:class:`~ldlf.rl.counterfactual.Counterfactual`).  Entries that several sub-environments update in
the same step move by the mean of their errors (a batch of identical states must not
overshoot).

Exploration is ε-greedy with ties broken at random, the table starts at ``q_init`` (the
papers' optimistic 2.0).  Seeded: the environments' first reset and the one numpy generator
of the action choices.

Observations are indexed by :class:`RoundedIndex`: coordinates on an integer grid (cells,
headings as cos/sin of multiples of 90 degrees), e.g. ``RoundedIndex.for_space(space)``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from gymnasium import spaces

from ldlf.errors import ConfigError
from ldlf.rl.agents.config import QConfig
from ldlf.rl.agents.offpolicy import ProductLearner
from ldlf.rl.agents.policy import QTablePolicy
from ldlf.rl.agents.records import EpisodeRecord
from ldlf.rl.agents.tables import TableModule
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

__all__ = ["QConfig", "TabularQ", "RoundedIndex", "QProgress", "MAX_TABLE_CELLS"]

#: the most grid cells a :class:`RoundedIndex` numbers (its tables have this many rows)
MAX_TABLE_CELLS = 10_000_000


@dataclass(frozen=True)
class QProgress:
    """What :meth:`TabularQ.learn` reports every ``log_every`` steps.

    Attributes:
        step: environment steps so far (all tasks and sub-environments).
        episodes: episodes finished so far.
        success_rate: over the last 100 episodes (nan before any).
        updates: table entries updated so far.
        cpu_seconds: process CPU time spent in ``learn``.
        update: vector steps so far (each one batch of table updates).
    """

    step: int
    episodes: int
    success_rate: float
    updates: int
    cpu_seconds: float
    update: int = 0

    def progress(self) -> str:
        """The learner's part of a progress line."""
        return f"table_updates {self.updates}"


def _count(n: int) -> str:
    """``n`` for a message: digits up to a trillion, then about ``1.03e+354``."""
    return (
        f"{n:,}"
        if n < 10**12
        else f"about {float(n):.3g}"
        if n < 10**300
        else f"10^{len(str(n)) - 1}"
    )


class RoundedIndex:
    """Discrete observations: every coordinate rounded to an integer in ``[low, high]``.

    Args:
        low: the integer lower bound of each coordinate.
        high: the integer upper bound of each coordinate.

    Raises:
        ConfigError: (when called) an observation off the integer grid or out of bounds.

    Example:
        >>> ix = RoundedIndex([0, 0, -1, -1], [9, 6, 1, 1])   # Sapientino: x, y, cos, sin
        >>> ix.size, ix(np.array([[0.0, 0.0, -1.0, 0.0], [1.0, 0.0, 6e-17, 1.0]])).tolist()
        (630, [1, 68])
    """

    def __init__(
        self, low: Sequence[float] | np.ndarray, high: Sequence[float] | np.ndarray
    ) -> None:
        """Set up the grid (see the class docstring)."""
        lo = np.asarray(low, dtype=np.float64).ravel()
        hi = np.asarray(high, dtype=np.float64).ravel()
        if lo.shape != hi.shape or not lo.size or (hi < lo).any():
            raise ConfigError(f"expected bounds low <= high, actually: {lo}, {hi}")
        if (np.round(lo) != lo).any() or (np.round(hi) != hi).any():
            raise ConfigError(f"expected integer bounds, actually: {lo}, {hi}")
        # the size in Python integers: a large space must be refused, not overflow int64
        size = math.prod(int(b) - int(a) + 1 for a, b in zip(lo, hi, strict=True))
        if size > MAX_TABLE_CELLS:
            shown = ", ".join(f"{a:g}..{b:g}" for a, b in list(zip(lo, hi, strict=True))[:4])
            raise ConfigError(
                f"the observation space is too large for a table: expected at most "
                f"{MAX_TABLE_CELLS:,} grid cells, actually: {_count(size)} ({lo.size} coordinates "
                f"in [{shown}{', ...' if lo.size > 4 else ''}]); use --algo dqn"
            )
        self.low = lo.astype(np.int64)
        self.dims = (hi - lo).astype(np.int64) + 1
        self.size = size
        #: the same as :attr:`size` (a :class:`~ldlf.rl.agents.product_states.StateIndex`)
        self.num_states = size
        self._strides = np.array(
            [int(np.prod(self.dims[i + 1 :])) for i in range(len(self.dims))], dtype=np.int64
        )

    @classmethod
    def for_space(cls, space: spaces.Space[Any]) -> RoundedIndex:
        """The grid of a bounded ``Box`` (rounded outwards), ``Discrete`` or ``MultiDiscrete``.

        Raises:
            ConfigError: another space, an unbounded ``Box``, or a space of more than
                :data:`MAX_TABLE_CELLS` cells ("the observation space is too large for a
                table").

        Example:
            >>> RoundedIndex.for_space(spaces.Discrete(5, start=1)).size
            5
        """
        if isinstance(space, spaces.Discrete):
            return cls([int(space.start)], [int(space.start) + int(space.n) - 1])
        if isinstance(space, spaces.MultiDiscrete):
            n = np.asarray(space.nvec, dtype=np.int64).ravel()
            return cls(np.zeros_like(n), n - 1)
        if not isinstance(space, spaces.Box) or not space.is_bounded():
            raise ConfigError(
                f"expected a bounded Box, Discrete or MultiDiscrete observation space for a "
                f"table, actually: {space}"
            )
        return cls(np.floor(space.low + 0.5), np.ceil(space.high - 0.5))

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """The index of each observation row ``[N, d]`` -> ``[N]``."""
        x = np.asarray(obs, dtype=np.float64).reshape(-1, len(self.dims))
        r = np.round(x)
        if np.abs(x - r).max(initial=0.0) > 1e-4:
            raise ConfigError(
                "expected observations on an integer grid for a tabular learner, actually: "
                f"{x[np.abs(x - r).max(axis=1) > 1e-4][0].tolist()}"
            )
        k = r.astype(np.int64) - self.low
        if (k < 0).any() or (k >= self.dims).any():
            raise ConfigError(f"expected observations within the bounds, actually: {x[0].tolist()}")
        return k @ self._strides


class TabularQ(ProductLearner[QProgress]):
    """Tabular Q-learning over one or several product tasks (see the module docstring).

    Args:
        tasks: a :class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper` or several over the
            same base environment kind (see :class:`~ldlf.rl.agents.offpolicy.ProductTasks`).
        config: the settings.
        seed: seeds the first reset of every task and the action choices.
        index: the observation index; default ``RoundedIndex.for_space`` of the base
            observation space.
        start_letters: passed to :class:`~ldlf.rl.agents.offpolicy.ProductTasks`.
        schedule: with several tasks, ``"parallel"`` steps every task's sub-environments at
            every step; ``"round_robin"`` steps one task at a time and moves to the next one
            when an episode ends (the papers' multi-task runs, one environment per task).

    Example:
        >>> from ldlf.rl.envs import SapientinoVectorEnv, order_formula
        >>> from ldlf.rl.labelers import IndexLabeler
        >>> base = SapientinoVectorEnv(4, max_episode_steps=50)
        >>> env = VectorTemporalGoalWrapper(base, [(order_formula(base.colors), 1.0)],
        ...                                 IndexLabeler("beep_color_index", base.map_colors))
        >>> agent = TabularQ(env, QConfig(), seed=0)
        >>> agent.q.shape, agent.learn(400)[-1].step
        ((630, 4, 5), 400)
    """

    def __init__(
        self,
        tasks: VectorTemporalGoalWrapper | Sequence[VectorTemporalGoalWrapper],
        config: QConfig | None = None,
        *,
        seed: int = 0,
        index: Callable[[np.ndarray], np.ndarray] | None = None,
        start_letters: Sequence[int] | None = (0,),
        schedule: str = "parallel",
    ) -> None:
        """Build the table and reset the tasks."""
        if schedule not in ("parallel", "round_robin"):
            raise ConfigError(
                f"expected schedule 'parallel' or 'round_robin', actually: {schedule!r}"
            )
        self.schedule = schedule
        self._active = 0
        self.config = QConfig() if config is None else config
        super().__init__(tasks, seed=seed, start_letters=start_letters)
        first = self.product.tasks[0]
        obs_space = first.single_observation_space["obs"]  # type: ignore[index]
        self.index = RoundedIndex.for_space(obs_space) if index is None else index
        size = getattr(self.index, "size", None)
        if size is None:
            raise ConfigError("expected an observation index with a .size (number of indices)")
        self.num_obs = int(size)
        A = self.product.num_actions
        entries = self.num_obs * self.product.num_states * A
        if entries > MAX_TABLE_CELLS * 4:
            raise ConfigError(
                f"the observation space is too large for a table: expected at most "
                f"{MAX_TABLE_CELLS * 4:,} table entries, actually: {entries:,} ({self.num_obs:,} "
                f"observations x {self.product.num_states} automaton states x {A} actions); "
                "use --algo dqn"
            )
        self.q = np.full((self.num_obs, self.product.num_states, A), self.config.q_init)
        #: the table as a module (shares memory with :attr:`q`; saved as ``model.pt``)
        self.network = TableModule("q-table", q=self.q)
        self.reset_tasks()

    def observe(self, obs: np.ndarray) -> np.ndarray:
        """The table index of each observation."""
        return self.index(obs)

    # -- saving and restoring the run (ldlf train --resume) ---------------------------------
    def get_state(self) -> dict[str, Any]:
        """Everything :meth:`learn` continues from, except the environments' own state."""
        arrays = [[torch.from_numpy(np.array(a)) for a in st] for st in self._state]
        return {
            "q": torch.from_numpy(self.q.copy()),
            "rng": self.rng.bit_generator.state,
            "global_step": self.global_step,
            "num_updates": self.num_updates,
            "vector_steps": self.vector_steps,
            "active": self._active,
            "state": arrays,
            "trackers": [
                [torch.from_numpy(t.ret.copy()), torch.from_numpy(t.length.copy())]
                for t in self._trackers
            ],
            "episodes": [dataclasses.astuple(e) for e in self.episodes],
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Continue from a :meth:`get_state` of an agent built with the same settings."""
        q = np.asarray(state["q"], dtype=np.float64)
        if q.shape != self.q.shape:
            raise ConfigError(f"expected a table of shape {self.q.shape}, actually: {q.shape}")
        self.q[...] = q  # in place: the TableModule shares it
        self.rng.bit_generator.state = state["rng"]
        self.global_step = int(state["global_step"])
        self.num_updates = int(state["num_updates"])
        self.vector_steps = int(state["vector_steps"])
        self._active = int(state["active"])
        self._state = [
            (np.asarray(s, np.int64), np.asarray(j, np.int64), np.asarray(r, bool))
            for s, j, r in state["state"]
        ]
        for tracker, (ret, length) in zip(self._trackers, state["trackers"], strict=True):
            tracker.ret = np.asarray(ret, np.float64).copy()
            tracker.length = np.asarray(length, np.int64).copy()
        self.episodes = [EpisodeRecord(*e) for e in state["episodes"]]

    # -- acting ---------------------------------------------------------------------------
    def act(self, s: np.ndarray, q: np.ndarray, greedy: bool = False) -> np.ndarray:
        """ε-greedy (or greedy) actions for states ``s`` [N] and joint ids ``q`` [N]."""
        values = self.q[s, q]
        noise = self.rng.random(values.shape) * 1e-9  # random tie-breaking
        best = np.argmax(values + noise, axis=1)
        if greedy or self.config.epsilon == 0.0:
            return best
        explore = self.rng.random(len(s)) < self.config.epsilon
        rand = self.rng.integers(0, values.shape[1], size=len(s))
        return np.where(explore, rand, best)

    def policy(self, greedy: bool = True, seed: int = 0, task: int = 0) -> QTablePolicy:
        """The policy of the live table on task ``task``: its largest entry, ties at random.

        ``greedy=False``: ε-greedy with ``config.epsilon``.  See :mod:`ldlf.rl.agents.policy`.
        """
        return QTablePolicy(
            self.q,
            self.observe,
            lambda automata: self.product.global_ids(task, automata),
            greedy=greedy,
            epsilon=self.config.epsilon,
            seed=seed,
        )

    # -- learning -------------------------------------------------------------------------
    def update(
        self,
        s: np.ndarray,
        q: np.ndarray,
        a: np.ndarray,
        r: np.ndarray,
        s2: np.ndarray,
        q2: np.ndarray,
        term: np.ndarray,
    ) -> None:
        """One Q-learning step on flat arrays of transitions ``(s, q, a, r, s', q', term)``.

        Entries that occur several times move by ``α`` times the mean of their errors.
        """
        c = self.config
        A = self.q.shape[2]
        target = r + c.gamma * np.where(term, 0.0, self.q[s2, q2].max(axis=1))
        flat = (s * self.q.shape[1] + q) * A + a
        qf = self.q.reshape(-1)
        delta = target - qf[flat]
        uniq, inv = np.unique(flat, return_inverse=True)
        if len(uniq) == len(flat):
            qf[flat] += c.learning_rate * delta
        else:
            mean = np.bincount(inv, weights=delta) / np.bincount(inv)
            qf[uniq] += c.learning_rate * mean
        self.num_updates += len(flat)

    def _step(self, ended: list[EpisodeRecord]) -> None:
        """One vector step of every task (or the active one, round robin) and the updates."""
        table = self.product.table
        acting = self.product.acting
        tasks = range(len(self.product.tasks))
        if self.schedule == "round_robin":
            tasks = range(self._active, self._active + 1)
        for t in tasks:
            _, q, _ = self._state[t]
            st = self.advance(t, self.act(self._state[t][0], q), ended)
            valid = st.valid
            n_valid = int(valid.sum())
            if n_valid and self.config.counterfactual:
                cols = st.wrapper.last_columns[valid]
                base_r = np.asarray(st.info["base_reward"], dtype=np.float64)[valid]
                base_term = st.wrapper.last_base_terminated[valid]
                k = len(acting)
                nxt = table.next[acting[None, :], cols[:, None]]  # [n, K]
                rew = table.rewards[acting[None, :], cols[:, None]] + base_r[:, None]
                ter = table.terminated[acting[None, :], cols[:, None]] | base_term[:, None]
                self.update(
                    np.repeat(st.obs[valid], k),
                    np.tile(acting, n_valid),
                    np.repeat(st.actions[valid], k),
                    rew.reshape(-1),
                    np.repeat(st.next_obs[valid], k),
                    nxt.reshape(-1),
                    ter.reshape(-1),
                )
            elif n_valid:
                self.update(
                    st.obs[valid],
                    st.heads[valid],
                    st.actions[valid],
                    st.reward[valid],
                    st.next_obs[valid],
                    st.next_heads[valid],
                    st.terminated[valid],
                )
            if self.schedule == "round_robin" and bool(self._state[t][2][valid].any()):
                self._active = (self._active + 1) % len(self.product.tasks)

    def report(self, cpu_seconds: float) -> QProgress:
        """The progress record of now."""
        return QProgress(
            self.global_step,
            len(self.episodes),
            self.success_rate(),
            self.num_updates,
            cpu_seconds,
            self.vector_steps,
        )
