"""Stock Stable-Baselines3 trains on the product MDP; its Monitor statistics see truncations.

No learning is asserted (a few thousand steps); the slow comparison is
``examples/sb3/train_sb3.py`` with the figures in the README.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch

sb3 = pytest.importorskip("stable_baselines3", reason="stable-baselines3 not installed (sb3 extra)")
from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402
from stable_baselines3.common.env_checker import check_env as sb3_check_env  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
LIMIT = 40


def _example() -> Any:
    path = ROOT / "examples" / "sb3" / "train_sb3.py"
    spec = importlib.util.spec_from_file_location("train_sb3", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class _Truncations(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.truncated = 0
        self.ended = 0

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"], strict=True):
            self.ended += int(done)
            self.truncated += int(bool(done and info.get("TimeLimit.truncated")))
        return True


def test_sb3_a2c_trains_and_monitor_counts_truncated_episodes() -> None:
    torch.set_num_threads(1)
    example = _example()
    sb3_check_env(example.make_env(max_episode_steps=LIMIT), warn=False)
    envs = DummyVecEnv([lambda: example.make_env(max_episode_steps=LIMIT)] * 4)
    model = sb3.A2C("MultiInputPolicy", envs, seed=0, device="cpu", n_steps=8)
    seen = _Truncations()
    model.learn(total_timesteps=2048, callback=seen)
    lengths = np.concatenate([env.get_episode_lengths() for env in envs.envs])
    assert len(lengths) == seen.ended > 0
    assert lengths.max() == LIMIT  # no episode outlives the limit ...
    assert 1 <= seen.truncated <= int(np.sum(lengths == LIMIT))  # ... and cut ones count
    buffer = list(model.ep_info_buffer)  # what SB3 logs as rollout/ep_len_mean
    assert any(e["l"] == LIMIT for e in buffer)
    assert all("satisfied" in e for e in buffer)
    assert sum(lengths) <= model.num_timesteps


def test_sb3_example_runs_with_a_tiny_budget(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    example = _example()
    argv = ["--algo", "ppo", "--steps", "512", "--num-envs", "2", "--max-episode-steps", "30"]
    argv += ["--n-steps", "64"]
    assert example.main([*argv, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("ppo envs=2 seed=0: success 0.9 ")
    header = (tmp_path / "ppo_envs2_seed0.csv").read_text().splitlines()[0]
    assert header == "step,episodes,success_rate_last_100"
