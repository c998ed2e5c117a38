"""Call-and-return execution of Markov, semi-Markov and nested options."""

from __future__ import annotations

import numpy as np
import pytest
from tabular_helpers import chain_mdp

from ldlf.rl.options.execution import env_stepper, execute_option
from ldlf.rl.options.option import (
    Option,
    SequenceOption,
    TimeoutOption,
    primitive_option,
    primitive_options,
)
from ldlf.rl.tabular.env import TabularEnv


def chain_env(n: int = 6) -> TabularEnv:
    env = TabularEnv(chain_mdp(n), max_episode_steps=100)
    env.reset(seed=0, options={"state": 0})
    return env


def go_right(n: int, stop_at: int) -> Option:
    beta = np.zeros(n)
    beta[stop_at:] = 1.0
    return Option(np.ones(n, bool), np.ones((n, 1)), beta, name=f"right->{stop_at}")


def test_primitive_option_takes_exactly_one_step() -> None:
    env = chain_env()
    run = execute_option(primitive_option(0, 1), 0, env_stepper(env), np.random.default_rng(0))
    assert (run.duration, run.next_state, run.reward) == (1, 1, 1.0)
    assert [o.name for o in primitive_options(3)] == ["a0", "a1", "a2"]
    assert primitive_option(2, 3).action_probabilities(5).tolist() == [0.0, 0.0, 1.0]


def test_markov_option_runs_until_beta_and_discounts_reward() -> None:
    env = chain_env()
    run = execute_option(go_right(6, 3), 0, env_stepper(env), np.random.default_rng(0), gamma=0.5)
    assert run.duration == 3 and run.next_state == 3
    assert run.reward == pytest.approx(1 + 0.5 + 0.25)
    assert [t.state for t in run.transitions] == [0, 1, 2]
    assert not run.terminated and not run.truncated


def test_episode_termination_stops_the_whole_stack() -> None:
    env = chain_env(4)
    nested = SequenceOption([go_right(4, 10), 0])
    run = execute_option(nested, 0, env_stepper(env), np.random.default_rng(0))
    assert run.terminated and run.next_state == 3 and run.duration == 3


def test_timeout_option_is_semi_markov_with_fresh_counter() -> None:
    env = chain_env(10)
    option = TimeoutOption(go_right(10, 9), 2)
    assert not option.is_markov and go_right(3, 1).is_markov
    rng = np.random.default_rng(0)
    first = execute_option(option, 0, env_stepper(env), rng)
    second = execute_option(option, first.next_state, env_stepper(env), rng)
    assert (first.duration, first.next_state) == (2, 2)
    assert (second.duration, second.next_state) == (2, 4)


def test_sequence_calls_and_returns_in_order() -> None:
    env = chain_env(10)
    inner = SequenceOption([go_right(10, 2), 0], name="inner")
    outer = SequenceOption([inner, TimeoutOption(go_right(10, 9), 3)], name="outer")
    run = execute_option(outer, 0, env_stepper(env), np.random.default_rng(0), gamma=1.0)
    # inner: 2 steps to state 2, then one primitive step; then the time-out option: 3 steps.
    assert run.duration == 6 and run.next_state == 6 and run.reward == 6.0
    assert run.max_depth == 3


def test_max_steps_truncates_and_depth_is_bounded() -> None:
    env = chain_env(10)
    run = execute_option(
        go_right(10, 9), 0, env_stepper(env), np.random.default_rng(0), max_steps=4
    )
    assert run.truncated and run.duration == 4
    deep = SequenceOption([SequenceOption([SequenceOption([0])])])
    env = chain_env(10)
    with pytest.raises(ValueError, match="nesting depth"):
        execute_option(deep, 0, env_stepper(env), np.random.default_rng(0), max_depth=2)


def test_options_outside_initiation_set_are_refused() -> None:
    env = chain_env(5)
    only_at_two = Option(np.arange(5) == 2, np.ones((5, 1)), np.ones(5))
    with pytest.raises(ValueError, match="initiation set"):
        execute_option(only_at_two, 0, env_stepper(env), np.random.default_rng(0))
    with pytest.raises(ValueError, match="initiation set"):
        execute_option(
            SequenceOption([0, only_at_two]), 0, env_stepper(env), np.random.default_rng(0)
        )


def test_stochastic_termination_has_geometric_duration() -> None:
    n = 200
    option = Option(np.ones(n, bool), np.ones((n, 1)), np.full(n, 0.25))
    rng = np.random.default_rng(3)
    durations = []
    for _ in range(400):
        env = TabularEnv(chain_mdp(n))
        env.reset(seed=int(rng.integers(1 << 30)), options={"state": 0})
        durations.append(execute_option(option, 0, env_stepper(env), rng).duration)
    # Mean of a geometric(1/4) duration is 4; standard error ~ 0.17.
    assert np.mean(durations) == pytest.approx(4.0, abs=0.6)


def test_sequence_rejects_bad_children() -> None:
    with pytest.raises(ValueError, match="at least one child"):
        SequenceOption([])
    with pytest.raises(ValueError, match="options or action indices"):
        SequenceOption(["left"])  # type: ignore[list-item]
    with pytest.raises(ValueError, match="positive max_steps"):
        TimeoutOption(go_right(3, 1), 0)
