"""Tabular Q-learning over the product: updates by hand, counterfactual updates, learning."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from ldlf.errors import ConfigError
from ldlf.rl.agents.offpolicy import steps_to_threshold
from ldlf.rl.agents.qlearning import QConfig, RoundedIndex, TabularQ
from ldlf.rl.envs import OFFICE_ATOMS, OfficeVectorEnv, SapientinoVectorEnv, order_formula
from ldlf.rl.labelers import IndexLabeler
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

RIGHT = 1


def office(task: str = "coffee", n: int = 1) -> VectorTemporalGoalWrapper:
    return VectorTemporalGoalWrapper(
        OfficeVectorEnv(n, max_episode_steps=1000),
        f"examples/office/{task}.ltlf",
        IndexLabeler("object_index", OFFICE_ATOMS),
    )


def sapientino(map_name: str, n: int) -> VectorTemporalGoalWrapper:
    base = SapientinoVectorEnv(n, f"examples/maps/{map_name}.txt", max_episode_steps=400)
    return VectorTemporalGoalWrapper(
        base,
        [(order_formula(base.colors), 1.0)],
        IndexLabeler("beep_color_index", base.map_colors),
    )


def test_update_by_hand() -> None:
    agent = TabularQ(office(), QConfig(learning_rate=0.5, gamma=0.9, q_init=0.0))
    agent.q[7, 1] = [0.0, 0.4, 0.2, 0.0]  # max 0.4 at the successor
    agent.q[3, 0, 2] = 1.0
    s, q, a = np.array([3]), np.array([0]), np.array([2])
    agent.update(s, q, a, np.array([0.1]), np.array([7]), np.array([1]), np.array([False]))
    # 1 + 0.5 * (0.1 + 0.9 * 0.4 - 1) = 0.73
    assert agent.q[3, 0, 2] == pytest.approx(0.73)
    agent.update(s, q, a, np.array([1.0]), np.array([7]), np.array([1]), np.array([True]))
    assert agent.q[3, 0, 2] == pytest.approx(0.73 + 0.5 * (1.0 - 0.73))  # no bootstrap


def test_duplicate_entries_move_by_their_mean_error() -> None:
    agent = TabularQ(office(), QConfig(learning_rate=0.5, q_init=0.0))
    two = np.array([5, 5])
    agent.update(
        two,
        np.array([0, 0]),
        np.array([1, 1]),
        np.array([1.0, 0.0]),
        two,
        np.array([0, 0]),
        np.array([True, True]),
    )
    assert agent.q[5, 0, 1] == pytest.approx(0.25)
    assert agent.num_updates == 2


@pytest.mark.parametrize("counterfactual", [False, True])
def test_one_step_updates_the_actual_or_every_acting_state(counterfactual: bool) -> None:
    cfg = QConfig(
        learning_rate=0.5, gamma=0.9, epsilon=0.0, q_init=0.0, counterfactual=counterfactual
    )
    agent = TabularQ(office("coffee"), cfg, seed=0)
    ix = agent.index
    s0 = int(ix(np.array([[2.0, 1.0]]))[0])  # the start cell
    s1 = int(ix(np.array([[3.0, 1.0]]))[0])
    agent.q[s0, :, RIGHT] = 1.0  # greedy: right, to (3, 1), an unlabelled cell
    agent.q[s1, :, 0] = 0.5
    acting = agent.product.acting
    q_now = int(agent._state[0][1][0])
    agent.step()
    # unlabelled cell: every acting state stays put, reward 0, not terminated
    expected = 1.0 + 0.5 * (0.0 + 0.9 * 0.5 - 1.0)
    for k in acting:
        updated = agent.q[s0, k, RIGHT]
        if counterfactual or k == q_now:
            assert updated == pytest.approx(expected)
        else:
            assert updated == 1.0
    assert agent.num_updates == (len(acting) if counterfactual else 1)


def test_counterfactual_update_reaches_a_state_the_agent_is_not_in() -> None:
    """Entering the office with the coffee pays 1: with CRM the 'holding coffee' state learns
    it on the first visit, while the agent itself is in the initial state."""
    cfg = QConfig(learning_rate=1.0, gamma=0.9, epsilon=0.0, q_init=0.0)
    agent = TabularQ(office("coffee"), cfg, seed=0)
    t = agent.product.tables[0]
    coffee_state = int(t.next[t.starts[0], OFFICE_ATOMS.index("coffee")])
    office_col = OFFICE_ATOMS.index("office")
    assert t.rewards[coffee_state, office_col] == 1.0 and t.terminated[coffee_state, office_col]
    # the move from (4, 5) down into the office (4, 4), replayed in the coffee state
    ix = agent.index
    s = int(ix(np.array([[4.0, 5.0]]))[0])
    agent.update(
        np.array([s]),
        np.array([coffee_state]),
        np.array([2]),
        np.array([float(t.rewards[coffee_state, office_col])]),
        np.array([int(ix(np.array([[4.0, 4.0]]))[0])]),
        np.array([int(t.next[coffee_state, office_col])]),
        np.array([True]),
    )
    assert agent.q[s, coffee_state, 2] == 1.0


def test_rounded_index_rejects_continuous_observations() -> None:
    ix = RoundedIndex([0, 0], [3, 3])
    with pytest.raises(ConfigError, match="expected observations on an integer grid"):
        ix(np.array([[0.5, 1.0]]))
    with pytest.raises(ConfigError, match="within the bounds"):
        ix(np.array([[4.0, 1.0]]))


def test_bad_config() -> None:
    with pytest.raises(ConfigError, match="expected epsilon in"):
        QConfig(epsilon=1.5)


def test_seeded_runs_repeat() -> None:
    runs = []
    for _ in range(2):
        agent = TabularQ(sapientino("two_colors", 4), QConfig(), seed=3)
        agent.learn(3000)
        runs.append((agent.q.copy(), [e.step for e in agent.episodes]))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    assert runs[0][1] == runs[1][1]


def q_steps_to(agent: TabularQ, level: float, budget: int) -> int | None:
    """Train until the moving training success over 100 episodes reaches ``level`` (the
    step it did, None if not within ``budget``)."""

    def hit(a: TabularQ) -> int | None:
        return steps_to_threshold(a.episodes, np.array([e.success for e in a.episodes]), level)

    agent.learn(budget, lambda a, _: hit(a) is None, log_every=2_000)
    return hit(agent)


def three_colours_steps_to_0_9(seed: int, budget: int) -> int | None:
    """Q + counterfactual experience, three colours, 16 envs (see :func:`q_steps_to`)."""
    return q_steps_to(TabularQ(sapientino("three_colors", 16), QConfig(), seed=seed), 0.9, budget)


def coffee_steps_to_0_8(seed: int, budget: int) -> int | None:
    """Q + counterfactual experience, office coffee, 4 envs, to 0.8 (ε-greedy episodes: a
    random step onto a decoration still ends some of them)."""
    return q_steps_to(TabularQ(office("coffee", 4), QConfig(), seed=seed), 0.8, budget)


#: about twice the median of seeds 0-4 (benchmarks/results/slow_tests.json)
THREE_COLOURS_BUDGET, COFFEE_BUDGET = 150_000, 30_000


@pytest.mark.slow
def test_counterfactual_q_learns_three_colours(seed_sweep: Callable[..., object]) -> None:
    seed_sweep(
        lambda seed: three_colours_steps_to_0_9(seed, THREE_COLOURS_BUDGET),
        seeds=5,
        need=4,
        budget=THREE_COLOURS_BUDGET,
        what="Q + counterfactual experience, three colours",
    )


@pytest.mark.slow
def test_counterfactual_q_learns_the_office_coffee_task(seed_sweep: Callable[..., object]) -> None:
    seed_sweep(
        lambda seed: coffee_steps_to_0_8(seed, COFFEE_BUDGET),
        seeds=5,
        need=4,
        budget=COFFEE_BUDGET,
        what="Q + counterfactual experience, office coffee",
    )


def test_docstring_examples() -> None:
    import doctest

    import ldlf.rl.agents.offpolicy as offpolicy
    import ldlf.rl.agents.qlearning as qlearning

    for module in (offpolicy, qlearning):
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert result.attempted > 0 and result.failed == 0


def test_several_tasks_learn_together_and_record_their_task() -> None:
    tasks = [
        VectorTemporalGoalWrapper(
            OfficeVectorEnv(4, max_episode_steps=60),
            f"examples/office/{task}.ltlf",
            IndexLabeler("object_index", OFFICE_ATOMS),
        )
        for task in ("coffee", "mail")
    ]
    agent = TabularQ(tasks, QConfig(), seed=0)
    agent.learn(1500)
    assert {e.task for e in agent.episodes} == {0, 1}
    assert agent.network.state_dict()["q"].shape == agent.q.shape
