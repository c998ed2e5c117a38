"""Exact option models, SMDP value iteration and exact evaluation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tabular_helpers import chain_mdp, random_mdp, random_options

from ldlf.rl.options.models import (
    exact_option_model,
    exact_option_models,
    markov_option_arrays,
    option_values,
    smdp_value_iteration,
)
from ldlf.rl.options.option import Option, primitive_options
from ldlf.rl.options.policy_values import evaluate_pair_chain, evaluate_with_models
from ldlf.rl.tabular.mdp import TabularMDP, evaluate_policy, greedy_policy, value_iteration

seeds = st.integers(0, 2**32 - 1)


def test_option_model_matches_hand_computation_on_chain() -> None:
    mdp = chain_mdp(4, gamma=0.9)
    right = np.ones((4, 1))
    option = Option(np.ones(4, bool), right, np.array([1.0, 0.5, 1.0, 1.0]))
    reward, transition = exact_option_model(mdp, option)
    # From 0: one step to 1 (r=1); continue w.p. 1/2 for one more step to 2 (r=1).
    assert reward[0] == pytest.approx(1.0 + 0.9 * 0.5 * 1.0)
    assert transition[0, 1] == pytest.approx(0.9 * 0.5)
    assert transition[0, 2] == pytest.approx(0.9 * 0.5 * 0.9)
    assert transition[0].sum() == pytest.approx(0.45 + 0.405)
    assert reward[1] == pytest.approx(1.0)
    assert transition[1, 2] == pytest.approx(0.9)
    # Entering the terminal state ends the option even though nothing else would.
    assert reward[2] == pytest.approx(1.0)
    assert transition[2, 3] == pytest.approx(0.9)


def test_never_terminating_inside_gives_multi_step_model() -> None:
    mdp = chain_mdp(5, gamma=0.5)
    option = Option(np.ones(5, bool), np.ones((5, 1)), np.array([0.0, 0.0, 0.0, 1.0, 1.0]))
    reward, transition = exact_option_model(mdp, option)
    assert reward[0] == pytest.approx(1 + 0.5 + 0.25)
    assert transition[0, 3] == pytest.approx(0.125)
    assert np.count_nonzero(transition[0]) == 1


@settings(max_examples=15)
@given(seeds)
def test_primitive_option_models_are_one_step_models(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mdp = random_mdp(rng, 5, 3)
    models = exact_option_models(mdp, primitive_options(3))
    live = ~mdp.terminal
    for a in range(3):
        np.testing.assert_allclose(models.reward[a], mdp.rewards[:, a])
        # Transitions out of terminal states do not matter (their value is zero).
        np.testing.assert_allclose(
            models.transition[a][live], mdp.gamma * mdp.transitions[live, a], atol=1e-12
        )


@settings(max_examples=15)
@given(seeds)
def test_smdp_value_iteration_with_primitives_equals_mdp_value_iteration(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mdp = random_mdp(rng, 6, 3, gamma=0.8)
    mdp_vi = value_iteration(mdp, tolerance=1e-12)
    smdp_vi = smdp_value_iteration(exact_option_models(mdp, primitive_options(3)), tolerance=1e-12)
    np.testing.assert_allclose(smdp_vi.history, mdp_vi.history, atol=1e-10)
    assert smdp_vi.sweeps == mdp_vi.sweeps


@settings(max_examples=15)
@given(seeds)
def test_options_plus_primitives_keep_the_optimum_and_options_alone_do_not_beat_it(
    seed: int,
) -> None:
    rng = np.random.default_rng(seed)
    mdp = random_mdp(rng, 6, 2, gamma=0.85)
    options = random_options(rng, 6, 2, 3)
    v_star = value_iteration(mdp, tolerance=1e-12).values
    both = smdp_value_iteration(
        exact_option_models(mdp, primitive_options(2) + options), tolerance=1e-12
    ).values
    alone = smdp_value_iteration(exact_option_models(mdp, options), tolerance=1e-12).values
    np.testing.assert_allclose(both, v_star, atol=1e-8)
    assert np.all(alone <= v_star + 1e-8)


@settings(max_examples=15)
@given(seeds)
def test_model_based_and_pair_chain_evaluations_agree(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mdp = random_mdp(rng, 5, 3)
    options = random_options(rng, 5, 3, 3)
    models = exact_option_models(mdp, options)
    mu = rng.random((5, 3)) * models.available
    mu /= mu.sum(axis=1, keepdims=True)
    pi, beta, _ = markov_option_arrays(mdp, options)
    chain = evaluate_pair_chain(mdp, pi, 1.0 - beta, mu)
    np.testing.assert_allclose(chain.values, evaluate_with_models(models, mu), atol=1e-10)
    # Z(s, o) is the value of starting o in s, i.e. Q^mu(s, o) from the option models.
    q = option_values(models, chain.values)
    live = ~mdp.terminal
    np.testing.assert_allclose(chain.z[live], q[live], atol=1e-10)


@settings(max_examples=10)
@given(seeds)
def test_primitive_policy_over_options_equals_policy_evaluation(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mdp = random_mdp(rng, 5, 3)
    pi = rng.dirichlet(np.ones(3), size=5)
    models = exact_option_models(mdp, primitive_options(3))
    np.testing.assert_allclose(
        evaluate_with_models(models, pi), evaluate_policy(mdp, pi), atol=1e-10
    )


def test_greedy_policy_respects_availability() -> None:
    q = np.array([[1.0, 5.0], [2.0, 1.0]])
    mask = np.array([[True, False], [True, True]])
    np.testing.assert_array_equal(greedy_policy(q, mask), [[1.0, 0.0], [1.0, 0.0]])


def test_stranded_state_is_rejected() -> None:
    mdp = chain_mdp(3)
    option = Option(np.array([True, False, False]), np.ones((3, 1)), np.ones(3))
    with pytest.raises(ValueError, match="expected an available option"):
        smdp_value_iteration(exact_option_models(mdp, [option]))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"transitions": np.ones((2, 1, 3)) / 3}, "shape"),
        ({"transitions": np.ones((2, 1, 2))}, "summing to 1"),
        ({"gamma": 1.0}, "gamma"),
        ({"rewards": np.zeros(2)}, "rewards"),
        ({"terminal": np.zeros(3, bool)}, "terminal"),
    ],
)
def test_bad_mdp_input(kwargs: dict, message: str) -> None:
    args = {
        "transitions": np.full((2, 1, 2), 0.5),
        "rewards": np.zeros((2, 1)),
        "gamma": 0.9,
        "terminal": None,
    }
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        TabularMDP(**args)


def test_bad_option_input() -> None:
    with pytest.raises(ValueError, match="probability vectors"):
        Option(np.ones(2, bool), np.array([[0.5, 0.6], [1.0, 0.0]]), np.ones(2))
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        Option(np.ones(2, bool), np.eye(2), np.array([0.5, 1.5]))
    with pytest.raises(ValueError, match="callable or a per-state array"):
        Option(True, np.eye(2), np.ones(2))  # type: ignore[arg-type]
