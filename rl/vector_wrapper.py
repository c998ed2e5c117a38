"""VectorTemporalGoalWrapper: the product MDP for a batched environment, in array operations.

The same product as :class:`ldlf.rl.wrapper.TemporalGoalWrapper` (same observations, rewards,
termination and ``info`` arrays, see :mod:`ldlf.rl.product` for the rules), computed for all
sub-environments at once.  Each sub-environment's automata are one *joint* state of the
lazily explored :class:`~ldlf.rl.product.GoalProduct`; a step is a handful of gathers in a joint
transition table ``next[joint * columns + letter]`` and in per-transition / per-state arrays
(rewards, automaton states, satisfaction, termination), whatever the number of goals.  The
table is filled on demand from the product's memo, so only transitions that occur are ever
computed.  A vector of single-env wrappers in a ``SyncVectorEnv`` and this wrapper over the
equivalent batched env agree step for step.

Requirements on the base vector environment: gymnasium's ``NEXT_STEP`` autoreset mode (a
sub-environment that ended is reset by the next ``step`` call, which ignores its action and
returns reward 0), and ``reset(options={"reset_mask": mask})`` for partial resets -- the
wrapper uses it for the sub-environments that *its* automata ended.  Both
``rl.envs.SapientinoVectorEnv`` and gymnasium's ``SyncVectorEnv`` qualify.

The labeler is batched: ``labeler(obs, info)`` returns a boolean matrix
``[num_envs, len(labeler.atoms)]`` (``labeler.atoms`` names its columns), e.g.
:class:`ldlf.rl.labelers.IndexLabeler`; a labeler with an ``indices(info)`` method (one atom index
per sub-environment, -1 for none) is read without the matrix.  A matrix labeler may have up
to 16 atoms (its letters index ``2**atoms`` table columns).

After ``reset`` and every ``step``, :attr:`VectorTemporalGoalWrapper.last_columns` holds the
letter each sub-environment's automata read, as a column of :attr:`column_masks` (the letter
bitmasks over ``product.atoms``): what :class:`ldlf.rl.counterfactual.Counterfactual` replays in
every other automaton state; ``last_base_terminated`` the base environment's own
termination at the last step (the returned ``terminated`` also includes the automata's).

``info`` holds, as gymnasium vector infos, ``"automata"`` ``[num_envs, m]``,
``"goal_rewards"`` ``[num_envs, m]``, ``"satisfied"`` ``[num_envs, m]`` and
``"base_reward"`` ``[num_envs]``, each with its ``"_<key>"`` mask (all True).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv, VectorWrapper
from gymnasium.vector.utils import batch_space

from ldlf.errors import ConfigError
from ldlf.rl.goals import DEFAULT_DFA_CACHE, DFACache, Goals, GoalViews, resolve_goals
from ldlf.rl.product import GoalProduct, check_rules
from ldlf.rl.wrapper import LabelError

__all__ = ["VectorTemporalGoalWrapper", "BatchLabeler"]

_INFO_KEYS = ("automata", "goal_rewards", "satisfied", "base_reward")
_MAX_MATRIX_ATOMS = 16  # a matrix labeler's letters index 2**atoms table columns


class BatchLabeler(Protocol):
    """``labeler(obs, info) -> bool array [num_envs, len(atoms)]`` with an ``atoms`` tuple."""

    atoms: tuple[str, ...]

    def __call__(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        """The labels of every sub-environment."""
        ...


class VectorTemporalGoalWrapper(GoalViews, VectorWrapper):
    """The batched product MDP (see the module docstring).

    Args:
        env: a vector environment (``NEXT_STEP`` autoreset, ``reset_mask`` support).
        goals: as for :class:`~ldlf.rl.wrapper.TemporalGoalWrapper`.
        labeler: a batched labeler (see the module docstring).
        reward_on: ``"accepting"`` or ``"enter"``.
        terminate_on: ``"sink_or_accept"``, ``"trap"``, ``"sink"`` or ``"never"``.
        dfa_cache: where compiled DFAs come from (default
            :data:`ldlf.rl.goals.DEFAULT_DFA_CACHE`).
        strict_labels: raise :class:`~ldlf.rl.wrapper.LabelError` when a column of the labeler
            that no goal mentions is true (default: ignore such atoms).

    Example:
        >>> from ldlf.rl.envs import SapientinoVectorEnv, order_formula
        >>> from ldlf.rl.labelers import IndexLabeler
        >>> base = SapientinoVectorEnv(4)
        >>> env = VectorTemporalGoalWrapper(base, [(order_formula(base.colors), 1.0)],
        ...                                 IndexLabeler("beep_color_index", base.map_colors))
        >>> obs, info = env.reset(seed=0)
        >>> obs["automata"].tolist(), env.single_observation_space["automata"]
        ([[0], [0], [0], [0]], MultiDiscrete([4]))
    """

    # the joint transition table (allocated and grown by _alloc, filled by _fill)
    _next: np.ndarray  # [rows * columns] next joint state, -1 = not computed yet
    _paid: np.ndarray  # [rows * columns] reward of the transition
    _per_goal: np.ndarray  # [rows * columns, goals] reward of each goal
    _states_of: np.ndarray  # [rows, goals] automaton states of a joint state
    _sat_of: np.ndarray  # [rows, goals] which goals accept there
    _done_of: np.ndarray  # [rows] the product ends there

    def __init__(
        self,
        env: VectorEnv,
        goals: Goals,
        labeler: BatchLabeler,
        *,
        reward_on: str = "accepting",
        terminate_on: str = "sink_or_accept",
        dfa_cache: DFACache | None = None,
        strict_labels: bool = False,
    ) -> None:
        """Compile the goals and build the batched tables (see the class docstring)."""
        super().__init__(env)
        check_rules(reward_on, terminate_on)  # before any goal is compiled
        mode = env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
        if mode != AutoresetMode.NEXT_STEP:
            raise ConfigError(
                f"expected a vector env with autoreset_mode NEXT_STEP, actually: {mode}"
            )
        atoms = getattr(labeler, "atoms", None)
        if not callable(labeler) or atoms is None:
            raise TypeError(
                f"expected a batched labeler: labeler(obs, info) -> bool array "
                f"with an atoms attribute, actually: {type(labeler).__name__}"
            )
        cache = DEFAULT_DFA_CACHE if dfa_cache is None else dfa_cache
        self.goals = resolve_goals(goals, cache)
        self.reward_on, self.terminate_on = reward_on, terminate_on
        self.labeler = labeler
        self.labeler_atoms: tuple[str, ...] = tuple(atoms)
        self.strict_labels = bool(strict_labels)
        self.product = GoalProduct.of_goals(
            self.goals, cache, reward_on=reward_on, terminate_on=terminate_on
        )
        self.nvec = self.product.nvec
        bits = self.product.bits
        atom_bits = [bits.get(a, 0) for a in self.labeler_atoms]
        self._unknown = np.array([b == 0 for b in atom_bits])  # atoms no goal mentions
        self._indices = getattr(labeler, "indices", None)
        k = len(self.labeler_atoms)
        if self._indices is not None:
            # column j: the letter {atom j}; column k (index -1): the empty letter
            self._col_masks = [*atom_bits, 0]
            self._col_of_index = np.append(np.arange(k), k).astype(np.int64)
        else:
            if k > _MAX_MATRIX_ATOMS:
                raise ConfigError(
                    f"expected a matrix labeler with at most {_MAX_MATRIX_ATOMS} "
                    f"atoms, actually: {k}"
                )
            # column c: the letter whose atoms are the set bits of c
            self._col_masks = [
                sum(b for j, b in enumerate(atom_bits) if c >> j & 1) for c in range(1 << k)
            ]
            self._col_weight = (1 << np.arange(k)).astype(np.int64)
        self._nc = len(self._col_masks)
        #: the letter column each sub-environment read at the last reset or step
        self.last_columns = np.full(env.num_envs, self._nc - 1, dtype=np.int64)
        #: whether the *base* environment terminated each sub-environment at the last step
        self.last_base_terminated = np.zeros(env.num_envs, dtype=bool)
        n = env.num_envs
        self.single_observation_space = spaces.Dict(
            {
                "automata": spaces.MultiDiscrete(self.nvec.copy()),
                "obs": env.single_observation_space,
            }
        )
        self.observation_space = batch_space(self.single_observation_space, n)
        self._alloc(8)
        self._j = np.zeros(n, dtype=np.int64)  # joint state of each sub-environment
        self._done = np.zeros(n, dtype=bool)  # ended at the last step (either cause)
        self._base_done = np.zeros(n, dtype=bool)  # ended by the base env itself

    # -- the joint transition table, filled on demand from the memoised product --------------
    def _alloc(self, rows: int) -> None:
        """(Re)allocate the per-joint-state and per-transition arrays for ``rows`` states."""
        m, nc = len(self.goals), self._nc
        old = getattr(self, "_rows", 0)
        grow = {
            "_next": (np.full(rows * nc, -1, dtype=np.int64), nc),
            "_paid": (np.zeros(rows * nc), nc),
            "_per_goal": (np.zeros((rows * nc, m)), nc),
            "_states_of": (np.zeros((rows, m), dtype=np.int64), 1),
            "_sat_of": (np.zeros((rows, m), dtype=bool), 1),
            "_done_of": (np.zeros(rows, dtype=bool), 1),
        }
        for name, (arr, per_row) in grow.items():
            if old:
                arr[: old * per_row] = getattr(self, name)
            setattr(self, name, arr)
        self._rows = rows

    def _fill(self, missing: np.ndarray) -> None:
        """Compute the transitions ``joint * columns + column`` listed in ``missing``."""
        for t in np.unique(missing).tolist():
            joint, col = divmod(t, self._nc)
            nxt, states, paid, per_goal, sat, done, _ = self.product.transition(
                joint, self._col_masks[col]
            )
            if nxt >= self._rows:
                self._alloc(2 * self._rows)
            self._next[t], self._paid[t], self._per_goal[t] = nxt, paid, per_goal
            self._states_of[nxt], self._sat_of[nxt], self._done_of[nxt] = states, sat, done

    def _columns(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        """The letter of each sub-environment, as a column of the joint table."""
        if self._indices is not None:
            idx = self._indices(info)
            if self.strict_labels and self._unknown[idx[idx >= 0]].any():
                self._reject(self._unknown & np.isin(np.arange(len(self._unknown)), idx))
            return self._col_of_index[idx]
        labels = np.asarray(self.labeler(obs, info))
        if labels.shape != (self.num_envs, len(self.labeler_atoms)) or labels.dtype != bool:
            raise LabelError(
                f"expected the labeler to return a bool array of shape "
                f"({self.num_envs}, {len(self.labeler_atoms)}), actually: "
                f"{labels.dtype} array of shape {labels.shape}"
            )
        if self.strict_labels and labels[:, self._unknown].any():
            self._reject(self._unknown & labels.any(axis=0))
        return labels @ self._col_weight

    def _reject(self, bad: np.ndarray) -> None:
        atom = self.labeler_atoms[int(np.flatnonzero(bad)[0])]
        raise LabelError(
            f"expected labels among the goals' atoms, actually: {atom!r} (strict_labels=True)"
        )

    def _read(self, cols: np.ndarray, restart: np.ndarray | None) -> np.ndarray:
        """The transition index of each sub-environment, stepping every joint state.

        Each joint state steps on its column (restarted rows from the initial state).
        """
        joint = self._j if restart is None else np.where(restart, 0, self._j)
        t = joint * self._nc + cols
        nxt = self._next[t]
        if nxt.min() < 0:
            self._fill(t[nxt < 0])
            nxt = self._next[t]
        self._j = nxt
        return t

    @property
    def column_masks(self) -> tuple[int, ...]:
        """The letter bitmask (over ``product.atoms``) of each letter column."""
        return tuple(self._col_masks)

    @property
    def automaton_states(self) -> np.ndarray:
        """The current states, ``[num_envs, m]`` (a fresh array)."""
        return self._states_of[self._j]

    def _info(
        self,
        info: dict[str, Any],
        states: np.ndarray,
        per_goal: np.ndarray,
        base_reward: np.ndarray,
    ) -> dict[str, Any]:
        info = dict(info)
        mask = np.ones(self.num_envs, dtype=bool)
        info["automata"] = states
        info["goal_rewards"] = per_goal
        info["satisfied"] = self._sat_of[self._j]
        info["base_reward"] = base_reward
        for k in _INFO_KEYS:
            info["_" + k] = mask
        return info

    # -- saving and restoring the run (ldlf train --resume) ---------------------------------
    def get_state(self) -> dict[str, Any]:
        """Everything the next steps depend on: the base env's state and the automata's.

        Only the wrapper's own state is here, not its tables (they are a memo, refilled on
        demand); the base environment must offer ``get_state`` too.

        Raises:
            ConfigError: the base environment cannot save its state.
        """
        base = getattr(self.env, "get_state", None)
        if base is None:
            raise ConfigError(
                f"expected a base vector env with get_state (e.g. SapientinoVectorEnv), "
                f"actually: {type(self.env).__name__}"
            )
        return {
            "base": base(),
            "automata": self._states_of[self._j],
            "done": self._done.copy(),
            "base_done": self._base_done.copy(),
            "last_columns": self.last_columns.copy(),
            "last_base_terminated": np.asarray(self.last_base_terminated, dtype=bool).copy(),
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Continue from a :meth:`get_state` of an equal wrapper (same goals and base env).

        Raises:
            ConfigError: automaton states of another shape or out of range (or what the
                base environment's ``set_state`` raises).
        """
        automata = np.asarray(state["automata"], dtype=np.int64)
        if automata.shape != (self.num_envs, len(self.goals)):
            raise ConfigError(
                f"expected automaton states of shape ({self.num_envs}, {len(self.goals)}), "
                f"actually: {automata.shape}"
            )
        bad = (automata < 0) | (automata >= self.nvec.reshape(1, -1))
        if bad.any():
            raise ConfigError(
                f"expected automaton states below {self.nvec.tolist()} in the saved state, "
                f"actually: {automata[bad][0]} (environment {int(np.flatnonzero(bad.any(1))[0])})"
            )
        self.env.set_state(state["base"])  # type: ignore[attr-defined]
        joint = np.array([self.product.joint_of(row) for row in automata.tolist()], np.int64)
        while joint.max() >= self._rows:
            self._alloc(2 * self._rows)
        for j, row in zip(joint.tolist(), automata.tolist(), strict=True):
            self._states_of[j] = row
            self._sat_of[j] = self.product.satisfied(row)
            self._done_of[j] = self.product.done(row)
        self._j = joint
        self._done = np.asarray(state["done"], dtype=bool).copy()
        self._base_done = np.asarray(state["base_done"], dtype=bool).copy()
        self.last_columns = np.asarray(state["last_columns"], dtype=np.int64).copy()
        self.last_base_terminated = np.asarray(state["last_base_terminated"], dtype=bool).copy()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Reset the base env and the automata (only the masked rows with a ``reset_mask``)."""
        mask = None if options is None else options.get("reset_mask")
        obs, info = self.env.reset(seed=seed, options=options)
        rows = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, bool)
        old = self._j
        cols = self._columns(obs, info)
        self.last_columns = np.where(rows, cols, self.last_columns)
        self._read(cols, rows)
        self._j = np.where(rows, self._j, old)
        self._done[rows] = False
        self._base_done[rows] = False
        states = self._states_of[self._j]
        zeros = np.zeros((self.num_envs, len(self.goals)))
        return (
            {"automata": states, "obs": obs},
            self._info(info, states, zeros, np.zeros(self.num_envs)),
        )

    def step(
        self, actions: Any
    ) -> tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step the base env and every automaton (see the module docstring)."""
        restart = self._done
        extra = restart & ~self._base_done  # ended by the automata: the base must reset them
        obs, reward, terminated, truncated, info = self.env.step(actions)
        cols = self._columns(obs, info)
        if extra.any():
            obs, reset_info = self.env.reset(options={"reset_mask": extra})
            cols[extra] = self._columns(obs, reset_info)[extra]
            info = dict(info)
            for k, v in reset_info.items():  # the reset rows show their reset info
                if isinstance(v, np.ndarray) and v.shape[:1] == (self.num_envs,) and k in info:
                    info[k] = np.where(extra.reshape((-1,) + (1,) * (v.ndim - 1)), v, info[k])
            reward = np.where(extra, 0.0, reward)
            terminated = terminated & ~extra
            truncated = truncated & ~extra
        any_restart = bool(restart.any())
        self.last_columns = cols
        t = self._read(cols, restart if any_restart else None)
        per_goal = self._per_goal[t]
        paid = self._paid[t]
        ended = self._done_of[self._j]
        if any_restart:  # a reset step pays nothing and ends nothing
            per_goal[restart] = 0.0
            paid[restart] = 0.0
            ended &= ~restart
        self._base_done = terminated | truncated
        self.last_base_terminated = terminated
        terminated = terminated | ended
        self._done = terminated | truncated
        base_reward = np.asarray(reward, dtype=np.float64)
        states = self._states_of[self._j]
        return (
            {"automata": states, "obs": obs},
            base_reward + paid,
            terminated,
            truncated,
            self._info(info, states, per_goal, base_reward),
        )
