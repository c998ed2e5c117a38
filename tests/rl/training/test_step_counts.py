"""Training step counts are transitions: autoreset calls are not counted (README line)."""

from __future__ import annotations

import torch

from ldlf.rl.training.config import A2CConfig
from ldlf.rl.training.train import Args, train


def test_steps_are_calls_minus_autoreset_calls() -> None:
    torch.set_num_threads(1)
    # an A2C run (the rollout arithmetic below is A2C's)
    args = Args(steps=3000, num_envs=8, max_episode_steps=12, seed=0, agent=A2CConfig())
    result = train(args)
    n_steps = result.args.agent.n_steps
    calls = result.updates * result.args.num_envs * n_steps
    # every episode that ended before the last call was followed by one reset-only call
    # (an episode's record holds the step count after the call that ended it)
    before_last = sum(1 for e in result.episodes if e.step < result.steps)
    assert before_last > 0
    assert calls - result.steps == before_last
    assert sum(e.length for e in result.episodes) <= result.steps
