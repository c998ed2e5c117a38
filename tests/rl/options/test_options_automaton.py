"""Automaton-derived options: the option set, subgoal pseudo-rewards and terminations."""

from __future__ import annotations

import numpy as np
import pytest

from ldlf import automata
from ldlf.rl.envs.sapientino import order_formula
from ldlf.rl.options.automaton import (
    AutomatonTable,
    automaton_options,
    option_outcomes,
)
from ldlf.rl.product import GoalProduct


def _table(*formulas: str) -> AutomatonTable:
    return AutomatonTable.from_dfas([automata.compile(f) for f in formulas])


def test_order_goal_has_one_option_per_edge_between_distinct_states() -> None:
    t = _table(order_formula(["red", "green"]))
    # DFA: 0 initial, 1 after red, 2 sink, 3 accepting (see the DFA's transitions)
    got = [(o.name, o.guard) for o in automaton_options(t)]
    assert got == [
        ("q0->1", "!green & red"),
        ("q0->2", "green"),
        ("q1->2", "red"),
        ("q1->3", "green & !red"),
    ]


def test_outcomes_by_hand_for_the_two_colour_order() -> None:
    t = _table(order_formula(["red", "green"]))
    opts = automaton_options(t)
    # atoms sorted: bit 0 green, bit 1 red
    empty, green, red, both = 0, 1, 2, 3
    out = option_outcomes(
        t, opts, np.array([empty, red, green, both]), success_reward=1.0, failure_reward=-0.5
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
    t = _table("F(a & X F b)")
    out = option_outcomes(t, automaton_options(t), np.array([0, 2]), step_reward=-0.01)
    # q0->1 waits for a: {b} keeps q0; q1->2 waits for b: {} keeps q1
    assert out.pseudo_reward.tolist() == [[-0.01, -0.01], [-0.01, 1.0]]
    assert out.terminate.tolist() == [[False, False], [False, True]]


def test_final_states_have_no_options() -> None:
    t = _table("F(a & X F b)")
    assert t.done.tolist() == [False, False, True]
    assert [o.source for o in automaton_options(t)] == [0, 1]


def test_two_goals_joint_states_and_guards_as_letters() -> None:
    t = _table("F a", "F b")
    opts = automaton_options(t)
    names = [o.name for o in opts]
    assert names == [
        "q(0,0)->(0,1)",
        "q(0,0)->(1,0)",
        "q(0,0)->(1,1)",
        "q(0,1)->(1,1)",
        "q(1,0)->(1,1)",
    ]
    assert opts[2].guard == "letters {a, b}"
    assert opts[0].guard == "letters {b}"


def test_table_agrees_with_the_product_on_every_letter() -> None:
    dfas = [automata.compile(order_formula(["red", "green", "blue"])), automata.compile("G !red")]
    t = AutomatonTable.from_dfas(dfas, [1.0, 0.5], reward_on="enter", terminate_on="sink")
    product = GoalProduct(dfas, [1.0, 0.5], reward_on="enter", terminate_on="sink")
    for j in range(t.num_states):
        for mask in range(1 << len(t.atoms)):
            pj = product._id(t.states_of(j))
            nxt, _, paid, _, _, done, _ = product.transition(pj, mask)
            assert product.states(nxt) == t.states_of(int(t.next[j, mask]))
            assert paid == t.reward[j, mask]
            assert done == t.done[t.next[j, mask]]


def test_joint_of_reads_wrapper_rows_and_rejects_unreachable_ones() -> None:
    t = _table("F a", "F b")
    rows = np.array([t.states_of(j) for j in range(t.num_states)])
    assert t.joint_of(rows).tolist() == list(range(t.num_states))
    t2 = _table("F a", "G !a")  # reachable: (0, 0) and (1, 1) only
    assert t2.num_states == 2
    with pytest.raises(ValueError, match=r"reachable automaton states, actually: \[0, 1\]"):
        t2.joint_of(np.array([[0, 1]]))
    with pytest.raises(ValueError, match="expected automaton states below"):
        t2.joint_of(np.array([[0, 2]]))


def test_too_many_atoms_is_refused() -> None:
    formula = "F(" + " | ".join(f"p{i}" for i in range(17)) + ")"
    product = GoalProduct([automata.compile(formula)], [1.0])
    with pytest.raises(ValueError, match="at most 16"):
        AutomatonTable.from_product(product)
