"""MiniGrid as a client of ldlf train --env (examples/minigrid); skipped without minigrid."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest
import torch

pytest.importorskip("minigrid")

from minigrid.core.world_object import Key  # noqa: E402

from ldlf.cli import main  # noqa: E402
from ldlf.rl.training.environments import load_entry  # noqa: E402

ROOT = Path(__file__).resolve().parents[3]
EXAMPLE = ROOT / "examples/minigrid"
LABELER = f"{EXAMPLE / 'labelers.py'}:labeler"


@pytest.mark.parametrize("env_id", ["MiniGrid-DoorKey-5x5-v0", "MiniGrid-DoorKey-8x8-v0"])
def test_the_labeler_reads_key_door_and_goal_from_the_env(env_id: str) -> None:
    labeler = load_entry(LABELER, "--labeler")
    env = gym.make(env_id)
    obs, info = env.reset(seed=0)
    u = env.unwrapped
    assert labeler(obs, info, env) == set()
    u.carrying = Key("yellow")
    assert labeler(obs, info, env) == {"has_key"}
    door = next(c for c in u.grid.grid if c is not None and c.type == "door")
    door.is_open = True
    goal = next(
        (x, y)
        for x in range(u.grid.width)
        for y in range(u.grid.height)
        if (c := u.grid.get(x, y)) is not None and c.type == "goal"
    )
    u.agent_pos = goal
    assert labeler(obs, info, env) == {"has_key", "door_open", "at_goal"}


@pytest.mark.parametrize(
    ("env_id", "spec"),
    [("MiniGrid-DoorKey-5x5-v0", "doorkey.ltlf"), ("MiniGrid-LavaCrossingS9N1-v0", "lava.ltlf")],
)
def test_minigrid_trains_from_its_own_image_observation(
    env_id: str, spec: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    torch.set_num_threads(1)
    argv = [
        "train", "--env", env_id, "--env-wrapper", "minigrid.wrappers:ImgObsWrapper",
        "--labeler", LABELER, "--spec", str(EXAMPLE / spec), "--steps", "200",
        "--num-envs", "2", "--log-every", "0", "--out", str(tmp_path / "run"),
    ]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    out = capsys.readouterr().out
    assert out.startswith("--algo auto: dqn shared + crm (the observation Box(0, 255, (7, 7, 3)")
    assert (tmp_path / "run" / "episodes.csv").is_file()


def test_the_raw_dict_observation_asks_for_a_wrapper(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["train", "--env", "MiniGrid-DoorKey-5x5-v0", "--labeler", LABELER]
    assert main([*argv, "--spec", str(EXAMPLE / "doorkey.ltlf"), "--steps", "10"]) == 1
    err = capsys.readouterr().err
    assert "--env-wrapper minigrid.wrappers:ImgObsWrapper" in err and err.count("\n") == 1
