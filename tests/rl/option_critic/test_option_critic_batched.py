"""Tabular learners vectorised across runs: each run's update is the one-run learner's."""

from __future__ import annotations

import numpy as np
import pytest

from ldlf.rl.envs import FourRoomsEnv
from ldlf.rl.option_critic import TabularActorCritic
from ldlf.rl.option_critic.batched import (
    BatchedActorCritic,
    BatchedIntraOptionQ,
    BatchedOptionCritic,
    BatchedSarsa,
    GoalGridRuns,
    RunSteps,
    run_goal_change,
    sample_rows,
)
from ldlf.rl.option_critic.tabular import OptionCriticConfig, TabularOptionCritic

S, A, R = 6, 3, 4


def transitions_batch(rng: np.random.Generator, terminal_every: int = 5) -> tuple:
    s = rng.integers(S, size=R)
    a = rng.integers(A, size=R)
    s2 = rng.integers(S, size=R)
    reward = rng.normal(size=R)
    terminated = rng.random(R) < 1.0 / terminal_every
    return s, a, reward, s2, terminated


@pytest.mark.parametrize("cost", [0.0, 0.05])
def test_batched_option_critic_update_is_the_one_run_update(cost: float) -> None:
    rng = np.random.default_rng(0)
    config = OptionCriticConfig(
        num_options=3, temperature=0.3, deliberation_cost=cost, termination_regulariser=0.01
    )
    batch = BatchedOptionCritic(R, S, A, np.random.default_rng(1), config)
    for name in ("theta", "nu", "q_omega", "q_u"):
        getattr(batch, name)[...] = rng.normal(size=getattr(batch, name).shape)
    singles = []
    for i in range(R):
        one = TabularOptionCritic(S, A, config, seed=0)
        for name in ("theta", "nu", "q_omega", "q_u"):
            getattr(one, name)[...] = getattr(batch, name)[i]
        singles.append(one)
    runs = np.arange(R)
    for _ in range(30):
        batch.option[:] = rng.integers(3, size=R)
        s, a, reward, s2, terminated = transitions_batch(rng)
        errors = batch.update(RunSteps(runs, s, a, reward, s2, terminated, np.zeros(R, dtype=bool)))
        for i, one in enumerate(singles):
            e = one.update(
                int(s[i]),
                int(batch.option[i]),
                int(a[i]),
                float(reward[i]),
                int(s2[i]),
                bool(terminated[i]),
            )
            assert errors[i] == pytest.approx(e, abs=1e-12)
    for i, one in enumerate(singles):
        for name in ("theta", "nu", "q_omega", "q_u"):
            np.testing.assert_allclose(getattr(batch, name)[i], getattr(one, name), atol=1e-12)


def test_batched_actor_critic_update_is_the_one_run_update() -> None:
    rng = np.random.default_rng(2)
    batch = BatchedActorCritic(R, S, A, np.random.default_rng(3), temperature=0.2)
    for name in ("theta", "v", "q"):
        getattr(batch, name)[...] = rng.normal(size=getattr(batch, name).shape)
    singles = []
    for i in range(R):
        one = TabularActorCritic(S, A, temperature=0.2, seed=0)
        for name in ("theta", "v", "q"):
            getattr(one, name)[...] = getattr(batch, name)[i]
        singles.append(one)
    runs = np.arange(R)
    for _ in range(30):
        s, a, reward, s2, terminated = transitions_batch(rng)
        batch.learn(RunSteps(runs, s, a, reward, s2, terminated, np.zeros(R, dtype=bool)))
        for i, one in enumerate(singles):
            one.update(int(s[i]), int(a[i]), float(reward[i]), int(s2[i]), bool(terminated[i]))
    for i, one in enumerate(singles):
        for name in ("theta", "v", "q"):
            np.testing.assert_allclose(getattr(batch, name)[i], getattr(one, name), atol=1e-12)


def test_sarsa_update_by_hand() -> None:
    sarsa = BatchedSarsa(2, 3, 2, np.random.default_rng(0), gamma=0.9, step_size=0.5)
    sarsa.q[:, 1] = [[0.0, 0.4], [0.0, 0.4]]  # a' = 1 in state 1 (T = 0.001: greedy)
    runs = np.arange(2)
    sarsa.learn(
        RunSteps(
            runs,
            np.array([0, 0]),
            np.array([1, 0]),
            np.array([0.0, 1.0]),
            np.array([1, 2]),
            np.array([False, True]),
            np.array([False, False]),
        )
    )
    # run 0: 0.5 (0 + 0.9 * 0.4); run 1 terminated: 0.5 * 1
    assert sarsa.q[0, 0].tolist() == pytest.approx([0.0, 0.18])
    assert sarsa.q[1, 0].tolist() == pytest.approx([0.5, 0.0])
    assert sarsa.act(runs[:1], np.array([1])).tolist() == [1]


def test_sample_rows_follows_the_probabilities() -> None:
    rng = np.random.default_rng(4)
    p = np.tile([0.1, 0.0, 0.6, 0.3], (200_000, 1))
    counts = np.bincount(sample_rows(p, rng), minlength=4) / 200_000
    np.testing.assert_allclose(counts, [0.1, 0.0, 0.6, 0.3], atol=0.005)


def test_goal_grid_runs_sample_the_model_and_never_start_at_the_goal() -> None:
    env = FourRoomsEnv(goal=None, slip="empty_neighbour")
    p = env.mdp.transitions
    corner = env.layout.state_of((1, 1))
    n = 60_000
    runs = GoalGridRuns(p, np.full(n, corner), np.random.default_rng(5), max_episode_steps=3)
    assert not np.any(runs.state == corner)
    assert np.bincount(runs.state, minlength=104)[corner] == 0
    start = env.layout.state_of((2, 2))
    runs.state[:] = start
    nxt, reward, terminated, truncated = runs.step(np.arange(n), np.zeros(n, dtype=np.int64))
    freq = np.bincount(nxt, minlength=104) / n
    np.testing.assert_allclose(freq, p[start, 0], atol=0.01)
    assert not terminated.any() and not truncated.any() and not reward.any()


def test_goal_change_protocol_on_a_corridor() -> None:
    # three cells, "right" always moves right; the goal moves from the right end (2) to the
    # left end (0), which an always-right learner never reaches again: cut at the horizon
    p = np.zeros((3, 1, 3))
    p[0, 0, 1] = p[1, 0, 2] = p[2, 0, 2] = 1.0

    class Right:
        def begin(self, runs: np.ndarray, states: np.ndarray) -> None:
            pass

        def act(self, runs: np.ndarray, states: np.ndarray) -> np.ndarray:
            return np.zeros(runs.size, dtype=np.int64)

        def learn(self, *args: np.ndarray) -> None:
            pass

    result = run_goal_change(
        lambda n, rng: Right(),
        p,
        2,
        np.zeros(5, dtype=np.int64),
        episodes=6,
        switch=4,
        seed=0,
        max_episode_steps=7,
    )
    assert result.steps.shape == (5, 6)
    assert set(result.steps[:, :4].ravel().tolist()) <= {1, 2}
    assert np.all(result.steps[:, 4:] == 7)
    assert result.goals.tolist() == [[2, 0]] * 5


@pytest.mark.slow
def test_batched_option_critic_learns_four_rooms() -> None:
    env = FourRoomsEnv(goal=None, slip="empty_neighbour")
    goal = env.layout.state_of((9, 7))
    config = OptionCriticConfig(num_options=4, temperature=0.001)
    result = run_goal_change(
        lambda n, rng: BatchedOptionCritic(n, 104, 4, rng, config),
        env.mdp.transitions,
        goal,
        np.full(16, goal),
        episodes=120,
        switch=120,
        seed=0,
    )
    first, last = result.steps[:, :10].mean(), result.steps[:, -20:].mean()
    assert last < first / 3
    assert np.all(result.decisions >= 1)


@pytest.mark.parametrize("step_size", [None, 0.3])
def test_batched_intra_option_q_is_the_one_run_update(step_size: float | None) -> None:
    from ldlf.rl.options import hallway_options, primitive_options
    from ldlf.rl.options.intra_option import IntraOptionQLearning
    from ldlf.rl.options.models import markov_option_arrays

    env = FourRoomsEnv(goal=(9, 7), gamma=0.9)
    options = primitive_options(4) + hallway_options(env.layout)
    pi, beta, available = markov_option_arrays(env.mdp, options)
    runs = np.arange(3)
    batch = BatchedIntraOptionQ(
        3, pi, beta, available, gamma=0.9, step_size=step_size, exponent=0.6
    )
    singles = [
        IntraOptionQLearning(env.mdp, options, step_size=step_size, exponent=0.6) for _ in runs
    ]
    rng = np.random.default_rng(6)
    state = rng.integers(104, size=3)
    for _ in range(3000):
        action = rng.integers(4, size=3)
        # a random walk over the cells (any next state will do for the update rule)
        nxt = np.array(
            [
                rng.choice(np.flatnonzero(env.mdp.transitions[s, a]))
                for s, a in zip(state, action, strict=True)
            ]
        )
        reward = rng.normal(size=3)
        terminated = env.mdp.terminal[nxt]
        batch.update(
            RunSteps(runs, state, action, reward, nxt, terminated, np.zeros(3, dtype=bool))
        )
        for i, one in enumerate(singles):
            one.update(
                int(state[i]), int(action[i]), float(reward[i]), int(nxt[i]), bool(terminated[i])
            )
        state = np.where(terminated, rng.integers(104, size=3), nxt)
    for i, one in enumerate(singles):
        np.testing.assert_allclose(batch.q[i], one.q, atol=1e-10)
    assert np.abs(batch.q[:, :, 4:]).max() > 0  # the hallway options learned too
