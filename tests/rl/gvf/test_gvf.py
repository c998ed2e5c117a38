"""GVFs and Horde: the seed's identities against the exact option models, off-policy learning."""

from __future__ import annotations

import numpy as np
import pytest
from tabular_helpers import random_mdp, random_options

from ldlf.errors import ConfigError
from ldlf.rl.envs.four_rooms import FourRoomsEnv
from ldlf.rl.gvf.gvf import (
    GVF,
    gvf_values,
    option_reward_gvf,
    option_transition_gvf,
    successor_feature_gvf,
)
from ldlf.rl.gvf.horde import Horde, behaviour_stream, stationary_distribution, td_fixed_point
from ldlf.rl.options.hallway import hallway_options
from ldlf.rl.options.models import exact_option_models, markov_option_arrays
from ldlf.rl.tabular.mdp import TabularMDP, evaluate_policy


@pytest.fixture(scope="module")
def four_rooms() -> FourRoomsEnv:
    return FourRoomsEnv(goal=(9, 7), gamma=0.9)


def test_option_reward_and_transition_models_are_gvfs(four_rooms: FourRoomsEnv) -> None:
    mdp = four_rooms.mdp
    options = hallway_options(four_rooms.layout)
    models = exact_option_models(mdp, options)
    for k, option in enumerate(options):
        reward = gvf_values(mdp.transitions, option_reward_gvf(mdp, option))
        np.testing.assert_allclose(reward, models.reward[k], atol=1e-12)
        transition = gvf_values(mdp.transitions, option_transition_gvf(mdp, option))
        np.testing.assert_allclose(transition, models.transition[k], atol=1e-12)
    # the goal's reward reaches the options that can enter it: the check is not vacuous
    assert models.reward.max() > 0.1


def test_successor_features_are_gvfs_and_compose_linearly() -> None:
    rng = np.random.default_rng(3)
    mdp = random_mdp(rng, 7, 3, gamma=0.8, num_terminal=1)
    pi = rng.dirichlet(np.ones(3), size=7)
    phi = rng.normal(size=(7, 4))
    psi = gvf_values(mdp.transitions, successor_feature_gvf(mdp, pi, phi))
    # closed form: psi = (I - gamma P_pi M)^-1 P_pi phi, M the non-terminal mask
    p_pi = np.einsum("sa,sat->st", pi, mdp.transitions)
    live = mdp.continuation
    closed = np.linalg.solve(np.eye(7) - mdp.gamma * p_pi * live[None, :], p_pi @ phi)
    np.testing.assert_allclose(psi, closed, atol=1e-12)
    # Barreto et al.: the GVF of cumulant w . phi is w . psi (here: a value function)
    w = rng.normal(size=4)
    rewards = np.einsum("sat,t->sa", mdp.transitions, phi @ w)
    scalar = TabularMDP.from_transition_rewards(
        mdp.transitions,
        np.broadcast_to((phi @ w)[None, None], mdp.transitions.shape),
        mdp.gamma,
        mdp.terminal,
    )
    np.testing.assert_allclose(scalar.rewards, rewards)
    value = evaluate_policy(scalar, pi)
    np.testing.assert_allclose((psi @ w) * live, value, atol=1e-10)


def test_option_occupancy_successor_features_give_the_option_models(
    four_rooms: FourRoomsEnv,
) -> None:
    mdp = four_rooms.mdp
    options = hallway_options(four_rooms.layout)
    models = exact_option_models(mdp, options)
    pi, beta, _ = markov_option_arrays(mdp, options)
    n = mdp.num_states
    for k in range(len(options)):
        occupancy = gvf_values(
            mdp.transitions,
            successor_feature_gvf(mdp, pi[k], np.eye(n), mdp.gamma * (1.0 - beta[k])),
        )
        # P^o = gamma Psi^o diag(beta) and R^o = Psi^o r(s') (the reward is paid on arrival)
        np.testing.assert_allclose(
            mdp.gamma * occupancy * beta[k][None, :], models.transition[k], atol=1e-12
        )
        arrival_reward = mdp.transition_rewards[0, 0]
        np.testing.assert_allclose(occupancy @ arrival_reward, models.reward[k], atol=1e-12)


def test_gvf_values_handle_undiscounted_stopping_questions() -> None:
    # a three-state chain 0 -> 1 -> 2 (absorbing), plus a self-loop state 3 that never stops
    p = np.zeros((4, 1, 4))
    p[0, 0, 1] = p[1, 0, 2] = p[2, 0, 2] = p[3, 0, 3] = 1.0
    cumulant = np.zeros((4, 1, 4))
    cumulant[1, 0, 2] = 1.0
    continuation = np.array([1.0, 1.0, 0.0, 1.0])
    q = GVF(np.ones((4, 1)), cumulant, continuation, name="reach")
    assert gvf_values(p, q).tolist() == [1.0, 1.0, 0.0, 0.0]
    looping = GVF(np.ones((4, 1)), np.ones((4, 1, 4)), np.ones(4), name="loop")
    with pytest.raises(ConfigError, match="diverges"):
        gvf_values(p, looping)


def test_gvf_rejects_bad_arrays() -> None:
    with pytest.raises(ConfigError, match="cumulant of shape"):
        GVF(np.ones((2, 1)), np.ones((2, 2, 2)), np.ones(2))
    with pytest.raises(ConfigError, match="continuation"):
        GVF(np.ones((2, 1)), np.ones((2, 1, 2)), np.array([0.5, 1.5]))
    with pytest.raises(ConfigError, match="algorithm"):
        Horde([GVF(np.ones((2, 1)), np.ones((2, 1, 2)), np.zeros(2))], np.eye(2), algorithm="x")  # type: ignore[arg-type]


def _random_questions(rng: np.random.Generator, n: int, a: int, k: int) -> list[GVF]:
    return [
        GVF(
            rng.dirichlet(np.ones(a), size=n),
            rng.uniform(size=(n, a, n)),
            rng.uniform(0.5, 0.9, size=n),
            name=f"q{i}",
        )
        for i in range(k)
    ]


def _learn(horde: Horde, mdp: TabularMDP, behaviour: np.ndarray, steps: int) -> None:
    for s, a, s2, prob, fresh in behaviour_stream(mdp, behaviour, steps, seed=11):
        if fresh:
            horde.start()
        horde.update(s, a, s2, prob)


@pytest.mark.parametrize(("algorithm", "trace_decay"), [("td", 0.0), ("td", 0.8), ("gtd", 0.5)])
def test_tabular_horde_learns_every_question_off_policy(algorithm: str, trace_decay: float) -> None:
    rng = np.random.default_rng(0)
    mdp = random_mdp(rng, 6, 2, gamma=0.9, num_terminal=0)
    questions = _random_questions(rng, 6, 2, 3)
    behaviour = np.full((6, 2), 0.5)
    horde = Horde(
        questions, np.eye(6), algorithm=algorithm, step_size=0.005, trace_decay=trace_decay
    )  # type: ignore[arg-type]
    _learn(horde, mdp, behaviour, 60_000)
    learned = horde.predictions()
    for k, q in enumerate(questions):
        exact = gvf_values(mdp.transitions, q)
        on_policy = gvf_values(mdp.transitions, GVF(behaviour, q.cumulant, q.continuation))
        error = np.abs(learned[k] - exact).max()
        assert error < 0.1 * np.abs(exact).max(), (q.name, error)
        # the importance ratios matter: the behaviour's own answer is much farther away
        assert np.abs(on_policy - exact).max() > 2 * error


def test_linear_gtd_converges_to_the_off_policy_td_fixed_point() -> None:
    rng = np.random.default_rng(0)
    mdp = random_mdp(rng, 6, 2, gamma=0.9, num_terminal=0)
    questions = _random_questions(rng, 6, 2, 3)
    phi = np.abs(rng.normal(size=(6, 3)))
    behaviour = np.full((6, 2), 0.5)
    horde = Horde(questions, phi, algorithm="gtd", step_size=0.002, secondary_step_size=0.02)
    _learn(horde, mdp, behaviour, 80_000)
    weights = stationary_distribution(mdp, behaviour)
    for k, q in enumerate(questions):
        target = td_fixed_point(mdp.transitions, q, phi, weights)
        assert np.abs(horde.theta[k] - target).max() < 0.12, (q.name, horde.theta[k], target)


def test_horde_learns_hallway_option_models_from_a_random_walk() -> None:
    env = FourRoomsEnv(goal=(9, 7), gamma=0.9)
    mdp = env.mdp
    options = hallway_options(env.layout)[:2]
    models = exact_option_models(mdp, options)
    questions = [option_reward_gvf(mdp, o) for o in options]
    horde = Horde(questions, np.eye(mdp.num_states), algorithm="td", step_size=0.1)
    _learn(horde, mdp, np.full((mdp.num_states, 4), 0.25), 40_000)
    learned = horde.predictions()
    # the options are available in their room (and its other hallway): compare there
    for k, option in enumerate(options):
        where = option.initiation_vector(mdp.num_states)
        assert np.abs(learned[k][where] - models.reward[k][where]).max() < 0.08


def test_random_options_transition_model_vector_gvf() -> None:
    rng = np.random.default_rng(5)
    mdp = random_mdp(rng, 5, 2, gamma=0.7, num_terminal=1)
    option = random_options(rng, 5, 2, 1)[0]
    models = exact_option_models(mdp, [option])
    q = option_transition_gvf(mdp, option)
    assert q.num_outputs == 5 and len(q.components()) == 5
    np.testing.assert_allclose(gvf_values(mdp.transitions, q), models.transition[0], atol=1e-12)
