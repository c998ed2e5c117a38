"""VectorTemporalGoalWrapper: the product MDP for a batched environment, in array operations.

The same product as :class:`rl.wrapper.TemporalGoalWrapper` (same observations, rewards,
termination and ``info`` arrays, see :mod:`rl.product` for the rules), computed for all
sub-environments at once: each goal's DFA steps by a gather in its dense table,
``Q[:, i] = table_i[Q[:, i], letter_i]``.  A vector of single-env wrappers in a
``SyncVectorEnv`` and this wrapper over the equivalent batched env agree step for step.

Requirements on the base vector environment: gymnasium's ``NEXT_STEP`` autoreset mode (a
sub-environment that ended is reset by the next ``step`` call, which ignores its action and
returns reward 0), and ``reset(options={"reset_mask": mask})`` for partial resets -- the
wrapper uses it for the sub-environments that *its* automata ended.  Both
``rl.envs.SapientinoVectorEnv`` and gymnasium's ``SyncVectorEnv`` qualify.

The labeler is batched: ``labeler(obs, info)`` returns a boolean matrix
``[num_envs, len(labeler.atoms)]`` (``labeler.atoms`` names its columns), e.g.
:class:`rl.labelers.IndexLabeler`; a labeler with an ``indices(info)`` method (one atom index
per sub-environment, -1 for none) is read through a lookup table without the matrix.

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

from automata import DFA
from rl.goals import DEFAULT_DFA_CACHE, DFACache, Goals, resolve_goals
from rl.product import REWARD_ON, TERMINATE_ON
from rl.wrapper import LabelError

__all__ = ["VectorTemporalGoalWrapper", "BatchLabeler"]

_INFO_KEYS = ("automata", "goal_rewards", "satisfied", "base_reward")


class BatchLabeler(Protocol):
    """``labeler(obs, info) -> bool array [num_envs, len(atoms)]`` with an ``atoms`` tuple."""

    atoms: tuple[str, ...]

    def __call__(self, obs: Any, info: dict[str, Any]) -> np.ndarray: ...


class VectorTemporalGoalWrapper(VectorWrapper):
    """The batched product MDP (see the module docstring).

    Args:
        env: a vector environment (``NEXT_STEP`` autoreset, ``reset_mask`` support).
        goals: as for :class:`~rl.wrapper.TemporalGoalWrapper`.
        labeler: a batched labeler (see the module docstring).
        reward_on: ``"accepting"`` or ``"enter"``.
        terminate_on: ``"sink_or_accept"``, ``"trap"``, ``"sink"`` or ``"never"``.
        dfa_cache: where compiled DFAs come from (default
            :data:`rl.goals.DEFAULT_DFA_CACHE`).
        strict_labels: raise :class:`~rl.wrapper.LabelError` when a column of the labeler
            that no goal mentions is true (default: ignore such atoms).

    Example:
        >>> from rl.envs import SapientinoVectorEnv, order_formula
        >>> from rl.labelers import IndexLabeler
        >>> base = SapientinoVectorEnv(4)
        >>> env = VectorTemporalGoalWrapper(base, [(order_formula(base.colors), 1.0)],
        ...                                 IndexLabeler("beep_color_index", base.map_colors))
        >>> obs, info = env.reset(seed=0)
        >>> obs["automata"].tolist(), env.single_observation_space["automata"]
        ([[0], [0], [0], [0]], MultiDiscrete([4]))
    """

    def __init__(self, env: VectorEnv, goals: Goals, labeler: BatchLabeler, *,
                 reward_on: str = "accepting", terminate_on: str = "sink_or_accept",
                 dfa_cache: DFACache | None = None, strict_labels: bool = False) -> None:
        """Compile the goals and build the batched tables (see the class docstring)."""
        super().__init__(env)
        if reward_on not in REWARD_ON:
            raise ValueError(f"expected reward_on in {REWARD_ON}, actually: {reward_on!r}")
        if terminate_on not in TERMINATE_ON:
            raise ValueError(f"expected terminate_on in {TERMINATE_ON}, actually: "
                             f"{terminate_on!r}")
        mode = env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
        if mode != AutoresetMode.NEXT_STEP:
            raise ValueError(f"expected a vector env with autoreset_mode NEXT_STEP, "
                             f"actually: {mode}")
        atoms = getattr(labeler, "atoms", None)
        if not callable(labeler) or atoms is None:
            raise TypeError(f"expected a batched labeler: labeler(obs, info) -> bool array "
                            f"with an atoms attribute, actually: {type(labeler).__name__}")
        cache = DEFAULT_DFA_CACHE if dfa_cache is None else dfa_cache
        self.goals = resolve_goals(goals, cache)
        self.reward_on, self.terminate_on = reward_on, terminate_on
        self.labeler = labeler
        self.labeler_atoms: tuple[str, ...] = tuple(atoms)
        self.strict_labels = bool(strict_labels)
        m, n = len(self.goals), env.num_envs
        dfas = self.dfas
        self.nvec = np.array([d.num_states for d in dfas], dtype=np.int64)
        self._tables = [cache.table(g.formula) for g in self.goals]
        self._accepting = [np.isin(np.arange(d.num_states), list(d.accepting)) for d in dfas]
        sinks = [np.isin(np.arange(d.num_states), list(d.sinks)) for d in dfas]
        traps = [np.array([d.is_trap(q) for q in d.states]) for d in dfas]
        self._decided = [a | s for a, s in zip(self._accepting, sinks, strict=True)]
        self._sinks, self._traps = sinks, traps
        self._initial = np.array([d.initial for d in dfas], dtype=np.int64)
        self._rewards = np.array([g.reward for g in self.goals], dtype=np.float64)
        # weight[j, i]: the bit of labeler atom j in goal i's letter mask (0 if not its atom)
        weight = np.zeros((len(self.labeler_atoms), m), dtype=np.int64)
        for i, d in enumerate(dfas):
            for j, a in enumerate(self.labeler_atoms):
                if a in d.atoms:
                    weight[j, i] = 1 << d.atoms.index(a)
        self._weight = weight
        self._unknown = ~weight.any(axis=1)  # labeler atoms that no goal mentions
        self._lut = np.vstack([weight, np.zeros((1, m), dtype=np.int64)])  # row -1: no atom
        self._indices = getattr(labeler, "indices", None)
        self.single_observation_space = spaces.Dict(
            {"automata": spaces.MultiDiscrete(self.nvec.copy()),
             "obs": env.single_observation_space})
        self.observation_space = batch_space(self.single_observation_space, n)
        self._q = np.tile(self._initial, (n, 1))
        self._sat = np.zeros((n, m), dtype=bool)
        self._done = np.zeros(n, dtype=bool)  # ended at the last step (either cause)
        self._base_done = np.zeros(n, dtype=bool)  # ended by the base env itself

    @property
    def dfas(self) -> tuple[DFA, ...]:
        """One minimal DFA per goal."""
        return tuple(g.dfa for g in self.goals)

    @property
    def goal_names(self) -> tuple[str, ...]:
        """The goal names."""
        return tuple(g.name for g in self.goals)

    @property
    def goal_rewards(self) -> tuple[float, ...]:
        """The reward ``r_i`` of each goal."""
        return tuple(g.reward for g in self.goals)

    @property
    def automaton_states(self) -> np.ndarray:
        """A copy of the current states, ``[num_envs, m]``."""
        return self._q.copy()

    def _letters(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        """Per sub-environment and goal, the letter mask over the goal DFA's atoms."""
        if self._indices is not None and not self.strict_labels:
            return self._lut[self._indices(info)]
        labels = np.asarray(self.labeler(obs, info))
        if labels.shape != (self.num_envs, len(self.labeler_atoms)) or labels.dtype != bool:
            raise LabelError(f"expected the labeler to return a bool array of shape "
                             f"({self.num_envs}, {len(self.labeler_atoms)}), actually: "
                             f"{labels.dtype} array of shape {labels.shape}")
        if self.strict_labels and labels[:, self._unknown].any():
            bad = [a for a, u, hit in zip(self.labeler_atoms, self._unknown,
                                          labels.any(axis=0), strict=True) if u and hit]
            raise LabelError(f"expected labels among the goals' atoms, actually: "
                             f"{bad[0]!r} (strict_labels=True)")
        return labels.astype(np.int64) @ self._weight

    def _advance(self, letters: np.ndarray, restart: np.ndarray | None) -> np.ndarray:
        """Step the automata on ``letters`` (restarting the ``restart`` rows first); the
        per-goal rewards."""
        q = self._q
        if restart is not None:
            q[restart] = self._initial
        was = self._sat
        sat = np.empty_like(was)
        for i, table in enumerate(self._tables):
            qi = table[q[:, i], letters[:, i]]
            q[:, i] = qi
            sat[:, i] = self._accepting[i][qi]
        paying = sat & ~was if self.reward_on == "enter" else sat
        self._sat = sat
        return np.where(paying, self._rewards, 0.0)

    def _ended(self) -> np.ndarray:
        rule, q = self.terminate_on, self._q
        if rule == "never":
            return np.zeros(self.num_envs, dtype=bool)
        if rule == "sink":
            tests, combine = self._sinks, np.logical_or
        elif rule == "trap":
            tests, combine = self._traps, np.logical_and
        else:
            tests, combine = self._decided, np.logical_and
        out = tests[0][q[:, 0]]
        for i in range(1, len(tests)):
            out = combine(out, tests[i][q[:, i]])
        return out

    def _info(self, info: dict[str, Any], per_goal: np.ndarray,
              base_reward: np.ndarray) -> dict[str, Any]:
        info = dict(info)
        mask = np.ones(self.num_envs, dtype=bool)
        info["automata"] = self._q.copy()
        info["goal_rewards"] = per_goal
        info["satisfied"] = self._sat.copy()
        info["base_reward"] = base_reward
        for k in _INFO_KEYS:
            info["_" + k] = mask
        return info

    def reset(self, *, seed: int | list[int] | None = None,
              options: dict[str, Any] | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
        """Reset the base env and the automata (only the masked rows with a ``reset_mask``)."""
        mask = None if options is None else options.get("reset_mask")
        obs, info = self.env.reset(seed=seed, options=options)
        rows = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, bool)
        letters = self._letters(obs, info)
        q_old, sat_old = self._q.copy(), self._sat.copy()
        self._sat[rows] = False
        self._advance(letters, rows)
        self._q[~rows], self._sat[~rows] = q_old[~rows], sat_old[~rows]
        self._done[rows] = False
        self._base_done[rows] = False
        zeros = np.zeros((self.num_envs, len(self.goals)))
        return ({"automata": self._q.copy(), "obs": obs},
                self._info(info, zeros, np.zeros(self.num_envs)))

    def step(self, actions: Any) -> tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray,
                                          dict[str, Any]]:
        """Step the base env and every automaton (see the module docstring)."""
        restart = self._done
        extra = restart & ~self._base_done  # ended by the automata: the base must reset them
        obs, reward, terminated, truncated, info = self.env.step(actions)
        letters = self._letters(obs, info)
        if extra.any():
            obs, reset_info = self.env.reset(options={"reset_mask": extra})
            letters[extra] = self._letters(obs, reset_info)[extra]
            info = dict(info)
            for k, v in reset_info.items():  # the reset rows show their reset info
                if isinstance(v, np.ndarray) and v.shape[:1] == (self.num_envs,) and k in info:
                    info[k] = np.where(extra.reshape((-1,) + (1,) * (v.ndim - 1)), v, info[k])
            reward = np.where(extra, 0.0, reward)
            terminated = terminated & ~extra
            truncated = truncated & ~extra
        any_restart = restart.any()
        if any_restart:
            self._sat[restart] = False
        per_goal = self._advance(letters, restart if any_restart else None)
        ended = self._ended()
        if any_restart:
            per_goal[restart] = 0.0
            ended &= ~restart
        self._base_done = terminated | truncated
        terminated = terminated | ended
        self._done = terminated | truncated
        base_reward = np.asarray(reward, dtype=np.float64)
        total = base_reward + per_goal.sum(axis=1)
        return ({"automata": self._q.copy(), "obs": obs}, total, terminated, truncated,
                self._info(info, per_goal, base_reward))
