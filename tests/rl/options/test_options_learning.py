"""SMDP Q-learning, intra-option Q-learning, option-model learning and subgoal options."""

from __future__ import annotations

import numpy as np
import pytest
from tabular_helpers import random_mdp, random_options

from ldlf.rl.options.execution import env_stepper, execute_option
from ldlf.rl.options.intra_option import IntraOptionQLearning
from ldlf.rl.options.model_learning import IntraOptionModelLearner, SMDPModelLearner
from ldlf.rl.options.models import exact_option_models, option_values, smdp_value_iteration
from ldlf.rl.options.option import Option, primitive_options
from ldlf.rl.options.smdp_q import SMDPQLearning
from ldlf.rl.options.subgoal import (
    SubgoalOptionLearner,
    exact_subgoal_values,
    subgoal_policy_values,
)
from ldlf.rl.tabular.env import TabularEnv
from ldlf.rl.tabular.mdp import TabularMDP


def random_stream(mdp: TabularMDP, steps: int, seed: int):
    """Transitions of the uniformly random behaviour policy, restarting on termination."""
    env = TabularEnv(mdp)
    rng = np.random.default_rng(seed)
    s, _ = env.reset(seed=seed)
    for _ in range(steps):
        a = int(rng.integers(mdp.num_actions))
        s2, r, term, _, _ = env.step(a)
        yield s, a, r, s2, term
        s = env.reset()[0] if term else s2


def test_intra_option_update_matches_hand_computation() -> None:
    p = np.full((3, 2, 3), 1 / 3)
    mdp = TabularMDP(p, np.zeros((3, 2)), 0.9)
    pi0 = np.array([[1.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    pi1 = np.array([[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]])
    o0 = Option(np.ones(3, bool), pi0, np.array([0.0, 0.25, 1.0]))
    o1 = Option(np.ones(3, bool), pi1, np.ones(3))
    learner = IntraOptionQLearning(mdp, [o0, o1], step_size=0.5)
    learner.q[:] = [[1.0, 2.0], [3.0, 5.0], [0.0, 0.0]]
    updated = learner.update(0, 0, 1.0, 1, False)
    # U(1, o0) = 0.75 * 3 + 0.25 * max(3, 5) = 3.5; target = 1 + 0.9 * 3.5 = 4.15.
    assert updated.tolist() == [0]
    assert learner.q[0, 0] == pytest.approx(1.0 + 0.5 * (4.15 - 1.0))
    assert learner.q[0, 1] == 2.0
    # With o1 unavailable in state 1 the max runs over o0 only: U = 3, target = 3.7.
    o1_restricted = Option(np.array([True, False, True]), pi1, np.ones(3))
    learner = IntraOptionQLearning(mdp, [o0, o1_restricted], step_size=0.5)
    learner.q[:] = [[1.0, 2.0], [3.0, 5.0], [0.0, 0.0]]
    learner.update(0, 0, 1.0, 1, False)
    assert learner.q[0, 0] == pytest.approx(1.0 + 0.5 * (3.7 - 1.0))
    # Terminal transition: no bootstrap.
    learner.update(2, 1, 2.0, 0, True)
    assert learner.q[2, 1] == pytest.approx(1.0)


def test_intra_option_importance_weights_for_stochastic_options() -> None:
    mdp = TabularMDP(np.full((2, 2, 2), 0.5), np.zeros((2, 2)), 0.5)
    option = Option(np.ones(2, bool), np.full((2, 2), 0.5), np.ones(2))
    learner = IntraOptionQLearning(mdp, [option], step_size=0.5)
    assert learner.update(0, 1, 1.0, 1, True).size == 0  # not deterministic: skipped
    learner.update(0, 1, 1.0, 1, True, behaviour_probability=1.0)
    assert learner.q[0, 0] == pytest.approx(0.5 * 0.5 * 1.0)
    with pytest.raises(ValueError, match="behaviour probability"):
        learner.update(0, 1, 1.0, 1, True, behaviour_probability=0.0)


def test_intra_option_q_learning_converges_from_random_behaviour() -> None:
    rng = np.random.default_rng(7)
    mdp = random_mdp(rng, 5, 2, gamma=0.6)
    options = random_options(rng, 5, 2, 3, deterministic=True)
    models = exact_option_models(mdp, options)
    q_star = option_values(models, smdp_value_iteration(models, tolerance=1e-12).values)
    learner = IntraOptionQLearning(mdp, options, exponent=0.8)
    for transition in random_stream(mdp, 40_000, seed=1):
        learner.update(*transition)
    live = ~mdp.terminal
    assert np.abs(learner.q[live] - q_star[live]).max() < 0.05


def test_intra_option_learning_is_reproducible() -> None:
    rng = np.random.default_rng(3)
    mdp = random_mdp(rng, 4, 2)
    options = random_options(rng, 4, 2, 2, deterministic=True)
    tables = []
    for _ in range(2):
        learner = IntraOptionQLearning(mdp, options)
        for transition in random_stream(mdp, 2000, seed=11):
            learner.update(*transition)
        tables.append(learner.q.copy())
    np.testing.assert_array_equal(tables[0], tables[1])


def test_smdp_q_learning_converges_to_option_values() -> None:
    rng = np.random.default_rng(5)
    mdp = random_mdp(rng, 5, 2, gamma=0.6)
    options = primitive_options(2) + random_options(rng, 5, 2, 2)
    models = exact_option_models(mdp, options)
    q_star = option_values(models, smdp_value_iteration(models, tolerance=1e-12).values)
    agent = SMDPQLearning(5, options, gamma=0.6, step_size=None, epsilon=0.5, seed=0)
    env = TabularEnv(mdp)
    for episode in range(3000):
        summary = agent.run_episode(env, seed=episode)
        assert summary.steps >= summary.decisions >= 1
    mask = models.available & ~mdp.terminal[:, None]
    assert np.abs(agent.q - q_star)[mask].max() < 0.06
    assert agent.select(0, greedy=True) == int(np.argmax(np.where(mask[0], q_star[0], -np.inf)))


def test_smdp_update_uses_gamma_to_the_duration() -> None:
    agent = SMDPQLearning(2, primitive_options(1), gamma=0.5, step_size=1.0, seed=0)
    agent.q[1, 0] = 8.0
    agent.update(0, 0, 3.0, 3, 1, False)
    assert agent.q[0, 0] == pytest.approx(3.0 + 0.125 * 8.0)
    with pytest.raises(ValueError, match="positive duration"):
        agent.update(0, 0, 1.0, 0, 1, False)


def test_smdp_model_learner_recovers_exact_models() -> None:
    rng = np.random.default_rng(2)
    mdp = random_mdp(rng, 4, 2, gamma=0.8)
    options = random_options(rng, 4, 2, 2)
    exact = exact_option_models(mdp, options)
    learner = SMDPModelLearner(4, options, gamma=0.8, terminal=mdp.terminal)
    env = TabularEnv(mdp)
    run_rng = np.random.default_rng(0)
    env.reset(seed=0)
    for _ in range(5000):
        for s in range(3):
            for o, option in enumerate(options):
                env.reset(options={"state": s})
                learner.update(o, execute_option(option, s, env_stepper(env), run_rng, gamma=0.8))
    learned = learner.models()
    np.testing.assert_allclose(learned.reward[:, :3], exact.reward[:, :3], atol=0.08)
    np.testing.assert_allclose(learned.transition[:, :3], exact.transition[:, :3], atol=0.04)
    assert learner.counts[:, :3].min() == 5000


def test_intra_option_model_learner_recovers_exact_models() -> None:
    rng = np.random.default_rng(4)
    mdp = random_mdp(rng, 4, 2, gamma=0.7)
    options = random_options(rng, 4, 2, 2, deterministic=True)
    exact = exact_option_models(mdp, options)
    learner = IntraOptionModelLearner(mdp, options)
    for transition in random_stream(mdp, 80_000, seed=3):
        learner.update(*transition)
    learned = learner.models()
    live = ~mdp.terminal
    np.testing.assert_allclose(learned.reward[:, live], exact.reward[:, live], atol=0.05)
    np.testing.assert_allclose(learned.transition[:, live], exact.transition[:, live], atol=0.05)
    # Planning with the learned models gives nearly the exact option values.
    v_learned = smdp_value_iteration(learned).values
    v_exact = smdp_value_iteration(exact).values
    assert np.abs(v_learned - v_exact).max() < 0.1


def test_subgoal_learner_matches_exact_subgoal_values() -> None:
    rng = np.random.default_rng(6)
    mdp = random_mdp(rng, 6, 2, gamma=0.7)
    beta = np.array([[0, 0, 0, 1, 1, 1], [1, 0, 0, 0, 0, 1]], dtype=float)
    g = np.array([[0, 0, 0, 1.0, -1.0, 0], [2.0, 0, 0, 0, 0, 0]])
    domain = beta < 1
    learner = SubgoalOptionLearner(6, 2, beta, g, domain, gamma=0.7)
    for transition in random_stream(mdp, 30_000, seed=5):
        learner.update(*transition)
    for k in range(2):
        exact = exact_subgoal_values(mdp, beta[k], g[k])
        np.testing.assert_allclose(learner.q[k][domain[k]], exact[domain[k]], atol=0.05)
    options = learner.options(domain, names=["first", "second"])
    assert [o.name for o in options] == ["first", "second"]
    assert options[0].termination_vector(6).tolist() == beta[0].tolist()
    with pytest.raises(ValueError, match="equal shape"):
        SubgoalOptionLearner(6, 2, beta, g[:1], domain, gamma=0.7)


def test_subgoal_policy_values_of_greedy_policy_are_optimal() -> None:
    rng = np.random.default_rng(8)
    mdp = random_mdp(rng, 5, 3, gamma=0.8)
    beta = np.array([0.0, 0.3, 0.0, 1.0, 1.0])
    g = np.array([0.0, 0.5, 0.0, 2.0, -1.0])
    q = exact_subgoal_values(mdp, beta, g)
    greedy = np.eye(3)[q.argmax(axis=1)]
    live = ~mdp.terminal
    np.testing.assert_allclose(
        subgoal_policy_values(mdp, greedy, beta, g)[live], q.max(axis=1)[live], atol=1e-9
    )
    uniform = subgoal_policy_values(mdp, np.full((5, 3), 1 / 3), beta, g)
    assert np.all(uniform[live] <= q.max(axis=1)[live] + 1e-12)
    # Hand check: beta = 1 everywhere gives one step of reward plus discounted g.
    ones = np.ones(5)
    expected = (mdp.rewards + 0.8 * mdp.transitions @ (g * mdp.continuation)).mean(axis=1)
    np.testing.assert_allclose(
        subgoal_policy_values(mdp, np.full((5, 3), 1 / 3), ones, g), expected, atol=1e-12
    )
