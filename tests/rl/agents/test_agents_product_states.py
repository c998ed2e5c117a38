"""The adapter from product observations to integer states, and options run over it."""

from __future__ import annotations

import numpy as np
import pytest

from ldlf import automata
from ldlf.rl import TemporalGoalWrapper
from ldlf.rl.agents.product_states import GridHeadingStates, ProductStates, TabularProductEnv
from ldlf.rl.counterfactual import Counterfactual
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler, order_formula
from ldlf.rl.envs.maps import parse_map
from ldlf.rl.options.execution import env_stepper, execute_option
from ldlf.rl.product import GoalProduct


def _product_env(base: SapientinoCase, goals: list[tuple[str, float]]) -> TabularProductEnv:
    wrapped = TemporalGoalWrapper(base, goals, SapientinoLabeler())
    return TabularProductEnv(wrapped, GridHeadingStates.from_env(base))


def test_grid_heading_states_round_trip_every_cell_and_heading() -> None:
    idx = GridHeadingStates(5, 3, 4)
    seen = set()
    for y in range(3):
        for x in range(5):
            for k in range(4):
                theta = k * np.pi / 2
                s = int(idx(np.array([x, y, np.cos(theta), np.sin(theta)]))[0])
                assert idx.decode(s) == (x, y, k)
                seen.add(s)
    assert seen == set(range(idx.num_states))


def test_continuous_dynamics_are_refused() -> None:
    with pytest.raises(ValueError, match="discrete dynamics"):
        GridHeadingStates.from_env(SapientinoCase(dynamics="continuous"))


def test_product_states_follow_the_wrapper_step_by_step() -> None:
    base = SapientinoCase("examples/maps/two_colors.txt")
    env = _product_env(base, [(base.goal_formula, 1.0), ("G !green", 0.5)])
    wrapper = env.env
    rng = np.random.default_rng(3)
    s, _ = env.reset(seed=0)
    grid = GridHeadingStates.from_env(base)
    for _ in range(3000):
        env_state, joint = env.product.split(s)
        assert grid.decode(int(env_state)) == (*base.cell, base.heading_index)
        assert env.automaton.automata[int(joint)].tolist() == list(wrapper.automaton_states)
        s, _, term, trunc, _ = env.step(int(rng.integers(5)))
        assert env.observation_space.contains(s)
        if term or trunc:
            s, _ = env.reset()


def test_product_index_and_split_are_inverse() -> None:
    automaton = Counterfactual(
        GoalProduct([automata.compile(order_formula(["red", "green"]))], [1.0])
    )
    p = ProductStates(GridHeadingStates(4, 2), automaton)
    states = np.arange(p.num_states)
    env_state, joint = p.split(states)
    assert p.index(env_state, joint).tolist() == states.tolist()
    assert p.num_states == 4 * 2 * 4 * automaton.num_states


def test_an_automaton_option_runs_with_call_and_return_over_product_states() -> None:
    from ldlf.rl.agents.config import HRMConfig
    from ldlf.rl.training.hrm_tasks import make_sapientino_hrm

    grid_map = parse_map("r = red\n---\n>.r\n")
    config = HRMConfig(option_q_init=0.0)
    agent = make_sapientino_hrm(config, map_file=grid_map, seed=0, num_envs=1)
    (option,) = [o for o in agent.options if o.guard == "red"]
    # by hand: forward, forward, beep
    idx = agent.env_states
    east = 0
    for x, action in ((0, 2), (1, 2), (2, 4)):
        agent.q_options[option.index, (0 * 3 + x) * 4 + east, action] = 1.0
    env = _product_env(SapientinoCase(grid_map), [(order_formula(["red"]), 1.0)])
    assert env.automaton.num_states == agent.automaton.num_states
    s, _ = env.reset(seed=0)
    framework = agent.framework_options()[option.index]
    assert framework.initiates(s)
    run = execute_option(framework, s, env_stepper(env), np.random.default_rng(0))
    assert [t.action for t in run.transitions] == [2, 2, 4]
    assert run.terminated and run.reward == 1.0
    assert int(env.product.split(run.next_state)[1]) == option.target
    assert idx.num_states == 3 * 1 * 4
