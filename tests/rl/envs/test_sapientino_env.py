"""SapientinoCase: API conformance, both dynamics, the labeler, seeding and rendering."""

from __future__ import annotations

import importlib
from pathlib import Path

import gymnasium as gym
import numpy as np
import PIL.Image
import pytest
from gymnasium.utils.env_checker import check_env

from ldlf import rl
from ldlf.rl.envs import (
    ENV_ID,
    ContinuousDynamics,
    DiscreteDynamics,
    SapientinoCase,
    SapientinoLabeler,
    parse_map,
)
from ldlf.rl.render import write_png

MAPS = Path(__file__).resolve().parents[3] / "examples" / "maps"
# discrete actions
LEFT, RIGHT, FORWARD, NOOP, BEEP = range(5)
# continuous actions (gym-sapientino's order)
C_LEFT, C_FORWARD, C_RIGHT, C_BACKWARD, C_BEEP, C_NOOP = range(6)

# two_colors.txt: start (1, 1) heading east, red at (2, 5), green at (6, 3)
SOLVE_TWO_COLORS = (
    [FORWARD, LEFT]
    + [FORWARD] * 4
    + [BEEP, RIGHT]
    + [FORWARD] * 4
    + [RIGHT, FORWARD, FORWARD, BEEP]
)


@pytest.mark.parametrize("dynamics", ["discrete", "continuous"])
def test_check_env(dynamics: str) -> None:
    env = SapientinoCase(MAPS / "four_colors.txt", dynamics=dynamics)
    check_env(env, skip_render_check=True)


def test_registered_id_and_double_registration() -> None:
    importlib.reload(rl.envs)  # registering again must not fail
    env = gym.make(ENV_ID, map_file=MAPS / "one_color.txt")
    assert env.spec is not None and env.spec.max_episode_steps == 400
    assert isinstance(env.unwrapped, SapientinoCase)
    env.reset(seed=0)
    for t in range(400):
        _, reward, terminated, truncated, _ = env.step(NOOP)
        assert reward == 0.0 and not terminated
        assert truncated == (t == 399)
    check_env(gym.make(ENV_ID, render_mode="rgb_array").unwrapped)


def test_scripted_solution_of_the_two_colour_map() -> None:
    env = SapientinoCase(MAPS / "two_colors.txt")
    labeler = SapientinoLabeler()
    obs, info = env.reset(seed=3)
    np.testing.assert_array_equal(obs, np.array([1, 1, 1, 0], dtype=np.float32))
    labels = [labeler(obs, info)]
    for a in SOLVE_TWO_COLORS:
        obs, reward, terminated, truncated, info = env.step(a)
        assert (reward, terminated, truncated) == (0.0, False, False)
        labels.append(labeler(obs, info))
    beeps = [(i, lab) for i, lab in enumerate(labels) if lab]
    assert beeps == [(7, {"red"}), (len(SOLVE_TWO_COLORS), {"green"})]
    assert env.cell == (6, 3)
    # heading north: cos 0, sin -1 (the paper's y-down angle, θ = 270°)
    np.testing.assert_array_equal(obs, np.array([6, 3, 0, -1], dtype=np.float32))
    assert env.colors == ("red", "green")
    assert env.goal_formula == rl.envs.order_formula(["red", "green"])


def test_discrete_moves_walls_and_border() -> None:
    m = parse_map("r = red\n---\n>#r\n...\n")
    env = SapientinoCase(m)
    env.reset()
    obs, *_ = env.step(FORWARD)  # wall ahead: the robot stays
    assert env.cell == (0, 0)
    obs, *_ = env.step(RIGHT)  # θ = -90°: faces up, the border
    np.testing.assert_array_equal(obs, [0, 0, 0, -1])
    env.step(FORWARD)
    assert env.cell == (0, 0)
    env.step(LEFT)
    env.step(LEFT)  # θ = 90°: faces down
    env.step(FORWARD)
    env.step(FORWARD)  # second step would leave the grid
    assert env.cell == (0, 1)
    *_, info = env.step(BEEP)
    assert info["beep_color"] is None
    env.step(RIGHT)
    env.step(FORWARD)
    env.step(FORWARD)
    env.step(LEFT)
    env.step(LEFT)
    env.step(LEFT)  # θ = 270°: up again
    env.step(FORWARD)
    assert env.cell == (2, 0)
    *_, info = env.step(NOOP)
    assert info["beep_color"] is None
    *_, info = env.step(BEEP)
    assert info["beep_color"] == "red"
    with pytest.raises(ValueError, match="0..4"):
        env.step(5)


def test_discrete_fine_turns_and_steps() -> None:
    env = SapientinoCase(
        parse_map("r = red\n---\n>....\n....r\n"),
        dynamics=DiscreteDynamics(turn_deg=45.0, step=0.5),
    )
    env.reset()
    env.step(LEFT)  # 45°, down-right
    obs, *_ = env.step(FORWARD)
    h = 0.5 * np.sqrt(0.5)
    np.testing.assert_allclose(obs, [h, h, np.sqrt(0.5), np.sqrt(0.5)], rtol=1e-6)
    assert env.cell == (0, 0)  # cells are centred on integers: 0.35 is still cell 0
    env.step(FORWARD)
    assert env.cell == (1, 1)
    for _ in range(8):
        env.step(LEFT)
    assert env.heading_index == 1  # eight 45° turns come back exactly
    with pytest.raises(ValueError, match="multiple of 4"):
        DiscreteDynamics(turn_deg=72.0)
    with pytest.raises(ValueError, match="step > 0"):
        DiscreteDynamics(step=0.0)


def test_continuous_dynamics() -> None:
    env = SapientinoCase(parse_map("r = red\n---\n>.....#r\n........\n"), dynamics="continuous")
    obs, _ = env.reset()
    assert env.observation_space.shape == (7,) and env.action_space.n == 6
    for expected_speed in (0.1, 0.2, 0.3, 0.4, 0.4):
        obs, *_ = env.step(C_FORWARD)
        assert env.speed == expected_speed
    # 0.1 + 0.2 + 0.3 + 0.4 + 0.4 = 1.4 cells travelled east
    np.testing.assert_allclose(obs, [1.4, 0, 1, 0, 0.4, 0, 0], atol=1e-6)
    obs, *_ = env.step(C_BEEP)  # the robot keeps moving while beeping
    assert obs[6] == 1.0 and obs[0] == pytest.approx(1.8)
    for _ in range(20):
        env.step(C_NOOP)
    assert env.cell == (5, 0) and env.speed == 0.0  # stopped by the wall at column 6
    env.step(C_BACKWARD)
    assert env.speed == 0.0  # min_velocity 0: no reversing
    obs, *_ = env.step(C_LEFT)  # counter-clockwise, y up: 30°
    np.testing.assert_allclose(obs[2:4], [np.cos(np.pi / 6), np.sin(np.pi / 6)], atol=1e-6)
    env.step(C_RIGHT)
    env.step(C_RIGHT)
    env.step(C_RIGHT)
    obs, *_ = env.step(C_RIGHT)  # -90°: facing down the map
    np.testing.assert_array_equal(obs[2:4], [0, -1])
    env.step(C_FORWARD)
    assert obs[1] == 0 and env.position[1] == pytest.approx(0.1)  # y grows downwards
    with pytest.raises(ValueError, match="0..5"):
        env.step(6)
    levels, zero = ContinuousDynamics(min_velocity=-0.2).speed_levels()
    assert levels == (-0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4) and levels[zero] == 0.0


def test_colors_argument_and_labeler_filter() -> None:
    env = SapientinoCase(MAPS / "three_colors.txt", colors=["blue", "red"])
    assert env.colors == ("blue", "red")
    with pytest.raises(ValueError, match="expected one of"):
        SapientinoCase(MAPS / "three_colors.txt", colors=["red", "pink"])
    with pytest.raises(ValueError, match="distinct"):
        SapientinoCase(MAPS / "three_colors.txt", colors=["red", "red"])
    labeler = SapientinoLabeler(["red"])
    assert labeler(None, {"beep_color": "red"}) == {"red"}
    assert labeler(None, {"beep_color": "green"}) == set()
    assert labeler(None, {"beep_color": None}) == set()


def _rollout(env: SapientinoCase, seed: int, steps: int = 200) -> np.ndarray:
    obs, _ = env.reset(seed=seed, options={"random_start": True})
    env.action_space.seed(seed)
    out = [obs]
    for _ in range(steps):
        out.append(env.step(env.action_space.sample())[0])
    return np.array(out)


@pytest.mark.parametrize("dynamics", ["discrete", "continuous"])
def test_determinism_with_seeds(dynamics: str) -> None:
    a = SapientinoCase(MAPS / "five_colors.txt", dynamics=dynamics)
    b = SapientinoCase(MAPS / "five_colors.txt", dynamics=dynamics)
    np.testing.assert_array_equal(_rollout(a, 7), _rollout(b, 7))
    starts = {tuple(_rollout(a, s, 0)[0]) for s in range(10)}
    assert len(starts) > 1  # random starts do depend on the seed
    assert all(0 <= x < a.map.width and 0 <= y < a.map.height for x, y, *_ in starts)
    obs, _ = a.reset(seed=123)
    assert tuple(obs[:2]) == a.map.start  # without options: the map's start


def test_rendering() -> None:
    env = SapientinoCase(MAPS / "four_colors.txt", render_mode="rgb_array", cell_pixels=16)
    env.reset()
    img = env.render()
    assert isinstance(img, np.ndarray) and img.dtype == np.uint8
    assert img.shape == (9 * 16, 13 * 16, 3)
    # the robot (dark disc) at cell (1, 1), its heading (white) pointing east
    assert tuple(img[16 + 8, 16 + 4]) == (25, 25, 25)
    assert tuple(img[16 + 8, 16 + 11]) == (255, 255, 255)
    # the red cell at (1, 3)

    assert tuple(img[3 * 16 + 8, 16 + 8]) == env.map.rgb[0]
    env.step(FORWARD)
    assert not np.array_equal(env.render(), img)
    text = SapientinoCase(MAPS / "two_colors.txt", render_mode="ansi")
    text.reset()
    lines = text.render().splitlines()
    assert lines[1] == ".>........" and lines[5] == "..r......."
    text.step(LEFT)
    assert text.render().splitlines()[1] == ".v........"
    assert SapientinoCase().render() is None
    with pytest.raises(ValueError, match="render_mode"):
        SapientinoCase(render_mode="human")


@pytest.mark.parametrize("channels", [None, 3, 4])
def test_png_written_pixel_for_pixel(tmp_path: Path, channels: int | None) -> None:
    shape = (3, 5) if channels is None else (3, 5, channels)
    img = np.random.default_rng(0).integers(0, 256, size=shape, dtype=np.uint8)
    path = tmp_path / "img.png"
    write_png(path, img)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with PIL.Image.open(path) as back:
        pixels = np.asarray(back)
    np.testing.assert_array_equal(pixels, img)


def test_png_rejects_bad_arrays(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="expected a uint8 image, actually: float32"):
        write_png(tmp_path / "x.png", np.zeros((2, 2, 3), dtype=np.float32))
    with pytest.raises(ValueError, match=r"expected shape .*actually: \(2, 2, 2\)"):
        write_png(tmp_path / "x.png", np.zeros((2, 2, 2), dtype=np.uint8))


def test_rendering_a_huge_map_caps_the_frame() -> None:
    import tracemalloc

    from ldlf.rl.envs.drawing import MAX_FRAME_SIDE
    from ldlf.rl.envs.maps import parse_map

    rows = ["S" + "r" + "." * 998] + ["." * 999 + "#"] * 999
    big = parse_map("r = red\n---\n" + "\n".join(rows) + "\n")
    env = SapientinoCase(big, render_mode="rgb_array")  # cell_pixels 24 would be 1.7 GB
    env.reset()
    tracemalloc.start()
    try:
        img = env.render()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert isinstance(img, np.ndarray)
    assert img.shape == (4000, 4000, 3) and max(img.shape) <= MAX_FRAME_SIDE
    assert peak < 4 * img.nbytes  # the background, the frame and a little more
    assert tuple(img[2, 6]) == big.rgb[0]  # cell (1, 0) is red, 4 pixels a side
    assert tuple(img[5, 3997]) == (55, 55, 65)  # the wall at the end of row 1


def test_map_image_colours_every_cell() -> None:
    from ldlf.rl.envs.drawing import map_image
    from ldlf.rl.envs.maps import EMPTY, WALL

    m = SapientinoCase(MAPS / "five_colors.txt").map
    img = map_image(m, 6)
    for r in range(m.height):
        for c in range(m.width):
            code = int(m.cells[r, c])
            want = (
                (245, 245, 240) if code == EMPTY else (55, 55, 65) if code == WALL else m.rgb[code]
            )
            assert tuple(img[r * 6 + 3, c * 6 + 3]) == want
