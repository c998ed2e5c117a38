"""VectorTemporalGoalWrapper over SapientinoVectorEnv equals a SyncVectorEnv of single
TemporalGoalWrappers step for step (observations, rewards, termination, truncation, info
arrays, autoresets of both kinds); validation; partial resets."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import SyncVectorEnv
from hypothesis import given, settings
from hypothesis import strategies as st

from ldlf.rl import IndexLabeler, LabelError, TemporalGoalWrapper, VectorTemporalGoalWrapper
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler, SapientinoVectorEnv, order_formula
from ldlf.rl.envs.maps import parse_map

DENSE = parse_map("r = red\ng = green\n---\nrgr\ng>g\nrgr\n", filename="<dense>")
RG = order_formula(["red", "green"])
GOAL_SETS = [
    [(RG, 1.0)],
    [(RG, 1.0), ("G !red", -0.5)],
    [("F green", 2.0), ("G(red -> X F green)", 1.0), ("<true*; red; green>tt", 0.5)],
]


def pair(n: int, goals: list, limit: int | None, **kw: object):  # type: ignore[no-untyped-def]
    def single() -> gym.Env:
        base: gym.Env = SapientinoCase(DENSE)
        if limit is not None:
            base = gym.wrappers.TimeLimit(base, max_episode_steps=limit)
        return TemporalGoalWrapper(base, goals, SapientinoLabeler(), **kw)

    sync = SyncVectorEnv([single] * n)
    batch = SapientinoVectorEnv(n, DENSE, max_episode_steps=limit)
    vec = VectorTemporalGoalWrapper(
        batch, goals, IndexLabeler("beep_color_index", batch.map_colors), **kw
    )
    return sync, vec


def assert_same(a: tuple, b: tuple) -> None:
    (oa, *ra), (ob, *rb) = a, b
    np.testing.assert_array_equal(oa["automata"], ob["automata"])
    np.testing.assert_array_equal(oa["obs"], ob["obs"])
    for x, y in zip(ra[:-1], rb[:-1], strict=True):
        np.testing.assert_array_equal(x, y)
    ia, ib = ra[-1], rb[-1]
    for k in ("automata", "goal_rewards", "satisfied", "base_reward"):
        np.testing.assert_array_equal(ia[k], ib[k], err_msg=k)


@settings(max_examples=25)
@given(
    st.sampled_from(GOAL_SETS),
    st.sampled_from([None, 7]),
    st.sampled_from(["accepting", "enter"]),
    st.sampled_from(["sink_or_accept", "trap", "sink", "never"]),
    st.lists(st.lists(st.integers(0, 4), min_size=3, max_size=3), min_size=1, max_size=40),
)
def test_batched_equals_sync_of_single_wrappers(
    goals, limit, reward_on, terminate_on, actions
) -> None:  # type: ignore[no-untyped-def]
    sync, vec = pair(3, goals, limit, reward_on=reward_on, terminate_on=terminate_on)
    assert vec.single_observation_space == sync.single_observation_space
    ra, rb = sync.reset(seed=0), vec.reset(seed=0)
    np.testing.assert_array_equal(ra[0]["automata"], rb[0]["automata"])
    np.testing.assert_array_equal(ra[1]["satisfied"], rb[1]["satisfied"])
    for a in actions:
        assert_same(sync.step(np.array(a)), vec.step(np.array(a)))


def test_a_long_random_run_with_both_autoresets() -> None:
    sync, vec = pair(8, GOAL_SETS[1], 9)
    sync.reset(seed=0)
    vec.reset(seed=0)
    rng = np.random.default_rng(0)
    ended = truncated = 0
    for _ in range(300):
        a = rng.integers(5, size=8)
        sa, sb = sync.step(a), vec.step(a)
        assert_same(sa, sb)
        ended += int(sb[2].sum())
        truncated += int(sb[3].sum())
    assert ended > 20 and truncated > 20  # both kinds of episode end happened


def test_the_joint_table_grows() -> None:
    goals = [
        (RG, 1.0),
        ("G(red -> X F green)", 1.0),
        ("F green", 1.0),
        ("!F(green & X green)", -1.0),
        ("<true*; red; green>tt", 0.5),
    ]
    sync, vec = pair(8, goals, 30, reward_on="enter", terminate_on="never")
    sync.reset(seed=0)
    vec.reset(seed=0)
    rng = np.random.default_rng(1)
    for _ in range(200):
        a = rng.integers(5, size=8)
        assert_same(sync.step(a), vec.step(a))
    assert vec.product.num_explored > 8  # beyond the first allocation


def test_partial_reset_and_views() -> None:
    batch = SapientinoVectorEnv(3, DENSE)
    vec = VectorTemporalGoalWrapper(
        batch, [(RG, 1.0), ("F green", 1.0)], IndexLabeler("beep_color_index", batch.map_colors)
    )
    vec.reset(seed=0)
    vec.step(np.array([4, 3, 4]))  # envs 0 and 2 beep on the (empty) start cell
    vec.step(np.array([2, 2, 3]))  # envs 0 and 1 move east onto green
    vec.step(np.array([4, 4, 3]))  # and beep there: "F green" holds
    before = vec.automaton_states
    obs, info = vec.reset(options={"reset_mask": np.array([False, True, False])})
    after = vec.automaton_states
    assert before[1].tolist() == [2, 1] and after[1].tolist() == [0, 0]
    np.testing.assert_array_equal(after[[0, 2]], before[[0, 2]])
    assert info["_automata"].all() and obs["automata"].shape == (3, 2)
    assert vec.goal_names == ("goal0", "goal1") and vec.goal_rewards == (1.0, 1.0)
    assert [d.num_states for d in vec.dfas] == vec.nvec.tolist() == [4, 2]


def test_validation() -> None:
    batch = SapientinoVectorEnv(2, DENSE)
    lab = IndexLabeler("beep_color_index", batch.map_colors)
    with pytest.raises(
        ValueError,
        match=r"expected reward_on in \('accepting', 'enter'\), "
        r"actually: 'x'",
    ):
        VectorTemporalGoalWrapper(batch, [(RG, 1.0)], lab, reward_on="x")
    with pytest.raises(ValueError, match="expected terminate_on in"):
        VectorTemporalGoalWrapper(batch, [(RG, 1.0)], lab, terminate_on="x")
    with pytest.raises(TypeError, match="expected a batched labeler"):
        VectorTemporalGoalWrapper(batch, [(RG, 1.0)], SapientinoLabeler())
    with pytest.raises(ValueError, match="expected at least one goal"):
        VectorTemporalGoalWrapper(batch, [], lab)
    same_step = SyncVectorEnv([SapientinoCase], autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
    with pytest.raises(ValueError, match="expected a vector env with autoreset_mode NEXT_STEP"):
        VectorTemporalGoalWrapper(same_step, [(RG, 1.0)], lab)


class _Matrix:
    """A matrix labeler over red, green and an atom no goal mentions."""

    atoms = ("red", "green", "lava")

    def __init__(self, bad: bool = False) -> None:
        self.bad = bad

    def __call__(self, obs, info):  # type: ignore[no-untyped-def]
        idx = info["beep_color_index"]
        out = np.zeros((len(idx), 3), dtype=bool)
        out[idx == 0, 0] = True
        out[idx == 1, 1] = True
        out[:, 2] = True
        return out.astype(int) if self.bad else out


def test_matrix_labelers_strict_and_bad_output() -> None:
    batch = SapientinoVectorEnv(2, DENSE)
    vec = VectorTemporalGoalWrapper(batch, [(RG, 1.0)], _Matrix())
    obs, _ = vec.reset(seed=0)
    assert obs["automata"].tolist() == [[0], [0]]
    for a in ([2, 3], [0, 3], [2, 3]):  # env 0: east, turn to face south, forward: red
        obs, *_ = vec.step(np.array(a))
    obs, *_ = vec.step(np.array([4, 4]))  # env 0 beeps on red, env 1 on the start cell
    assert obs["automata"].tolist() == [[1], [0]]
    with pytest.raises(
        LabelError,
        match=r"expected labels among the goals' atoms, "
        r"actually: 'lava' \(strict_labels=True\)",
    ):
        VectorTemporalGoalWrapper(batch, [(RG, 1.0)], _Matrix(), strict_labels=True).reset()
    with pytest.raises(
        LabelError,
        match=r"expected the labeler to return a bool array of "
        r"shape \(2, 3\), actually: int64",
    ):
        VectorTemporalGoalWrapper(batch, [(RG, 1.0)], _Matrix(bad=True)).reset()


class _Names:
    """A matrix labeler over ``info["beep_color"]`` as SyncVectorEnv batches it (an object
    array of colour names or None)."""

    atoms = ("red", "green")

    def __call__(self, obs, info):  # type: ignore[no-untyped-def]
        names = info.get("beep_color", np.full(len(obs), None))
        return np.array([[n == a for a in self.atoms] for n in names], dtype=bool)


def test_over_a_sync_vector_env_of_raw_envs() -> None:
    goals = GOAL_SETS[1]
    sync, _ = pair(4, goals, 6)
    raw = SyncVectorEnv([lambda: gym.wrappers.TimeLimit(SapientinoCase(DENSE), 6)] * 4)
    vec = VectorTemporalGoalWrapper(raw, goals, _Names())
    sync.reset(seed=0)
    vec.reset(seed=0)
    rng = np.random.default_rng(2)
    ended = 0
    for _ in range(120):
        a = rng.integers(5, size=4)
        sa, sb = sync.step(a), vec.step(a)
        assert_same(sa, sb)
        ended += int(sb[2].sum())
    assert ended > 5
