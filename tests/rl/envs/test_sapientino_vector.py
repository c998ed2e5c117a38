"""Vectorised SapientinoCase: gymnasium's Sync/Async wrappers and the batched NumPy env."""

from __future__ import annotations

from functools import partial
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AsyncVectorEnv, SyncVectorEnv

from ldlf.rl.envs import ENV_ID, SapientinoCase, SapientinoMap, SapientinoVectorEnv, parse_map

MAPS = Path(__file__).resolve().parents[3] / "examples" / "maps"
# many colours and walls, so that random robots hit walls and beep on colours often
DENSE = parse_map(
    "r = red\ng = green\nb = blue\n---\n>.r.g.#.b\n.#g.r.b.r\nr.b.#.g..\n..#.r.b.g\ng.r.b.#.r\n"
)


def _make(grid: str | SapientinoMap, dynamics: str, limit: int | None = None) -> gym.Env:
    env: gym.Env = SapientinoCase(MAPS / grid if isinstance(grid, str) else grid, dynamics=dynamics)
    if limit is not None:
        env = gym.wrappers.TimeLimit(env, limit)
    return env


@pytest.mark.parametrize("vector_cls", [SyncVectorEnv, AsyncVectorEnv])
def test_gymnasium_vector_envs(vector_cls: type) -> None:
    envs = vector_cls([partial(_make, "two_colors.txt", "discrete", 5)] * 2)
    try:
        obs, _ = envs.reset(seed=0)
        assert obs.shape == (2, 4) and obs.dtype == np.float32
        for t in range(7):
            obs, rewards, terminated, truncated, infos = envs.step(np.array([2, 4]))
            assert not terminated.any() and (rewards == 0).all()
            assert truncated.tolist() == [t == 4] * 2
        assert "beep_color" in infos
    finally:
        envs.close()


@pytest.mark.parametrize("dynamics", ["discrete", "continuous"])
@pytest.mark.parametrize("grid", ["five_colors.txt", DENSE], ids=["five_colors", "dense"])
def test_batched_env_matches_single_envs(dynamics: str, grid: str | SapientinoMap) -> None:
    n, limit = 8, 61
    batch = SapientinoVectorEnv(
        n,
        MAPS / grid if isinstance(grid, str) else grid,
        dynamics=dynamics,
        max_episode_steps=limit,
    )
    ref = SyncVectorEnv([partial(_make, grid, dynamics, limit)] * n)
    rng = np.random.default_rng(11)
    obs_b, info_b = batch.reset(seed=1)
    obs_r, _ = ref.reset(seed=1)
    np.testing.assert_array_equal(obs_b, obs_r)
    assert (info_b["beep_color_index"] == -1).all()
    colors = batch.map_colors
    # biased towards moving and beeping, so that robots travel, hit walls and find colours
    weights = (
        [0.15, 0.15, 0.4, 0.05, 0.25]
        if dynamics == "discrete"
        else [0.15, 0.3, 0.15, 0.1, 0.25, 0.05]
    )
    beeps, cells = 0, set()
    for _ in range(250):
        actions = rng.choice(batch.single_action_space.n, size=n, p=weights)
        step_b = batch.step(actions)
        step_r = ref.step(actions)
        for got, want in zip(step_b[:4], step_r[:4], strict=True):
            np.testing.assert_array_equal(got, want)
        want_colors = [c if isinstance(c, str) else None for c in step_r[4]["beep_color"]]
        got_colors = [colors[i] if i >= 0 else None for i in step_b[4]["beep_color_index"]]
        assert got_colors == want_colors
        beeps += sum(c is not None for c in got_colors)
        cells.update(map(tuple, np.floor(step_b[0][:, :2] + 0.5).tolist()))
    ref.close()
    assert len(cells) > 10
    if grid is DENSE:
        assert beeps > 20


def test_batched_env_emits_colour_beeps() -> None:
    batch = SapientinoVectorEnv(2, MAPS / "two_colors.txt")
    batch.reset()
    # env 0 walks onto red (2, 5) and beeps; env 1 beeps where it stands
    script = [2, 0, 2, 2, 2, 2, 4]
    for a in script[:-1]:
        batch.step(np.array([a, 3]))
    *_, info = batch.step(np.array([4, 4]))
    assert info["beep_color_index"].tolist() == [0, -1]
    assert batch.map_colors[0] == "red"


def test_batched_env_options_and_errors() -> None:
    batch = SapientinoVectorEnv(4, MAPS / "four_colors.txt", max_episode_steps=3)
    obs, _ = batch.reset(seed=5, options={"random_start": True})
    again, _ = SapientinoVectorEnv(4, MAPS / "four_colors.txt").reset(
        seed=5, options={"random_start": True}
    )
    np.testing.assert_array_equal(obs, again)
    batch.reset(options={"random_start": False})
    batch.step(np.array([2, 2, 2, 2]))
    moved, _ = batch.reset(options={"reset_mask": np.array([True, False, True, False])})
    assert moved[0, 0] == 1 and moved[1, 0] == 2  # only the masked envs went back
    with pytest.raises(ValueError, match="shape"):
        batch.step(np.array([0, 1]))
    with pytest.raises(ValueError, match="0..4"):
        batch.step(np.array([0, 1, 2, 5]))
    with pytest.raises(ValueError, match="num_envs"):
        SapientinoVectorEnv(0)


def test_make_vec_uses_the_batched_env() -> None:
    envs = gym.make_vec(ENV_ID, num_envs=3, map_file=MAPS / "one_color.txt")
    assert isinstance(envs.unwrapped, SapientinoVectorEnv)
    assert envs.unwrapped.max_episode_steps == 400
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (3, 4)
    frames = SapientinoVectorEnv(2, render_mode="rgb_array", cell_pixels=8)
    frames.reset()
    images = frames.render()
    assert len(images) == 2 and images[0].shape == (7 * 8, 10 * 8, 3)
    texts = SapientinoVectorEnv(2, render_mode="ansi")
    texts.reset()
    assert texts.render()[1].splitlines()[1] == ".>........"
