"""Tabular option-critic: gradient theorems against finite differences, updates, learning."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tabular_helpers import random_mdp

from ldlf.rl.envs.four_rooms import FourRoomsEnv
from ldlf.rl.option_critic.actor_critic import TabularActorCritic
from ldlf.rl.option_critic.exact import (
    exact_option_critic,
    intra_option_policy_gradient,
    termination_gradient,
)
from ldlf.rl.option_critic.tabular import OptionCriticConfig, TabularOptionCritic, softmax
from ldlf.rl.tabular.mdp import TabularMDP, evaluate_policy

ONE_ROOM = """\
g = goal
---
########
#S.....#
#......#
#......#
#......#
#.....g#
########
"""


def random_parameters(
    rng: np.random.Generator, num_states: int, num_options: int, num_actions: int
):
    theta = rng.normal(size=(num_states, num_options, num_actions))
    nu = rng.normal(size=(num_states, num_options))
    mu = rng.dirichlet(np.ones(num_options), size=num_states)
    return theta, nu, mu


@settings(max_examples=8)
@given(st.integers(0, 2**32 - 1), st.floats(0.3, 2.0))
def test_intra_option_policy_gradient_theorem(seed: int, temperature: float) -> None:
    rng = np.random.default_rng(seed)
    mdp = random_mdp(rng, 4, 2, gamma=0.85)
    theta, nu, mu = random_parameters(rng, 4, 2, 2)
    start = (int(rng.integers(3)), int(rng.integers(2)))
    analytic = intra_option_policy_gradient(mdp, theta, nu, mu, start, temperature)
    numeric = np.zeros_like(theta)
    h = 1e-6
    for idx in np.ndindex(theta.shape):
        up, down = theta.copy(), theta.copy()
        up[idx] += h
        down[idx] -= h
        numeric[idx] = (
            exact_option_critic(mdp, up, nu, mu, temperature).q_omega[start]
            - exact_option_critic(mdp, down, nu, mu, temperature).q_omega[start]
        ) / (2 * h)
    np.testing.assert_allclose(analytic, numeric, atol=1e-6)


@settings(max_examples=8)
@given(st.integers(0, 2**32 - 1))
def test_termination_gradient_theorem(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mdp = random_mdp(rng, 4, 2, gamma=0.85)
    theta, nu, mu = random_parameters(rng, 4, 3, 2)
    start = (int(rng.integers(3)), int(rng.integers(3)))
    analytic = termination_gradient(mdp, theta, nu, mu, start)
    numeric = np.zeros_like(nu)
    h = 1e-6
    for idx in np.ndindex(nu.shape):
        up, down = nu.copy(), nu.copy()
        up[idx] += h
        down[idx] -= h
        numeric[idx] = (
            exact_option_critic(mdp, theta, up, mu).u[start]
            - exact_option_critic(mdp, theta, down, mu).u[start]
        ) / (2 * h)
    np.testing.assert_allclose(analytic, numeric, atol=1e-6)


def test_exact_values_are_consistent() -> None:
    rng = np.random.default_rng(0)
    mdp = random_mdp(rng, 5, 3)
    theta, nu, mu = random_parameters(rng, 5, 2, 3)
    ex = exact_option_critic(mdp, theta, nu, mu)
    pi = softmax(theta)
    np.testing.assert_allclose((pi * ex.q_u).sum(axis=2), ex.q_omega, atol=1e-10)
    beta = 1 / (1 + np.exp(-nu))
    live = ~mdp.terminal
    u = (1 - beta) * ex.q_omega + beta * ex.v[:, None]
    np.testing.assert_allclose(ex.u[live], u[live], atol=1e-10)


def test_one_update_matches_hand_computation() -> None:
    config = OptionCriticConfig(
        num_options=2,
        gamma=0.9,
        critic_lr=0.5,
        policy_lr=0.25,
        termination_lr=0.25,
        temperature=1.0,
        termination_regulariser=0.05,
        deliberation_cost=0.1,
    )
    agent = TabularOptionCritic(3, 2, config, seed=0)
    agent.q_omega[1] = [1.0, 3.0]
    agent.q_u[0, 0, 1] = 2.0
    error = agent.update(0, 0, 1, 1.0, 1, False)
    target = 1 + 0.9 * (0.5 * 1.0 + 0.5 * (3.0 - 0.1))
    assert error == pytest.approx(target)
    assert agent.q_omega[0, 0] == pytest.approx(0.5 * target)
    assert agent.q_u[0, 0, 1] == pytest.approx(2.0 + 0.5 * (target - 2.0))
    advantage = agent.q_u[0, 0, 1] - agent.q_omega[0, 0]
    np.testing.assert_allclose(agent.theta[0, 0], 0.25 * advantage * np.array([-0.5, 0.5]))
    assert agent.nu[1, 0] == pytest.approx(-0.25 * 0.25 * (1.0 - 3.0 + 0.05 + 0.1))
    # Terminal transitions neither bootstrap nor touch the termination of s'.
    agent.update(2, 1, 0, 2.0, 0, True)
    assert agent.q_omega[2, 1] == pytest.approx(1.0) and agent.nu[0, 1] == 0.0


def test_deliberation_cost_pushes_towards_longer_options() -> None:
    plain = TabularOptionCritic(2, 2, OptionCriticConfig(num_options=2), seed=0)
    costly = TabularOptionCritic(
        2, 2, OptionCriticConfig(num_options=2, deliberation_cost=0.1), seed=0
    )
    for agent in (plain, costly):
        agent.update(0, 0, 0, 0.0, 1, False)
    assert plain.nu[1, 0] == 0.0 and costly.nu[1, 0] < 0.0


def test_single_option_critic_is_the_actor_critic() -> None:
    rng = np.random.default_rng(1)
    oc = TabularOptionCritic(4, 3, OptionCriticConfig(num_options=1), seed=0)
    ac = TabularActorCritic(4, 3, seed=0)
    for _ in range(200):
        s, a, s2 = int(rng.integers(4)), int(rng.integers(3)), int(rng.integers(4))
        r, done = float(rng.normal()), bool(rng.random() < 0.2)
        oc.update(s, 0, a, r, s2, done)
        ac.update(s, a, r, s2, done)
    np.testing.assert_allclose(oc.q_omega[:, 0], ac.v)
    np.testing.assert_allclose(oc.q_u[:, 0], ac.q)
    np.testing.assert_allclose(oc.theta[:, 0], ac.theta)


def random_walk_steps() -> float:
    """Exact expected episode length of the uniformly random policy from the start cell."""
    env = FourRoomsEnv(ONE_ROOM)
    mdp = env.mdp
    steps = TabularMDP(mdp.transitions, np.ones_like(mdp.rewards), 1 - 1e-9, mdp.terminal)
    values = evaluate_policy(steps, np.full((mdp.num_states, 4), 0.25))
    return float(values[env.layout.state_of(env.layout.start)])


def train(agent, episodes: int, seed: int) -> list:
    env = FourRoomsEnv(ONE_ROOM, gamma=0.99, max_episode_steps=500)
    return [agent.run_episode(env, seed=seed if i == 0 else None) for i in range(episodes)]


def test_option_critic_learns_and_is_reproducible() -> None:
    runs = [train(TabularOptionCritic(36, 4, seed=3), 150, seed=3) for _ in range(2)]
    assert [e.steps for e in runs[0]] == [e.steps for e in runs[1]]
    steps = np.array([e.steps for e in runs[0]])
    assert steps[-30:].mean() < 0.5 * random_walk_steps()
    assert all(sum(e.durations) == e.steps for e in runs[0])
    assert all(e.terminated for e in runs[0][-30:])


def test_actor_critic_learns() -> None:
    steps = np.array([e.steps for e in train(TabularActorCritic(36, 4, seed=2), 150, seed=2)])
    assert steps[-30:].mean() < 0.5 * random_walk_steps()


def test_bad_configuration() -> None:
    with pytest.raises(ValueError, match="at least one option"):
        OptionCriticConfig(num_options=0)
    with pytest.raises(ValueError, match="positive temperature"):
        OptionCriticConfig(temperature=0.0)
    with pytest.raises(ValueError, match="epsilon"):
        OptionCriticConfig(epsilon=2.0)
    with pytest.raises(ValueError, match="theta of shape"):
        exact_option_critic(
            random_mdp(np.random.default_rng(0), 3, 2),
            np.zeros((3, 2)),
            np.zeros((3, 2)),
            np.ones((3, 2)) / 2,
        )
