"""Hierarchical reward-machine learning (HRM) over a compiled temporal goal, tabular.

Toro Icarte et al. ("Reward Machines", JAIR 2022, Sec. 5.2) learn one option per edge of
the reward machine and a policy over options per machine state.  Here the machine is the
goal's minimal DFA (joint DFA for several goals) and the options are those of
:mod:`ldlf.rl.agents.automaton_options`:

* **option policies**, ``Q_o[s, a]`` for every option ``o`` over *environment* states
  ``s``: the option ``q -> q'`` is rewarded ``success_reward`` when the letter takes ``q``
  to ``q'`` and stops on any change of ``q``.  Because that depends on the letter only,
  every transition ``(s, a, s', letter)`` updates *every* option (Q-learning, one
  vectorised numpy update over options and sub-environments) -- off-policy learning from
  all experience, whatever option was running;
* **policy over options**, ``Q_hi[q, s, o]`` per joint automaton state ``q``, learned by
  SMDP Q-learning on the product reward (the goals' rewards) over the options available in
  ``q``; an option runs until the automaton state changes or the episode ends.

Behaviour is epsilon-greedy at both levels with random tie-breaking.  The product MDP is
the batched one (:class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper`), so rewards,
termination and success are the wrapper's; the environment observation is numbered by a
:class:`~ldlf.rl.agents.product_states.StateIndex`.

The agents of the Sapientino and office tasks are built by
:mod:`ldlf.rl.training.hrm_tasks` (its example runs one).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium.vector import VectorEnv

from ldlf.errors import ConfigError
from ldlf.rl.agents import EpisodeRecord
from ldlf.rl.agents.automaton_options import AutomatonOption, automaton_options, option_outcomes
from ldlf.rl.agents.config import HRMConfig
from ldlf.rl.agents.product_states import (
    ProductStates,
    StateIndex,
)
from ldlf.rl.agents.tables import TableModule
from ldlf.rl.counterfactual import Counterfactual
from ldlf.rl.goals import Goals
from ldlf.rl.options.option import Option
from ldlf.rl.tabular.sampling import greedy_with_ties
from ldlf.rl.vector_wrapper import BatchLabeler, VectorTemporalGoalWrapper

__all__ = [
    "HRMConfig",
    "HRM",
    "HRMProgress",
    "HRMResult",
    "HRMPolicy",
    "make_hrm",
]


@dataclass(frozen=True)
class HRMProgress:
    """What :meth:`HRM.learn` passes to its callback.

    Attributes:
        step: environment transitions learned from so far.
        update: vector steps so far (each one batch of updates of every option).
        episodes: episodes finished so far.
    """

    step: int
    update: int
    episodes: int

    def progress(self) -> str:
        """The learner's part of a progress line."""
        return f"episodes {self.episodes}"


@dataclass(frozen=True)
class HRMResult:
    """What :meth:`HRM.learn` did.

    Attributes:
        steps: environment transitions learned from (all sub-environments).
        episodes: every finished episode.
    """

    steps: int
    episodes: tuple[EpisodeRecord, ...]

    def success_rate(self, last: int = 100) -> float:
        """Success rate over the ``last`` finished episodes (nan if none)."""
        eps = self.episodes[-last:]
        return float(np.mean([bool(e.success) for e in eps])) if eps else float("nan")


def _mean_update(
    table: np.ndarray, index: tuple[np.ndarray, ...], td: np.ndarray, learning_rate: float
) -> None:
    """``table[i] += learning_rate * mean(td of i)`` for every entry ``i`` in ``index``.

    Several sub-environments can make the same transition in one batch (they all start on
    the same cell); a plain sum of their updates would multiply the step size by their
    number and diverge, so duplicates are averaged: one update per entry, as if the batch's
    equal transitions had been applied one after the other with a decreasing step.
    """
    flat = np.ravel_multi_index(tuple(np.broadcast_arrays(*index)), table.shape).ravel()
    unique, inverse, counts = np.unique(flat, return_inverse=True, return_counts=True)
    sums = np.bincount(inverse, weights=np.ravel(td), minlength=unique.size)
    table.ravel()[unique] += learning_rate * sums / counts


class HRM:
    """Tabular HRM on a batched product MDP (see the module docstring).

    Args:
        envs: a :class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper` (``NEXT_STEP``
            autoreset; observations ``{"obs", "automata"}``; ``last_columns`` after a step).
        env_states: numbers the base observations.
        config: the settings.
        seed: seeds the environments and the agent's choices.
        start_letters: the letter masks a reset observation can have (see
            :class:`~ldlf.rl.counterfactual.Counterfactual`; None: any).
    """

    def __init__(
        self,
        envs: Any,
        env_states: StateIndex,
        config: HRMConfig | None = None,
        *,
        seed: int = 0,
        start_letters: Sequence[int] | None = None,
    ) -> None:
        """Build the option set and the tables (see the class docstring)."""
        self.config = config or HRMConfig()
        self.envs = envs
        self.env_states = env_states
        #: the joint automaton: successors of every joint state on every letter column
        self.automaton = Counterfactual.for_wrapper(envs, start_letters=start_letters)
        self.product = ProductStates(env_states, self.automaton)
        self.options: tuple[AutomatonOption, ...] = automaton_options(self.automaton)
        if not self.options:
            raise ConfigError("expected a goal automaton with at least one edge, actually: none")
        num_actions = int(envs.single_action_space.n)
        num_s, num_o, num_q = env_states.num_states, len(self.options), self.automaton.num_states
        self.num_actions = num_actions
        #: ``Q_o[o, s, a]``: the option policies' action values
        self.q_options = np.full((num_o, num_s, num_actions), float(self.config.option_q_init))
        #: ``Q_hi[q, s, o]``: the policy over options of each joint automaton state
        self.q_high = np.full((num_q, num_s, num_o), float(self.config.q_init))
        #: which options start in each joint automaton state
        self.available = np.zeros((num_q, num_o), dtype=bool)
        for o in self.options:
            self.available[o.source, o.index] = True
        self.rng = np.random.default_rng(seed)
        self.seed = int(seed)
        self.global_step = 0
        #: vector steps made (each one batch update of every option)
        self.num_updates = 0
        self.episodes: list[EpisodeRecord] = []
        #: environment steps between the progress reports of :meth:`learn`
        self.report_every = 10_000
        #: both tables as a module (sharing their memory; saved as ``model.pt``)
        self.network = TableModule("hrm-tables", q_options=self.q_options, q_high=self.q_high)

    # -- acting ----------------------------------------------------------------------------
    def select_options(
        self, joint: np.ndarray, env_state: np.ndarray, greedy: bool = False
    ) -> np.ndarray:
        """Options ``[B]`` chosen by the policy over options of each row's automaton state."""
        eps = 0.0 if greedy else self.config.epsilon
        return greedy_with_ties(self.q_high[joint, env_state], self.available[joint], eps, self.rng)

    def select_actions(
        self, option: np.ndarray, env_state: np.ndarray, greedy: bool = False
    ) -> np.ndarray:
        """Actions ``[B]`` of the running options' policies."""
        eps = 0.0 if greedy else self.config.epsilon
        return greedy_with_ties(self.q_options[option, env_state], None, eps, self.rng)

    def policy(self, greedy: bool = True, seed: int = 0) -> HRMPolicy:
        """The policy of the live tables: the greedy option, then its greedy action.

        ``greedy=False``: ε-greedy at both levels with ``config.epsilon``.  See
        :class:`HRMPolicy` and :mod:`ldlf.rl.agents.policy`.
        """
        return HRMPolicy(self, greedy=greedy, seed=seed)

    def framework_options(self) -> list[Option]:
        """The learned options as :class:`~ldlf.rl.options.option.Option` objects.

        Over the product states of :attr:`product`: greedy policies, ``beta = 1`` off the
        source automaton state.  They run with
        :func:`~ldlf.rl.options.execution.execute_option` on a
        :class:`~ldlf.rl.agents.product_states.TabularProductEnv`.
        """
        out = []
        eye = np.eye(self.num_actions)
        for o in self.options:

            def initiation(s: int, src: int = o.source) -> bool:
                return int(self.product.split(s)[1]) == src

            def policy(s: int, i: int = o.index) -> np.ndarray:
                env_state = int(self.product.split(s)[0])
                return eye[int(np.argmax(self.q_options[i, env_state]))]

            def termination(s: int, src: int = o.source) -> float:
                return 0.0 if int(self.product.split(s)[1]) == src else 1.0

            out.append(Option(initiation, policy, termination, name=o.name))
        return out

    # -- learning --------------------------------------------------------------------------
    def _learn_options(
        self, s: np.ndarray, a: np.ndarray, s2: np.ndarray, columns: np.ndarray, ended: np.ndarray
    ) -> None:
        """One Q-learning update of every option on every transition of the batch.

        Args:
            s: environment states ``[B]``.
            a: actions ``[B]``.
            s2: next environment states ``[B]``.
            columns: the letter column of each transition (of :attr:`automaton`).
            ended: the environment itself ended the episode (not the automata).
        """
        c = self.config
        out = option_outcomes(
            self.automaton,
            self.options,
            columns,
            success_reward=c.success_reward,
            failure_reward=c.failure_reward,
            step_reward=c.step_reward,
        )
        stop = out.terminate | ended[:, None]  # [B, O]
        boot = self.q_options[:, s2].max(axis=2).T  # [B, O]
        target = out.pseudo_reward + c.option_gamma * np.where(stop, 0.0, boot)
        o = np.arange(len(self.options))[None, :]
        td = target - self.q_options[o, s[:, None], a[:, None]]
        o_idx = np.broadcast_to(o, td.shape)
        _mean_update(self.q_options, (o_idx, s[:, None], a[:, None]), td, c.learning_rate)

    def evaluate(
        self, envs: Any, episodes: int, *, seed: int = 0, max_episode_steps: int = 1000
    ) -> float:
        """Success rate of the greedy policies (no exploration, no learning).

        Args:
            envs: another wrapper of the same goals and environment kind (its own batch).
            episodes: finished episodes to count (at least).
            seed: reset seed of ``envs``.
            max_episode_steps: the episode limit of ``envs`` (bounds the steps run).
        """
        n = envs.num_envs
        obs, _ = envs.reset(seed=seed)
        s = self.env_states(obs["obs"])
        q = self.automaton.joint_ids(obs["automata"])
        option = np.full(n, -1, dtype=np.int64)
        restart = np.zeros(n, dtype=bool)
        successes: list[bool] = []
        limit = 10 * episodes * int(max_episode_steps) // n + 10
        for _ in range(limit):
            if len(successes) >= episodes:
                break
            need = option < 0
            if need.any():
                option[need] = self.select_options(q[need], s[need], greedy=True)
            obs, _, terminated, truncated, info = envs.step(self.select_actions(option, s, True))
            s2 = self.env_states(obs["obs"])
            q2 = self.automaton.joint_ids(obs["automata"])
            valid = ~restart
            option[valid & ((q2 != q) | terminated | truncated)] = -1
            done = valid & (terminated | truncated)
            satisfied = np.asarray(np.asarray(info["satisfied"]).all(axis=1), dtype=bool)
            successes.extend(bool(x) for x in satisfied[done])
            option[restart] = -1
            restart = done
            s, q = s2, q2
        return float(np.mean(successes[:episodes])) if successes else float("nan")

    def learn(
        self,
        total_steps: int,
        callback: Callable[[HRM, HRMProgress], bool | None] | None = None,
        callback_every: int | None = None,
    ) -> HRMResult:
        """Run until ``total_steps`` transitions more have been learned from.

        Args:
            total_steps: the budget of environment transitions (all sub-environments).
            callback: ``callback(agent, progress)`` every ``callback_every`` transitions
                and at the end; ``False`` stops.
            callback_every: see ``callback`` (default :attr:`report_every`).
        """
        if callback_every is None:
            callback_every = self.report_every
        c = self.config
        envs, n = self.envs, self.envs.num_envs
        obs, _ = envs.reset(seed=self.seed)
        s = self.env_states(obs["obs"])
        q = self.automaton.joint_ids(obs["automata"])
        option = np.full(n, -1, dtype=np.int64)
        o_state = np.zeros(n, dtype=np.int64)
        o_joint = np.zeros(n, dtype=np.int64)
        o_return = np.zeros(n)
        o_discount = np.ones(n)
        ep_return = np.zeros(n)
        ep_length = np.zeros(n, dtype=np.int64)
        restart = np.zeros(n, dtype=bool)
        goal = self.global_step + int(total_steps)
        next_report = self.global_step + callback_every
        while self.global_step < goal:
            need = option < 0
            if need.any():
                option[need] = self.select_options(q[need], s[need])
                o_state[need], o_joint[need] = s[need], q[need]
                o_return[need], o_discount[need] = 0.0, 1.0
            a = self.select_actions(option, s)
            obs, reward, terminated, truncated, info = envs.step(a)
            terminated, truncated = np.asarray(terminated), np.asarray(truncated)
            s2 = self.env_states(obs["obs"])
            q2 = self.automaton.joint_ids(obs["automata"])
            valid = ~restart
            v = np.flatnonzero(valid)
            if v.size:
                cols = np.asarray(envs.last_columns)[v]
                # the options stop where the base env ends the episode; the automata's own
                # ending holds for the actual automaton state only, not counterfactually
                base_end = terminated[v] & ~self.automaton.terminated[q[v], cols]
                self._learn_options(s[v], a[v], s2[v], cols, base_end)
                o_return[v] += o_discount[v] * reward[v]
                o_discount[v] *= c.gamma
                ep_return[v] += reward[v]
                ep_length[v] += 1
                self.global_step += int(v.size)
            stop = valid & ((q2 != q) | terminated | truncated)
            if stop.any():
                r = np.flatnonzero(stop)
                best = np.where(self.available[q2[r]], self.q_high[q2[r], s2[r]], -np.inf)
                best = np.where(self.available[q2[r]].any(axis=1), best.max(axis=1), 0.0)
                boot = np.where(terminated[r], 0.0, o_discount[r] * best)
                idx = (o_joint[r], o_state[r], option[r])
                td = o_return[r] + boot - self.q_high[idx]
                _mean_update(self.q_high, idx, td, c.learning_rate)
                option[r] = -1
            done = valid & (terminated | truncated)
            if done.any():
                satisfied = np.asarray(np.asarray(info["satisfied"]).all(axis=1))
                for i in np.flatnonzero(done).tolist():
                    self.episodes.append(
                        EpisodeRecord(
                            self.global_step,
                            i,
                            float(ep_return[i]),
                            int(ep_length[i]),
                            bool(satisfied[i]),
                            bool(terminated[i]),
                        )
                    )
                ep_return[done], ep_length[done] = 0.0, 0
            option[restart] = -1  # the reset step: the new episode starts here
            restart = done
            s, q = s2, q2
            self.num_updates += 1
            if callback is not None and (
                self.global_step >= next_report or self.global_step >= goal
            ):
                next_report += callback_every
                report = HRMProgress(self.global_step, self.num_updates, len(self.episodes))
                if callback(self, report) is False:
                    break
        return HRMResult(self.global_step, tuple(self.episodes))


class HRMPolicy:
    """How an :class:`HRM` acts: an option per automaton state, run until the state changes.

    At an episode's start and whenever a row's joint automaton state changes, the policy
    over options of the new state picks an option (the greedy one among those that start
    there, ties broken at random by the policy's seeded generator); every step then takes
    the running option's greedy action, as :meth:`HRM.learn` executes options.

    Args:
        agent: the learner (its tables are read live, not copied).
        greedy: greedy choices (True) or ε-greedy ones with ``agent.config.epsilon``.
        seed: seeds the tie-breaking and the exploration.
    """

    def __init__(self, agent: HRM, *, greedy: bool = True, seed: int = 0) -> None:
        """Start with no running option."""
        self.agent, self.greedy = agent, bool(greedy)
        self.rng = np.random.default_rng(int(seed))
        self._option: np.ndarray = np.zeros(0, dtype=np.int64)
        self._joint: np.ndarray = np.zeros(0, dtype=np.int64)

    def act(self, obs: Any, episode_start: np.ndarray) -> np.ndarray:
        """The running options' actions for the batch ``obs`` (see the class docstring)."""
        a = self.agent
        s = a.env_states(obs["obs"])
        q = a.automaton.joint_ids(obs["automata"])
        if self._option.shape != q.shape:
            self._option, self._joint = np.full(q.shape, -1, dtype=np.int64), q.copy()
        eps = 0.0 if self.greedy else a.config.epsilon
        need = np.asarray(episode_start, dtype=bool) | (q != self._joint) | (self._option < 0)
        if need.any():
            self._option[need] = greedy_with_ties(
                a.q_high[q[need], s[need]], a.available[q[need]], eps, self.rng
            )
        self._joint = q.copy()
        return greedy_with_ties(a.q_options[self._option, s], None, eps, self.rng)


def make_hrm(
    envs: VectorEnv,
    goals: Goals,
    labeler: BatchLabeler,
    env_states: StateIndex,
    config: HRMConfig | None = None,
    *,
    seed: int = 0,
    start_letters: Sequence[int] | None = None,
) -> HRM:
    """HRM on a batched environment with goals: the product MDP is built here.

    Args:
        envs: a batched environment (``NEXT_STEP`` autoreset, ``reset_mask``).
        goals: as for :class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper`.
        labeler: a batched labeler.
        env_states: numbers the base observations.
        config: the settings.
        seed: the run's seed.
        start_letters: see :class:`HRM`.
    """
    wrapper = VectorTemporalGoalWrapper(envs, goals, labeler)
    return HRM(wrapper, env_states, config, seed=seed, start_letters=start_letters)
