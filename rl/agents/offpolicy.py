"""What the off-policy learners share: product tasks, episode bookkeeping, curves.

A *task* is a batched product MDP (:class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper`).
The learners take one task, or several over the same base environment and labeler (the
reward-machine papers' multi-task setting: each sub-environment keeps its task, every task
learns from every transition with counterfactual experience).  :class:`ProductTasks` holds the
tasks with their :class:`~ldlf.rl.counterfactual.Counterfactual` tables concatenated: a joint
state of task ``t`` has the global id ``offsets[t] + j``.

Episodes are recorded as :class:`~ldlf.rl.agents.records.EpisodeRecord` (with their task) by an
:class:`EpisodeTracker`; :func:`moving_mean` and :func:`steps_to_threshold` turn them into
the curves and figures the experiments report (``rl.training.train`` writes the files).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any, Generic, NamedTuple, TypeVar

import numpy as np
from gymnasium import spaces
from gymnasium.vector import VectorEnv

from ldlf.errors import ConfigError
from ldlf.rl.agents.records import EpisodeRecord
from ldlf.rl.counterfactual import Counterfactual
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

__all__ = [
    "ProductTasks",
    "ProductLearner",
    "TaskStep",
    "ReplayBuffer",
    "Relabelled",
    "relabel",
    "EpisodeTracker",
    "moving_mean",
    "steps_to_threshold",
    "greedy_success",
]


class ProductTasks:
    """One or several batched product MDPs with their concatenated counterfactual tables.

    Args:
        tasks: the wrappers; all over the same labeler columns and action space.
        start_letters: the letter masks an episode can start on (``[0]``: an unlabelled
            start, as in Sapientino and the office world); None for any letter.
        action_kind: the kind of action space the learner acts in (``spaces.Discrete`` for
            the Q-learners, ``spaces.Box`` for the continuous ones).

    Attributes:
        tasks: the wrappers.
        tables: the per-task :class:`Counterfactual` tables.
        table: all tasks concatenated (global joint ids).
        offsets: the first global id of each task.
        acting: the global ids an agent can act in.
        action_space: the tasks' (one) action space.
        num_actions: the number of discrete actions (0 for a ``Box`` action space).
    """

    def __init__(
        self,
        tasks: VectorTemporalGoalWrapper | Sequence[VectorTemporalGoalWrapper],
        start_letters: Sequence[int] | None = (0,),
        action_kind: type[spaces.Space[Any]] = spaces.Discrete,
    ) -> None:
        """Build the tables (see the class docstring)."""
        if isinstance(tasks, VectorEnv) and not isinstance(tasks, VectorTemporalGoalWrapper):
            raise ConfigError(
                "expected the batched product, a VectorTemporalGoalWrapper over a vector env "
                "(e.g. VectorTemporalGoalWrapper(SyncVectorEnv(...), goals, batch_labeler)), "
                f"actually: {type(tasks).__name__} (a vector of single-env wrappers has no "
                "batched letters to learn from)"
            )
        ts = [tasks] if isinstance(tasks, VectorTemporalGoalWrapper) else list(tasks)
        if not ts or not all(isinstance(t, VectorTemporalGoalWrapper) for t in ts):
            raise ConfigError(
                "expected one or more VectorTemporalGoalWrapper tasks, actually: "
                f"{[type(t).__name__ for t in ts]}"
            )
        acts = [t.single_action_space for t in ts]
        if not all(isinstance(a, action_kind) and a == acts[0] for a in acts):
            raise ConfigError(
                f"expected tasks with the same {action_kind.__name__} action space, actually: "
                f"{acts}"
            )
        cols = {len(t.column_masks) for t in ts}
        if len(cols) != 1:
            raise ConfigError(
                f"expected tasks over the same labeler columns, actually: {sorted(cols)} columns"
            )
        self.tasks = ts
        self.tables = [Counterfactual.for_wrapper(t, start_letters) for t in ts]
        self.table = Counterfactual.concatenate(self.tables)
        self.offsets = np.asarray(self.table.offsets, dtype=np.int64)
        self.acting = self.table.acting
        self.action_space = acts[0]
        self.num_actions = int(acts[0].n) if isinstance(acts[0], spaces.Discrete) else 0
        self.num_states = self.table.num_states

    def __len__(self) -> int:
        """The number of tasks."""
        return len(self.tasks)

    def global_ids(self, task: int, automata: np.ndarray) -> np.ndarray:
        """The global joint ids of task ``task``'s automaton observations ``[N, m]``."""
        return self.tables[task].joint_ids(automata) + self.offsets[task]


class EpisodeTracker:
    """Returns and lengths of running episodes; finished ones become records."""

    def __init__(self, task: int, num_envs: int) -> None:
        """Track ``num_envs`` sub-environments of task ``task``."""
        self.task = task
        self.ret = np.zeros(num_envs)
        self.length = np.zeros(num_envs, dtype=np.int64)

    def add(
        self,
        step: int,
        valid: np.ndarray,
        reward: np.ndarray,
        terminated: np.ndarray,
        truncated: np.ndarray,
        info: dict[str, Any],
    ) -> list[EpisodeRecord]:
        """Account one vector step (``valid``: a real transition, not an autoreset)."""
        self.ret += np.where(valid, reward, 0.0)
        self.length += valid
        done = (terminated | truncated) & valid
        out = []
        if done.any():
            sat = np.asarray(np.asarray(info["satisfied"]).all(axis=1), dtype=bool)
            for i in np.flatnonzero(done).tolist():
                out.append(
                    EpisodeRecord(
                        step,
                        i,
                        float(self.ret[i]),
                        int(self.length[i]),
                        bool(sat[i]),
                        bool(terminated[i]),
                        task=self.task,
                    )
                )
            self.ret[done] = 0.0
            self.length[done] = 0
        return out


class TaskStep(NamedTuple):
    """One vector step of one task, as :meth:`ProductLearner.advance` made it.

    Attributes:
        task: the task index.
        wrapper: the task's wrapper (``last_columns`` etc. describe this step).
        obs, heads: the observations acted on (as :meth:`ProductLearner.observe` gives them)
            and their global joint ids, ``[N]`` rows.
        actions: the actions taken.
        next_obs, next_heads: what followed.
        reward, terminated: the product's reward and termination.
        info: the step's info (``base_reward``, ``satisfied``...).
        valid: the rows that are transitions (the others reset their sub-environment).
    """

    task: int
    wrapper: VectorTemporalGoalWrapper
    obs: np.ndarray
    heads: np.ndarray
    actions: np.ndarray
    next_obs: np.ndarray
    next_heads: np.ndarray
    reward: np.ndarray
    terminated: np.ndarray
    info: dict[str, Any]
    valid: np.ndarray


class ReplayBuffer:
    """Environment transitions of the product, with what counterfactuals need.

    Stores per transition: observation, action, next observation, the actual joint states
    before and after, the actual reward and termination, the base reward and base
    termination, and the letter column.

    Args:
        capacity: the number of transitions kept (the oldest are overwritten).
        obs_dim: the size of a flattened observation.
        action_shape: the shape of one action (``()``: a discrete action index).
        action_dtype: the actions' dtype.
    """

    def __init__(
        self,
        capacity: int,
        obs_dim: int,
        action_shape: tuple[int, ...] = (),
        action_dtype: type[np.generic] = np.int64,
    ) -> None:
        """An empty buffer of ``capacity`` transitions."""
        self.capacity, self.size, self._pos = int(capacity), 0, 0
        c = self.capacity
        self.obs = np.zeros((c, obs_dim), dtype=np.float32)
        self.next_obs = np.zeros((c, obs_dim), dtype=np.float32)
        self.actions = np.zeros((c, *action_shape), dtype=action_dtype)
        self.heads = np.zeros(c, dtype=np.int64)
        self.next_heads = np.zeros(c, dtype=np.int64)
        self.rewards = np.zeros(c, dtype=np.float32)
        self.terminated = np.zeros(c, dtype=bool)
        self.base_rewards = np.zeros(c, dtype=np.float32)
        self.base_terminated = np.zeros(c, dtype=bool)
        self.columns = np.zeros(c, dtype=np.int64)

    def add(self, **arrays: np.ndarray) -> None:
        """Append a batch of transitions (keyword arrays named as the attributes)."""
        n = len(arrays["actions"])
        idx = (self._pos + np.arange(n)) % self.capacity
        for name, value in arrays.items():
            getattr(self, name)[idx] = value
        self._pos = int((self._pos + n) % self.capacity)
        self.size = min(self.capacity, self.size + n)

    def add_step(self, st: TaskStep, actions: np.ndarray | None = None) -> int:
        """Append the real transitions of a :class:`TaskStep`; returns how many.

        ``actions``: what to store as the actions (default ``st.actions``; a continuous
        learner stores its actions before they are rescaled to the action space's bounds).
        """
        valid, w = st.valid, st.wrapper
        if not valid.any():
            return 0
        self.add(
            obs=st.obs[valid],
            next_obs=st.next_obs[valid],
            actions=(st.actions if actions is None else actions)[valid],
            heads=st.heads[valid],
            next_heads=st.next_heads[valid],
            rewards=st.reward[valid],
            terminated=st.terminated[valid],
            base_rewards=np.asarray(st.info["base_reward"], np.float32)[valid],
            base_terminated=w.last_base_terminated[valid],
            columns=w.last_columns[valid],
        )
        return int(valid.sum())

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` uniform indices of stored transitions."""
        return rng.integers(0, self.size, size=n)


class Relabelled(NamedTuple):
    """The automaton part of ``B`` stored transitions, in ``K`` automaton states each.

    Attributes:
        heads, next_heads: ``[B, K]`` the global joint states before and after.
        rewards: ``[B, K]`` float32, goal reward plus the base reward.
        terminated: ``[B, K]`` the automata's or the base environment's termination.
    """

    heads: np.ndarray
    next_heads: np.ndarray
    rewards: np.ndarray
    terminated: np.ndarray


def relabel(
    product: ProductTasks, buffer: ReplayBuffer, idx: np.ndarray, counterfactual: bool
) -> Relabelled:
    """Stored transitions ``idx`` as they were (``K = 1``) or in every acting state (CRM).

    With ``counterfactual``, each transition is replayed in each of the ``K`` acting joint
    states of ``product`` (the reward-machine papers' CRM): the successor, goal reward and
    termination come from the :class:`~ldlf.rl.counterfactual.Counterfactual` table on the
    transition's letter column, plus the base environment's reward and termination, as the
    wrapper would have produced them in that state.
    """
    b = buffer
    if counterfactual:
        table, acting = product.table, product.acting
        cols = b.columns[idx][:, None]
        heads = np.tile(acting, (len(idx), 1))
        nxt = table.next[acting[None, :], cols]
        rew = table.rewards[acting[None, :], cols] + b.base_rewards[idx][:, None]
        term = table.terminated[acting[None, :], cols] | b.base_terminated[idx][:, None]
    else:
        heads, nxt = b.heads[idx][:, None], b.next_heads[idx][:, None]
        rew, term = b.rewards[idx][:, None], b.terminated[idx][:, None]
    return Relabelled(
        np.ascontiguousarray(heads),
        np.ascontiguousarray(nxt),
        np.asarray(rew, dtype=np.float32),
        np.ascontiguousarray(term),
    )


P = TypeVar("P")


class ProductLearner(Generic[P]):
    """What the off-policy learners over :class:`ProductTasks` share.

    The tasks' first resets, the current observation of every sub-environment, the
    episode bookkeeping, the step counters and the :meth:`learn` loop with its progress
    reports.  A learner says how it reads an observation (:meth:`observe`), what one step
    of learning is (:meth:`_step`, built on :meth:`advance`) and what it reports
    (:meth:`report`, a record ``P`` with ``.step``, ``.update`` and ``.progress()``).

    Args:
        tasks: see :class:`ProductTasks`.
        seed: seeds the first reset of every task (``seed + 1000 * task``) and :attr:`rng`.
        start_letters, action_kind: see :class:`ProductTasks`.

    Attributes:
        product: the tasks.
        rng: the learner's one numpy generator.
        global_step: environment transitions made (all tasks and sub-environments).
        num_updates: updates made (what an update is is the learner's).
        vector_steps: vector steps made.
        episodes: every finished episode, in order.
        report_every: environment steps between the progress reports of :meth:`learn`.
    """

    def __init__(
        self,
        tasks: VectorTemporalGoalWrapper | Sequence[VectorTemporalGoalWrapper],
        *,
        seed: int,
        start_letters: Sequence[int] | None,
        action_kind: type[spaces.Space[Any]] = spaces.Discrete,
    ) -> None:
        """Build the tables of the tasks (the subclass then calls :meth:`reset_tasks`)."""
        self.product = ProductTasks(tasks, start_letters, action_kind)
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.global_step = 0
        self.num_updates = 0
        self.vector_steps = 0
        self.episodes: list[EpisodeRecord] = []
        #: environment steps between two progress reports of :meth:`learn`
        self.report_every = 10_000
        self._trackers = [EpisodeTracker(t, w.num_envs) for t, w in enumerate(self.product.tasks)]
        #: per task: current observations, joint ids, and which rows reset at the next step
        self._state: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def observe(self, obs: np.ndarray) -> np.ndarray:
        """The learner's reading of a batch of base observations."""
        raise NotImplementedError

    def _step(self, ended: list[EpisodeRecord]) -> None:
        """The learner's vector step: act, :meth:`advance` the tasks, learn."""
        raise NotImplementedError

    def step(self) -> list[EpisodeRecord]:
        """One vector step of every task with its updates; returns the episodes that ended."""
        ended: list[EpisodeRecord] = []
        self.vector_steps += 1
        self._step(ended)
        self.episodes += ended
        return ended

    def report(self, cpu_seconds: float) -> P:
        """The progress record of now (``cpu_seconds`` spent in :meth:`learn`)."""
        raise NotImplementedError

    def reset_tasks(self) -> None:
        """Reset every task (seeded) and read its first observations."""
        self._state = []
        for t, w in enumerate(self.product.tasks):
            obs, _ = w.reset(seed=self.seed + 1000 * t)
            self._state.append(
                (
                    self.observe(obs["obs"]),
                    self.product.global_ids(t, obs["automata"]),
                    np.zeros(w.num_envs, dtype=bool),  # the next step is an autoreset
                )
            )

    def advance(self, task: int, actions: np.ndarray, ended: list[EpisodeRecord]) -> TaskStep:
        """Step task ``task`` with ``actions``: counters, episodes (into ``ended``), state."""
        w = self.product.tasks[task]
        x, q, resetting = self._state[task]
        obs, reward, term, trunc, info = w.step(actions)
        x2 = self.observe(obs["obs"])
        q2 = self.product.global_ids(task, obs["automata"])
        valid = ~resetting
        reward = np.asarray(reward, dtype=np.float64)
        term, trunc = np.asarray(term, dtype=bool), np.asarray(trunc, dtype=bool)
        self.global_step += int(valid.sum())
        ended += self._trackers[task].add(self.global_step, valid, reward, term, trunc, info)
        self._state[task] = (x2, q2, term | trunc)
        return TaskStep(task, w, x, q, actions, x2, q2, reward, term, info, valid)

    def success_rate(self, last: int = 100) -> float:
        """The success rate of the ``last`` finished episodes (nan before any)."""
        recent = self.episodes[-last:]
        return float(np.mean([bool(e.success) for e in recent])) if recent else float("nan")

    def learn(
        self,
        total_steps: int,
        callback: Callable[[Any, P], bool | None] | None = None,
        log_every: int | None = None,
    ) -> list[P]:
        """Train until :attr:`global_step` reaches ``total_steps`` (or the callback stops).

        ``callback(agent, progress)`` every ``log_every`` steps (default
        :attr:`report_every`) and at the end; returning False stops.
        """
        log_every = self.report_every if log_every is None else int(log_every)
        if total_steps < 0:
            raise ConfigError(f"expected total_steps >= 0, actually: {total_steps}")
        out: list[P] = []
        cpu0 = time.process_time()
        # at multiples of log_every: a resumed run reports (and is evaluated) at the steps
        # of the run never stopped
        next_log = (self.global_step // log_every + 1) * log_every
        while self.global_step < total_steps:
            self.step()
            if self.global_step >= next_log or self.global_step >= total_steps:
                next_log = (self.global_step // log_every + 1) * log_every
                p = self.report(time.process_time() - cpu0)
                out.append(p)
                if callback is not None and callback(self, p) is False:
                    break
        return out


def moving_mean(
    episodes: Sequence[EpisodeRecord],
    values: np.ndarray,
    grid: np.ndarray | Sequence[int],
    window: int = 100,
) -> np.ndarray:
    """The mean of ``values`` (one per episode) over the last ``window`` episodes.

    At each step of ``grid``, over the episodes ended by then; nan before the first one.

    Example:
        >>> eps = [EpisodeRecord(s, 0, 0.0, 1, ok, True) for s, ok in [(10, 0), (20, 1), (30, 1)]]
        >>> moving_mean(eps, np.array([0.0, 1.0, 1.0]), [5, 20, 40], window=2).tolist()
        [nan, 0.5, 1.0]
    """
    steps = np.array([e.step for e in episodes], dtype=np.int64)
    v = np.asarray(values, dtype=np.float64)
    csum = np.concatenate(([0.0], np.cumsum(v)))
    n = np.searchsorted(steps, np.asarray(grid), side="right")
    lo = np.maximum(0, n - int(window))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, (csum[n] - csum[lo]) / np.maximum(n - lo, 1), np.nan)


def steps_to_threshold(
    episodes: Sequence[EpisodeRecord],
    values: np.ndarray,
    threshold: float,
    window: int = 100,
) -> int | None:
    """The first step at which the moving mean of ``values`` reaches ``threshold``.

    The mean is over the last ``window`` episodes (so only once ``window`` have ended);
    None if never.

    Example:
        >>> eps = [EpisodeRecord(s, 0, 0.0, 1, True, True) for s in (5, 9, 14)]
        >>> steps_to_threshold(eps, np.array([0.0, 1.0, 1.0]), 0.9, window=2)
        14
    """
    v = np.asarray(values, dtype=np.float64)
    if len(v) < window:
        return None
    csum = np.concatenate(([0.0], np.cumsum(v)))
    means = (csum[window:] - csum[:-window]) / window  # window ending at episode i + window - 1
    hit = np.flatnonzero(means >= threshold - 1e-12)
    return None if hit.size == 0 else int(episodes[int(hit[0]) + window - 1].step)


def greedy_success(
    act: Callable[[np.ndarray, np.ndarray], np.ndarray],
    product: ProductTasks,
    env: VectorTemporalGoalWrapper,
    seed: int,
    *,
    task: int = 0,
    max_steps: int = 100_000,
) -> float:
    """The success rate of one greedy episode per sub-environment of a separate ``env``.

    Args:
        act: ``act(obs [N, d], heads [N]) -> actions``, the learner's greedy policy (e.g.
            ``lambda x, h: sac.act(x, h, deterministic=True)``).
        product: the learner's tasks (``learner.product``): its joint ids of the automaton
            states ``env`` reports (the same goals: the same DFAs, whatever ``env``'s own
            numbering of the joint states).
        env: the evaluation product (its own environments, never trained on).
        seed: seeds its reset.
        task: the task of ``product`` that ``env`` is.
        max_steps: a bound on the vector steps (an episode still running then is a failure).
    """
    obs, _ = env.reset(seed=seed)
    n = env.num_envs
    done = np.zeros(n, dtype=bool)
    ok = np.zeros(n, dtype=bool)
    for _ in range(max_steps):
        x = np.asarray(obs["obs"], np.float32).reshape(n, -1)
        obs, _, term, trunc, info = env.step(act(x, product.global_ids(task, obs["automata"])))
        end = (np.asarray(term) | np.asarray(trunc)) & ~done
        ok |= end & np.asarray(info["satisfied"]).all(axis=1)
        done |= end
        if done.all():
            break
    return float(ok.mean())
