"""``ldlf train --tensorboard DIR``: one sub-folder per run (SB3's NAME_N), SB3's scalar names,
and a clear sentence without the tensorboard package."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
import torch

from ldlf.cli import main

torch.set_num_threads(1)
pytest.importorskip("tensorboard")
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator  # noqa: E402

TINY = ["--num-envs", "2", "--max-episode-steps", "10", "--hidden", "8", "--log-every", "0"]


def _tags(folder: Path) -> set[str]:
    acc = EventAccumulator(str(folder))
    acc.Reload()
    return set(acc.Tags()["scalars"])


def test_tensorboard_writes_sb3_scalars_one_folder_per_run(tmp_path: Path) -> None:
    board = tmp_path / "tb"
    argv = ["train", *TINY, "--steps", "200", "--eval-every", "100", "--eval-episodes", "2"]
    assert main([*argv, "--algo", "a2c", "--n-steps", "8", "--tensorboard", str(board)]) == 0
    assert main([*argv, "--algo", "q", "--tensorboard", str(board)]) == 0
    assert main([*argv, "--algo", "q", "--tensorboard", str(board)]) == 0
    assert sorted(p.name for p in board.iterdir()) == ["A2C_1", "Q_1", "Q_2"]
    assert any(p.name.startswith("events.out.tfevents") for p in (board / "A2C_1").iterdir())
    a2c = _tags(board / "A2C_1")
    assert {"eval/success_rate", "eval/mean_reward", "eval/mean_ep_length"} <= a2c
    assert {"train/policy_loss", "train/value_loss", "train/entropy", "time/fps"} <= a2c
    assert {"rollout/success_rate", "rollout/ep_rew_mean", "rollout/ep_len_mean"} <= a2c
    q = _tags(board / "Q_1")
    assert "eval/success_rate" in q and "rollout/ep_len_mean" in q


def test_tensorboard_without_the_package_is_one_sentence(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "torch.utils.tensorboard", None)
    argv = ["train", *TINY, "--steps", "20", "--tensorboard", str(tmp_path / "tb")]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "--tensorboard needs the tensorboard package" in err and "Traceback" not in err
