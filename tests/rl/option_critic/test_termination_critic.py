"""The termination critic: exact termination distributions, the entropy gradient, ACTC."""

from __future__ import annotations

import numpy as np
import pytest
from tabular_helpers import random_mdp

from ldlf.errors import ConfigError
from ldlf.rl.envs.four_rooms import FourRoomsEnv
from ldlf.rl.option_critic.tabular import OptionCriticConfig, sigmoid
from ldlf.rl.option_critic.termination_critic import (
    ActorTerminationCritic,
    predictability,
    termination_distribution,
    termination_entropy_gradient,
)
from ldlf.rl.options.hallway import hallway_options
from ldlf.rl.tabular.mdp import TabularMDP


def _entropy(mdp: TabularMDP, pi: np.ndarray, nu: np.ndarray, mu: np.ndarray) -> float:
    beta = np.asarray(sigmoid(nu), dtype=float)
    return -predictability(termination_distribution(mdp, pi, beta), mu)


def test_termination_distribution_matches_monte_carlo() -> None:
    rng = np.random.default_rng(1)
    mdp = random_mdp(rng, 5, 2, num_terminal=1)
    pi = rng.dirichlet(np.ones(2), size=5)
    beta = rng.uniform(0.1, 0.9, size=5)
    exact = termination_distribution(mdp, pi, beta)
    np.testing.assert_allclose(exact.sum(axis=1), 1.0)
    counts = np.zeros(5)
    for _ in range(10_000):
        s = 0
        while True:
            a = rng.choice(2, p=pi[s])
            s = rng.choice(5, p=mdp.transitions[s, a])
            if mdp.terminal[s] or rng.random() < beta[s]:
                break
        counts[s] += 1
    np.testing.assert_allclose(counts / counts.sum(), exact[0], atol=0.02)


def test_entropy_gradient_matches_finite_differences() -> None:
    env = FourRoomsEnv(goal=(9, 7), gamma=0.99)
    rng = np.random.default_rng(0)
    n = env.layout.num_states
    pi = rng.dirichlet(np.ones(4), size=n)
    nu = rng.normal(size=n)
    mu = rng.uniform(size=n)
    grad = termination_entropy_gradient(env.mdp, pi, nu, mu)
    eye = np.eye(n)
    h = 1e-6
    numeric = np.array(
        [
            (_entropy(env.mdp, pi, nu + h * e, mu) - _entropy(env.mdp, pi, nu - h * e, mu))
            / (2 * h)
            for e in eye
        ]
    )
    np.testing.assert_allclose(grad, numeric, atol=1e-8)
    assert np.abs(grad).max() > 1e-3
    assert grad[env.goal_state] == 0.0  # the goal ends every option: nothing to learn there


def test_descent_on_the_entropy_finds_the_funnel_of_a_hallway_policy() -> None:
    env = FourRoomsEnv(gamma=0.99)
    layout = env.layout
    option = hallway_options(layout)[0]  # room 0 -> hallway (6, 3)
    pi = option.policy_matrix(layout.num_states)
    mu = np.zeros(layout.num_states)
    mu[list(layout.rooms()[0])] = 1.0
    nu = np.zeros(layout.num_states)
    before = _entropy(env.mdp, pi, nu, mu)
    for _ in range(800):
        nu -= 2.0 * termination_entropy_gradient(env.mdp, pi, nu, mu)
    after = _entropy(env.mdp, pi, nu, mu)
    assert before > 3.0 and after < 0.3
    marginal = (mu / mu.sum()) @ termination_distribution(env.mdp, pi, sigmoid(nu))
    # the option funnels through (5, 3) into the hallway: termination concentrates there
    assert layout.cells[int(marginal.argmax())] == (5, 3)
    assert marginal.max() > 0.9


def test_actc_lowers_the_termination_entropy() -> None:
    env = FourRoomsEnv(goal=(9, 7), gamma=0.99, max_episode_steps=1000)
    config = OptionCriticConfig(num_options=2, termination_lr=200.0)
    agent = ActorTerminationCritic(env.mdp, config, seed=0)
    first = agent.update_terminations()
    nu_before = agent.nu.copy()
    for episode in range(30):
        agent.run_episode(env, seed=0 if episode == 0 else None)
    last = agent.update_terminations()
    assert last.mean() < first.mean() - 0.5, (first, last)
    assert not np.allclose(agent.nu, nu_before)
    assert agent.start_counts.sum() > 30  # every option start is counted


def test_bad_arguments_are_named() -> None:
    mdp = random_mdp(np.random.default_rng(0), 3, 2)
    with pytest.raises(ConfigError, match="policy of shape"):
        termination_distribution(mdp, np.ones((3, 3)) / 3, np.ones(3))
    with pytest.raises(ConfigError, match="terminations of shape"):
        termination_distribution(mdp, np.ones((3, 2)) / 2, np.full(3, 2.0))
    with pytest.raises(ConfigError, match="start distribution"):
        predictability(np.eye(3), np.zeros(3))
    # never terminates: beta 0 and no terminal state reachable
    p = np.zeros((2, 1, 2))
    p[0, 0, 1] = p[1, 0, 0] = 1.0
    loop = TabularMDP(p, np.zeros((2, 1)), 0.9)
    with pytest.raises(ConfigError, match="terminates with probability 1"):
        termination_distribution(loop, np.ones((2, 1)), np.zeros(2))
