"""HRM: every option learns from every transition; the policy over options; learning."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from ldlf.errors import ConfigError
from ldlf.rl.agents.config import HRMConfig
from ldlf.rl.agents.hrm import HRM
from ldlf.rl.agents.offpolicy import steps_to_threshold
from ldlf.rl.envs.maps import parse_map
from ldlf.rl.tabular.sampling import greedy_with_ties
from ldlf.rl.training.hrm_tasks import make_sapientino_hrm

_LINE = parse_map("r = red\ng = green\n---\n>.r.g\n")


def test_one_transition_updates_every_option_by_hand() -> None:
    c = HRMConfig(learning_rate=0.5, option_gamma=0.9, failure_reward=-1.0, option_q_init=0.0)
    agent = make_sapientino_hrm(c, map_file=_LINE, seed=0, num_envs=1)
    names = [o.name for o in agent.options]
    assert names == ["q0->1", "q0->2", "q1->2", "q1->3"]  # red, green(sink), red(sink), green
    agent.q_options[:, 9] = 2.0  # bootstrap values at the next state
    red = agent.automaton.column(agent.automaton.product.letter_mask({"red"}))
    agent._learn_options(
        np.array([8]), np.array([4]), np.array([9]), np.array([red]), np.array([False])
    )
    # red is the subgoal of q0->1 and of q1->2 (red again: the sink): 0.5 * 1, and stop;
    # q0->2 and q1->3 are left for another state: 0.5 * -1, and stop
    assert agent.q_options[:, 8, 4].tolist() == [0.5, -0.5, 0.5, -0.5]
    empty = agent.automaton.column(0)
    agent._learn_options(
        np.array([0]), np.array([2]), np.array([9]), np.array([empty]), np.array([False])
    )
    # no automaton change: bootstrap 0.9 * 2 for every option
    assert np.allclose(agent.q_options[:, 0, 2], 0.5 * 0.9 * 2.0)
    # the environment's own end stops every option
    agent._learn_options(
        np.array([1]), np.array([2]), np.array([9]), np.array([empty]), np.array([True])
    )
    assert np.allclose(agent.q_options[:, 1, 2], 0.0)


def test_duplicate_transitions_in_a_batch_are_averaged_not_summed() -> None:
    # summed, 16 sub-environments on the same start cell would multiply the step by 16
    agent = make_sapientino_hrm(
        HRMConfig(learning_rate=0.25, option_q_init=0.0), map_file=_LINE, num_envs=2
    )
    red = agent.automaton.column(agent.automaton.product.letter_mask({"red"}))
    agent._learn_options(
        np.array([8, 8]),
        np.array([4, 4]),
        np.array([9, 9]),
        np.array([red, red]),
        np.array([False, False]),
    )
    assert agent.q_options[0, 8, 4] == pytest.approx(0.25)
    assert agent.q_options[1, 8, 4] == pytest.approx(0.0)  # failure reward 0


def test_policy_over_options_chooses_only_options_of_the_automaton_state() -> None:
    agent = make_sapientino_hrm(HRMConfig(epsilon=1.0), map_file=_LINE, seed=1, num_envs=1)
    for q, allowed in ((0, {0, 1}), (1, {2, 3})):
        joint = agent.automaton.joint_ids(np.array([[q]]))
        picks = {
            int(agent.select_options(np.repeat(joint, 200), np.zeros(200, int))[i])
            for i in range(200)
        }
        assert picks == allowed


def test_greedy_with_ties_respects_the_mask_and_epsilon() -> None:
    rng = np.random.default_rng(0)
    values = np.array([[5.0, 1.0, 1.0]] * 300)
    mask = np.array([[False, True, True]] * 300)
    assert set(greedy_with_ties(values, mask, 0.0, rng).tolist()) == {1, 2}
    assert set(greedy_with_ties(values, None, 0.0, rng).tolist()) == {0}
    assert set(greedy_with_ties(values, None, 1.0, rng).tolist()) == {0, 1, 2}


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ConfigError, match="learning_rate in"):
        HRMConfig(learning_rate=0.0)
    with pytest.raises(ConfigError, match="epsilon in"):
        HRMConfig(epsilon=1.5)


def test_runs_are_reproducible_with_a_seed() -> None:
    runs = []
    for _ in range(2):
        agent = make_sapientino_hrm(HRMConfig(), seed=5, num_envs=4)
        res = agent.learn(3000)
        runs.append((res.steps, [(e.step, e.success) for e in res.episodes], agent.q_high.sum()))
    assert runs[0] == runs[1]


def test_learns_the_line_quickly() -> None:
    agent = make_sapientino_hrm(HRMConfig(epsilon=0.05), map_file=_LINE, seed=0, num_envs=4)
    res = agent.learn(8_000)
    assert res.success_rate(100) >= 0.9


def hrm_steps_to_0_9(seed: int, budget: int) -> int | None:
    """Two colours, HRM's defaults: the step at which the moving training success over 100
    episodes first reaches 0.9 (the run stops there), None if not within ``budget``."""
    agent = make_sapientino_hrm(HRMConfig(), seed=seed)

    def hit(a: HRM) -> int | None:
        return steps_to_threshold(a.episodes, np.array([e.success for e in a.episodes]), 0.9)

    agent.learn(budget, lambda a, _: hit(a) is None, callback_every=1_000)
    return hit(agent)


#: about twice the median of seeds 0-4 (benchmarks/results/slow_tests.json)
HRM_BUDGET = 35_000


@pytest.mark.slow
def test_two_colours_reach_0_9_success_on_most_seeds(seed_sweep: Callable[..., object]) -> None:
    """At least 4 of seeds 0-4 (examples/options/hrm_sapientino.py)."""
    seed_sweep(
        lambda seed: hrm_steps_to_0_9(seed, HRM_BUDGET),
        seeds=5,
        need=4,
        budget=HRM_BUDGET,
        what="HRM, two colours",
    )


def test_optimistic_initial_values() -> None:
    agent = make_sapientino_hrm(HRMConfig(), map_file=_LINE, num_envs=1)
    assert (agent.q_high == 1.0).all() and (agent.q_options == 1.0).all()
    agent = make_sapientino_hrm(
        HRMConfig(q_init=0.0, option_q_init=0.5), map_file=_LINE, num_envs=1
    )
    assert (agent.q_high == 0.0).all() and (agent.q_options == 0.5).all()


def test_greedy_evaluation_counts_successes() -> None:
    config = HRMConfig(option_q_init=0.0)
    agent = make_sapientino_hrm(config, map_file=_LINE, seed=0, num_envs=2)
    judge = make_sapientino_hrm(config, map_file=_LINE, seed=1, num_envs=2).envs
    # by hand: every option's policy goes east and beeps on its colour (red x=2, green x=4)
    east = 0
    for option in agent.options:
        colour_x = 2 if "red" in option.guard and "!red" not in option.guard else 4
        for x in range(5):
            agent.q_options[option.index, x * 4 + east] = 0.0
            agent.q_options[option.index, x * 4 + east, 4 if x == colour_x else 2] = 1.0
    # the policy over options prefers the right edge in each state
    agent.q_high[:] = 0.0
    for option in agent.options:
        if option.name in ("q0->1", "q1->3"):
            agent.q_high[option.source, :, option.index] = 1.0
    assert agent.evaluate(judge, 6) == 1.0
    for option in agent.options:  # now prefer the sink edges
        agent.q_high[option.source, :, option.index] = (
            1.0 if option.name in ("q0->2", "q1->2") else 0.0
        )
    assert agent.evaluate(judge, 6) == 0.0
