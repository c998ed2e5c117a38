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

ROOT = Path(__file__).resolve().parents[3]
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


def _obs_batch(env: Any, n: int) -> dict[str, np.ndarray]:
    obs = [env.observation_space.sample() for _ in range(n)]
    return {k: np.stack([o[k] for o in obs]) for k in ("obs", "automata")}


@pytest.mark.parametrize("kind", ["shared", "separate", "flat"])
def test_multihead_policy_is_the_network_inside_sb3(kind: str) -> None:
    torch.set_num_threads(1)
    example = _example()
    env = example.make_env(max_episode_steps=LIMIT)
    env.observation_space.seed(0)
    model = sb3.A2C(
        example.MultiHeadPolicy, env, policy_kwargs={"network": kind}, device="cpu", seed=0
    )
    policy = model.policy
    net = policy.mlp_extractor.network
    assert net.kind == kind
    assert isinstance(policy.action_net, torch.nn.Identity)
    assert isinstance(policy.value_net, torch.nn.Identity)
    opt = {id(p) for g in policy.optimizer.param_groups for p in g["params"]}
    assert opt == {id(p) for p in policy.parameters()} == {id(p) for p in net.parameters()}
    batch = _obs_batch(env, 16)
    tensors, _ = policy.obs_to_tensor(batch)
    with torch.no_grad():
        probs = policy.get_distribution(tensors).distribution.probs
        values = policy.predict_values(tensors).squeeze(-1)
        logits, value = net(torch.as_tensor(batch["obs"]), torch.as_tensor(batch["automata"]))
    assert torch.allclose(probs, torch.softmax(logits, dim=1), atol=1e-6)
    assert torch.allclose(values, value, atol=1e-6)
    if kind != "flat":  # one head per automaton state: same observation, other state
        same = {"obs": np.repeat(batch["obs"][:1], 4, 0), "automata": np.arange(4).reshape(4, 1)}
        with torch.no_grad():
            p = policy.get_distribution(policy.obs_to_tensor(same)[0]).distribution.probs
        assert len({tuple(row.tolist()) for row in p}) == 4


def test_multihead_policy_trains_with_sb3_a2c_and_the_example(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    torch.set_num_threads(1)
    example = _example()
    envs = DummyVecEnv([lambda: example.make_env(max_episode_steps=LIMIT)] * 2)
    model = sb3.A2C(example.MultiHeadPolicy, envs, device="cpu", seed=0, n_steps=8)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=256)
    after = list(model.policy.parameters())
    assert any(not torch.equal(a, b) for a, b in zip(before, after, strict=True))
    argv = ["--algo", "a2c", "--policy", "multihead", "--network", "separate", "--steps", "256"]
    assert example.main([*argv, "--num-envs", "2", "--out", str(tmp_path)]) == 0
    assert capsys.readouterr().out.startswith("a2c envs=2 seed=0: success 0.9 ")
    assert (tmp_path / "a2c_multihead_separate_envs2_seed0.csv").exists()
