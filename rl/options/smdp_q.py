"""SMDP Q-learning over options (Bradtke & Duff 1995; Sutton, Precup & Singh 1999).

After running option ``o`` from ``s`` for ``k`` steps with discounted cumulative reward
``r`` and landing in ``s'``::

    Q(s, o) += alpha [r + gamma^k max_{o' in O_s'} Q(s', o') - Q(s, o)]
"""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np

from ldlf.rl.options.execution import Execution, env_stepper, execute_option
from ldlf.rl.options.option import OptionBase
from ldlf.rl.tabular.records import TabularEpisode
from ldlf.rl.tabular.sampling import epsilon_greedy
from ldlf.rl.tabular.schedules import VisitStepSize

__all__ = ["SMDPQLearning"]


class SMDPQLearning:
    """Tabular SMDP Q-learning with epsilon-greedy selection among available options.

    Args:
        num_states: Number of states.
        options: The option set (any :class:`~ldlf.rl.options.option.OptionBase`).
        gamma: Discount factor.
        step_size: Constant step size, or ``None`` for ``1/n(s, o)``.
        epsilon: Exploration probability.
        seed: Seed of the agent's generator (option choice and execution).
        initial_value: Initial entries of ``Q``.
    """

    def __init__(
        self,
        num_states: int,
        options: Sequence[OptionBase],
        *,
        gamma: float,
        step_size: float | None = 0.1,
        epsilon: float = 0.1,
        seed: int | None = None,
        initial_value: float = 0.0,
    ) -> None:
        if not 0.0 <= gamma <= 1.0:
            raise ValueError(f"expected gamma in [0, 1], actually: {gamma}")
        if not 0.0 <= epsilon <= 1.0:
            raise ValueError(f"expected epsilon in [0, 1], actually: {epsilon}")
        if len(options) == 0:
            raise ValueError("expected at least one option, actually: none")
        self.options = list(options)
        self.gamma = float(gamma)
        self.epsilon = float(epsilon)
        self.rng = np.random.default_rng(seed)
        self.q = np.full((num_states, len(self.options)), float(initial_value))
        self.available = np.array(
            [[o.initiates(s) for o in self.options] for s in range(num_states)], dtype=bool
        )
        self._alpha = VisitStepSize(self.q.shape, step_size)

    def select(self, state: int, *, greedy: bool = False) -> int:
        """Index of the option to start in ``state``."""
        return epsilon_greedy(
            self.q[state], self.available[state], 0.0 if greedy else self.epsilon, self.rng
        )

    def update(
        self,
        state: int,
        option: int,
        reward: float,
        duration: int,
        next_state: int,
        terminated: bool,
    ) -> float:
        """Applies one SMDP Q-learning update.

        Args:
            state: Where the option started.
            option: Option index.
            reward: Discounted cumulative reward of the run.
            duration: Number of primitive steps ``k``.
            next_state: Where it ended.
            terminated: Whether the episode ended (no bootstrap).

        Returns:
            The TD error.
        """
        if duration <= 0:
            raise ValueError(f"expected a positive duration, actually: {duration}")
        bootstrap = 0.0
        if not terminated:
            allowed = self.available[next_state]
            bootstrap = self.gamma**duration * float(self.q[next_state, allowed].max())
        error = reward + bootstrap - self.q[state, option]
        self.q[state, option] += self._alpha((state, option)) * error
        return float(error)

    def learn_from(self, option: int, execution: Execution) -> float:
        """Updates from an :class:`~ldlf.rl.options.execution.Execution` (skips truncated runs)."""
        if execution.truncated and not execution.terminated:
            return 0.0
        return self.update(
            execution.start_state,
            option,
            execution.reward,
            execution.duration,
            execution.next_state,
            execution.terminated,
        )

    def run_episode(
        self, env: gym.Env, *, seed: int | None = None, max_steps: int = 10_000
    ) -> TabularEpisode:
        """Plays and learns from one episode.

        Args:
            env: A gymnasium env with integer observations.
            seed: Passed to ``env.reset``.
            max_steps: Primitive-step budget of the episode.

        Returns:
            The :class:`~ldlf.rl.tabular.records.TabularEpisode`.
        """
        state, _ = env.reset(seed=seed)
        step = env_stepper(env)
        steps = 0
        ret, discount, total = 0.0, 1.0, 0.0
        durations: list[int] = []
        terminated = False
        while steps < max_steps:
            o = self.select(int(state))
            run = execute_option(
                self.options[o],
                int(state),
                step,
                self.rng,
                gamma=self.gamma,
                max_steps=max_steps - steps,
            )
            self.learn_from(o, run)
            durations.append(run.duration)
            total += sum(t.reward for t in run.transitions)
            ret += discount * run.reward
            discount *= self.gamma**run.duration
            steps += run.duration
            state = run.next_state
            terminated = run.terminated
            if run.terminated or run.truncated:
                break
        return TabularEpisode(steps, total, ret, terminated, tuple(durations))
