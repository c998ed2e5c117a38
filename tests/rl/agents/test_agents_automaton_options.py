"""Automaton-derived options: the option set, subgoal pseudo-rewards and terminations."""

from __future__ import annotations

import numpy as np

from ldlf import automata
from ldlf.rl.agents.automaton_options import automaton_options, option_outcomes
from ldlf.rl.counterfactual import Counterfactual
from ldlf.rl.envs.sapientino import order_formula
from ldlf.rl.product import GoalProduct


def _automaton(*formulas: str, start_letters: list[int] | None = None) -> Counterfactual:
    product = GoalProduct([automata.compile(f) for f in formulas], [1.0] * len(formulas))
    return Counterfactual(product, start_letters=start_letters)


def test_order_goal_has_one_option_per_edge_between_distinct_states() -> None:
    cf = _automaton(order_formula(["red", "green"]), start_letters=[0])
    # DFA: 0 initial, 1 after red, 2 sink, 3 accepting (see the DFA's transitions)
    got = [(o.name, o.guard) for o in automaton_options(cf)]
    assert got == [
        ("q0->1", "!green & red"),
        ("q0->2", "green"),
        ("q1->2", "red"),
        ("q1->3", "green & !red"),
    ]


def test_outcomes_by_hand_for_the_two_colour_order() -> None:
    cf = _automaton(order_formula(["red", "green"]), start_letters=[0])
    opts = automaton_options(cf)
    # atoms sorted: bit 0 green, bit 1 red; the default columns are the masks
    empty, green, red, both = 0, 1, 2, 3
    out = option_outcomes(
        cf, opts, np.array([empty, red, green, both]), success_reward=1.0, failure_reward=-0.5
    )
    # options: q0->1 (red), q0->2 (green), q1->2 (red), q1->3 (green & !red)
    assert out.success.tolist() == [
        [False, False, False, False],
        [True, False, True, False],
        [False, True, False, True],
        [False, True, True, False],
    ]
    assert out.terminate.tolist() == [
        [False, False, False, False],
        [True, True, True, True],
        [True, True, True, True],
        [True, True, True, True],
    ]
    assert out.pseudo_reward.tolist() == [
        [0.0, 0.0, 0.0, 0.0],
        [1.0, -0.5, 1.0, -0.5],
        [-0.5, 1.0, -0.5, 1.0],
        [-0.5, 1.0, 1.0, -0.5],
    ]


def test_step_reward_where_the_letter_keeps_the_state() -> None:
    cf = _automaton("F(a & X F b)")
    out = option_outcomes(cf, automaton_options(cf), np.array([0, 2]), step_reward=-0.01)
    # q0->1 waits for a: {b} keeps q0; q1->2 waits for b: {} keeps q1
    assert out.pseudo_reward.tolist() == [[-0.01, -0.01], [-0.01, 1.0]]
    assert out.terminate.tolist() == [[False, False], [False, True]]


def test_states_where_no_agent_acts_have_no_options() -> None:
    cf = _automaton("F(a & X F b)")
    assert [o.source for o in automaton_options(cf)] == [0, 1]
    assert 2 not in cf.acting.tolist()


def test_two_goals_joint_states_and_guards_as_letters() -> None:
    cf = _automaton("F a", "F b", start_letters=[0])
    opts = automaton_options(cf)
    names = [o.name for o in opts]
    # (1, 1) ends the episode (both accepted): no options from it
    assert names == [
        "q(0,0)->(0,1)",
        "q(0,0)->(1,0)",
        "q(0,0)->(1,1)",
        "q(0,1)->(1,1)",
        "q(1,0)->(1,1)",
    ]
    assert opts[2].guard == "letters {a, b}"
    assert opts[0].guard == "letters {b}"
    assert opts[3].guard == "letters {a} {a, b}"
