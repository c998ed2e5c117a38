"""Interrupting options never lowers the value (Sutton, Precup & Singh 1999, Theorem 2)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tabular_helpers import random_mdp, random_options

from ldlf.rl.envs.four_rooms import FourRoomsEnv
from ldlf.rl.options.hallway import hallway_options
from ldlf.rl.options.interruption import evaluate_interruption, interruption_mask
from ldlf.rl.options.models import exact_option_models, option_values, smdp_value_iteration
from ldlf.rl.options.option import primitive_options
from ldlf.rl.tabular.mdp import greedy_policy, value_iteration


def uniform_policy(available: np.ndarray) -> np.ndarray:
    mu = available.astype(float)
    return mu / np.maximum(mu.sum(axis=1, keepdims=True), 1.0)


@settings(max_examples=25)
@given(st.integers(0, 2**32 - 1), st.booleans())
def test_interrupted_policy_is_never_worse(seed: int, stochastic_mu: bool) -> None:
    rng = np.random.default_rng(seed)
    mdp = random_mdp(rng, 6, 2, gamma=0.9)
    options = random_options(rng, 6, 2, 3)
    models = exact_option_models(mdp, options)
    if stochastic_mu:
        mu = rng.random((6, 3)) * models.available
        mu /= mu.sum(axis=1, keepdims=True)
    else:
        mu = greedy_policy(rng.normal(size=(6, 3)), models.available)
    result = evaluate_interruption(mdp, options, mu)
    assert np.all(result.interrupted_values >= result.values - 1e-9)
    # Interruption can only help up to the optimum of the MDP.
    assert np.all(result.interrupted_values <= value_iteration(mdp).values + 1e-8)


def test_interruption_strictly_helps_a_random_policy_over_hallway_options() -> None:
    env = FourRoomsEnv(goal=(9, 7))
    options = hallway_options(env.layout)
    mu = uniform_policy(exact_option_models(env.mdp, options).available)
    result = evaluate_interruption(env.mdp, options, mu)
    gain = result.interrupted_values - result.values
    assert gain.min() >= -1e-12
    assert gain.max() > 0.01
    assert result.interrupt.any()


def test_no_interruption_needed_for_an_optimal_policy() -> None:
    env = FourRoomsEnv(goal=(9, 9))
    options = primitive_options(4) + hallway_options(env.layout)
    models = exact_option_models(env.mdp, options)
    q = option_values(models, smdp_value_iteration(models, tolerance=1e-13).values)
    mu = greedy_policy(q, models.available)
    result = evaluate_interruption(env.mdp, options, mu)
    np.testing.assert_allclose(result.interrupted_values, result.values, atol=1e-9)
    np.testing.assert_allclose(
        result.values, value_iteration(env.mdp, tolerance=1e-13).values, atol=1e-9
    )


def test_interruption_mask_uses_strict_margin() -> None:
    q = np.array([[1.0, 0.5], [2.0, 2.0]])
    mask = interruption_mask(q, q.max(axis=1), tolerance=1e-9)
    assert mask.tolist() == [[False, False], [True, False]]


def test_bad_policy_over_options_is_rejected() -> None:
    env = FourRoomsEnv(goal=(9, 7))
    options = hallway_options(env.layout)
    with pytest.raises(ValueError, match="only available options"):
        evaluate_interruption(env.mdp, options, np.full((104, 8), 1 / 8))
    with pytest.raises(ValueError, match="shape"):
        evaluate_interruption(env.mdp, options, np.ones((104, 2)))
