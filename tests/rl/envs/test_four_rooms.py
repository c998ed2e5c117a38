"""The four-rooms environment, its exact model and the hallway options."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from ldlf.rl.envs import FOUR_ROOMS_ID
from ldlf.rl.envs.four_rooms import FOUR_ROOMS_MAP, FourRoomsEnv
from ldlf.rl.envs.grid import parse_grid
from ldlf.rl.envs.maps import MapError
from ldlf.rl.options.hallway import hallway_options
from ldlf.rl.options.models import exact_option_models

HALLWAYS = [(6, 3), (2, 6), (9, 7), (6, 10)]  # (x, y), in state order


def test_layout_has_four_rooms_and_four_hallways() -> None:
    layout = parse_grid(FOUR_ROOMS_MAP)
    assert layout.num_states == 104
    assert [layout.cells[h] for h in layout.hallways()] == HALLWAYS
    assert sorted(len(r) for r in layout.rooms()) == [20, 25, 25, 30]
    for room in layout.rooms():
        assert len(layout.room_hallways(room)) == 2


@pytest.mark.parametrize(
    ("text", "message", "line", "column"),
    [
        ("---\n#x#\n", "expected a colour letter declared in the legend", 2, 2),
        ("---\n###\n##\n", "expected every grid row to have width 3", 3, 3),
        ("g = goal\n---\ng.g\n", "expected one 'goal' cell, found 2", 3, 3),
        ("---\n###\n", "expected at least one free cell", 0, 0),
        ("#.#\n", "expected a line '---'", 2, 1),
        ("---\nS.S\n", "expected exactly one start cell", 2, 3),
    ],
)
def test_bad_maps_name_line_and_column(text: str, message: str, line: int, column: int) -> None:
    with pytest.raises(MapError, match=message) as caught:
        parse_grid(text, filename="rooms.txt")
    assert (caught.value.line, caught.value.column) == (line, column)
    assert caught.value.filename == "rooms.txt"


def test_start_and_goal_cells_are_x_y() -> None:
    layout = parse_grid("g = goal\n---\n#..\n>.g\n")
    assert layout.start == (0, 1) and layout.goal == (2, 1)
    assert layout.cells == ((1, 0), (2, 0), (0, 1), (1, 1), (2, 1))
    assert layout.is_free((0, 1)) and not layout.is_free((0, 0))


def test_map_files_load_as_paths(tmp_path: Path) -> None:
    path = tmp_path / "rooms.txt"
    path.write_text(FOUR_ROOMS_MAP)
    env = FourRoomsEnv(path, goal=(9, 7))
    assert env.layout.cells == parse_grid(FOUR_ROOMS_MAP).cells


def test_transition_model_slips_and_walls() -> None:
    env = FourRoomsEnv()
    p, layout = env.mdp.transitions, env.layout
    s = layout.state_of((2, 2))
    up, down, left, right = (layout.state_of(c) for c in [(2, 1), (2, 3), (1, 2), (3, 2)])
    assert p[s, 0, up] == pytest.approx(2 / 3)
    for other in (down, left, right):
        assert p[s, 0, other] == pytest.approx(1 / 9)
    corner = layout.state_of((1, 1))
    # Up and left both bump into walls: 2/3 + 1/9 of staying put.
    assert p[corner, 0, corner] == pytest.approx(7 / 9)
    np.testing.assert_allclose(p.sum(axis=2), 1.0)


def test_rewards_terminal_and_goal_move() -> None:
    env = FourRoomsEnv(goal=(9, 7), goal_reward=1.0, step_reward=-0.5)
    g = env.layout.state_of((9, 7))
    assert env.goal_state == g and env.mdp.terminal[g] and env.mdp.terminal.sum() == 1
    below = env.layout.state_of((9, 8))
    assert env.mdp.rewards[below, 0] == pytest.approx(2 / 3 * 1.0 + 1 / 3 * -0.5)
    env.set_goal((11, 11))
    assert env.goal_state == env.layout.state_of((11, 11)) and not env.mdp.terminal[g]
    assert env.model(0.5).gamma == 0.5 and env.model().gamma == env.mdp.gamma


def test_gymnasium_api_and_seeded_reproducibility() -> None:
    env = FourRoomsEnv(max_episode_steps=50)
    assert isinstance(env, gym.Env)
    assert env.observation_space.n == 104 and env.action_space.n == 4

    def rollout(seed: int) -> list[tuple[int, float, bool, bool]]:
        obs, info = env.reset(seed=seed)
        out = [(obs, 0.0, False, False)]
        rng = np.random.default_rng(seed)
        for _ in range(50):
            obs, reward, terminated, truncated, _ = env.step(int(rng.integers(4)))
            assert env.observation_space.contains(obs)
            out.append((obs, reward, terminated, truncated))
            if terminated or truncated:
                break
        return out

    first, again, other = rollout(1), rollout(1), rollout(2)
    assert first == again and first != other
    assert first[-1][3] and not first[-1][2]  # no goal: truncated, not terminated
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="expected an action"):
        env.step(4)


def test_reaching_the_goal_terminates_not_truncates() -> None:
    env = FourRoomsEnv(goal=(2, 1), start=(1, 1), success_probability=1.0)
    obs, _ = env.reset(seed=0)
    assert env.cell_of(obs) == (1, 1)
    obs, reward, terminated, truncated, _ = env.step(3)  # right: x + 1
    assert (env.cell_of(obs), reward, terminated, truncated) == ((2, 1), 1.0, True, False)


def test_sampled_transitions_follow_the_model() -> None:
    env = FourRoomsEnv()
    s = env.layout.state_of((8, 4))
    counts = np.zeros(env.layout.num_states)
    for i in range(3000):
        env.reset(seed=i if i == 0 else None, options={"state": s})
        counts[env.step(3)[0]] += 1
    np.testing.assert_allclose(counts / counts.sum(), env.mdp.transitions[s, 3], atol=0.03)


def test_registered_id_makes_the_env() -> None:
    env = gym.make(FOUR_ROOMS_ID, goal=(9, 7))
    obs, _ = env.reset(seed=0)
    assert 0 <= obs < 104
    env.close()


def test_hallway_options_structure() -> None:
    layout = parse_grid(FOUR_ROOMS_MAP)
    options = hallway_options(layout)
    assert len(options) == 8
    rooms = layout.rooms()
    halls = set(layout.hallways())
    for k, option in enumerate(options):
        room = rooms[k // 2]
        target = layout.room_hallways(room)[k % 2]
        init = set(np.flatnonzero(option.initiation_vector(layout.num_states)))
        assert init == set(room) | (set(layout.room_hallways(room)) - {target})
        beta = option.termination_vector(layout.num_states)
        assert all(beta[s] == 0.0 for s in room)
        assert all(beta[s] == 1.0 for s in halls)
    narrow = hallway_options(layout, include_entry_hallways=False)
    assert set(np.flatnonzero(narrow[0].initiation_vector(104))) == set(rooms[0])


def test_hallway_options_reach_their_target_hallway() -> None:
    env = FourRoomsEnv(goal=None, success_probability=1.0)
    options = hallway_options(env.layout)
    models = exact_option_models(env.model(0.99), options)
    rooms = env.layout.rooms()
    for k in range(8):
        room = rooms[k // 2]
        target = env.layout.room_hallways(room)[k % 2]
        for s in room:
            row = models.transition[k, s]
            # Deterministic moves: all (discounted) mass at the target hallway.
            assert np.flatnonzero(row > 1e-12).tolist() == [target]


def test_slippery_hallway_options_mostly_reach_target() -> None:
    env = FourRoomsEnv(goal=None)
    options = hallway_options(env.layout)
    models = exact_option_models(env.model(0.999999), options)
    for k in range(8):
        room = env.layout.rooms()[k // 2]
        target = env.layout.room_hallways(room)[k % 2]
        success = models.transition[k, list(room), target]
        assert success.mean() > 0.8


def test_import_registers_nothing_and_does_not_load_torch() -> None:
    import subprocess
    import sys

    # Only what rl.options itself adds is checked (ldlf.rl and ldlf.rl.envs, which it uses,
    # are not ours).  The ids themselves are registered on gymnasium's import by the
    # installed hook, or by ldlf.rl.envs (tests/rl/envs/test_registration.py).
    code = (
        "import sys, gymnasium as gym, ldlf.rl, ldlf.rl.envs\n"
        "torch_before = 'torch' in sys.modules\n"
        "ids_before = set(gym.registry)\n"
        "import ldlf.rl.options\n"
        "assert set(gym.registry) == ids_before\n"
        "assert torch_before or 'torch' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=str(Path(__file__).parents[3]))
