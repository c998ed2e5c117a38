"""Stock Stable-Baselines3 PPO and A2C on the product MDP of SapientinoCase and its goal.

The wrapped environment is used as it is: SB3's ``MultiInputPolicy`` reads the ``Dict``
observation (the base observation and the automaton states, one-hot encoded by SB3).
``Monitor`` is the outermost wrapper, the episode limit the innermost (the environment's own
``max_episode_steps``), so SB3's episode statistics count truncated episodes too.  The
success of an episode is "every goal satisfied at its end" (``info["satisfied"]``, kept by
``Monitor``); the script reports the first step at which the success rate over the last 100
episodes (SB3's ``ep_info_buffer``) reached ``--target``.

Usage::

    pip install ".[sb3]"
    python examples/sb3/train_sb3.py --algo a2c --steps 600000 --num-envs 16 --seed 0
    python examples/sb3/train_sb3.py --algo ppo --steps 600000 --num-envs 16 --seed 0
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import A2C, PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

ROOT = Path(__file__).resolve().parents[2]

from ldlf.rl import TemporalGoalWrapper  # noqa: E402
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler  # noqa: E402

ALGOS = {"a2c": A2C, "ppo": PPO}


def make_env(map_file: str | Path | None = None, max_episode_steps: int = 400) -> Monitor[Any, Any]:
    """``Monitor(TemporalGoalWrapper(SapientinoCase))`` with the map's colour-order goal."""
    base = SapientinoCase(map_file, max_episode_steps=max_episode_steps)
    env = TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler())
    return Monitor(env, info_keywords=("satisfied",))


def episode_success(ep_info: dict[str, Any]) -> bool:
    """An episode of ``Monitor``'s buffer succeeded if every goal was satisfied at its end."""
    return bool(np.all(ep_info["satisfied"]))


class SuccessTracker(BaseCallback):
    """Rows (step, episodes, success over the last 100 episodes); first step at ``target``."""

    def __init__(self, target: float = 0.9, window: int = 100) -> None:
        super().__init__()
        self.target, self.window = target, window
        self.rows: list[tuple[int, int, float]] = []
        self.reached: int | None = None
        self.episodes = 0

    def _on_step(self) -> bool:
        self.episodes += int(np.sum(self.locals["dones"]))
        return True

    def _on_rollout_end(self) -> None:
        buffer = list(self.model.ep_info_buffer)
        if len(buffer) < self.window:
            return
        rate = float(np.mean([episode_success(e) for e in buffer[-self.window :]]))
        self.rows.append((self.num_timesteps, self.episodes, rate))
        if self.reached is None and rate >= self.target:
            self.reached = self.num_timesteps


def train(
    algo: str,
    steps: int,
    num_envs: int,
    seed: int,
    map_file: str | Path | None = None,
    max_episode_steps: int = 400,
    target: float = 0.9,
    n_steps: int | None = None,
) -> tuple[SuccessTracker, float, Any]:
    """Train stock SB3 ``algo`` (its defaults, or ``n_steps``) and track the success rate.

    Returns:
        The tracker, the CPU seconds spent, and the model.
    """
    torch.set_num_threads(1)
    envs = DummyVecEnv([lambda: make_env(map_file, max_episode_steps)] * num_envs)
    extra = {} if n_steps is None else {"n_steps": n_steps}
    if n_steps is not None and algo == "ppo":
        extra["batch_size"] = min(64, n_steps * num_envs)
    model = ALGOS[algo]("MultiInputPolicy", envs, seed=seed, device="cpu", verbose=0, **extra)
    tracker = SuccessTracker(target)
    start = time.process_time()
    model.learn(total_timesteps=steps, callback=tracker)
    return tracker, time.process_time() - start, model


def main(argv: list[str] | None = None) -> int:
    """Train, print the first step at the target success rate, write the curve as CSV."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--algo", choices=sorted(ALGOS), default="a2c")
    parser.add_argument("--steps", type=int, default=600_000)
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--map", default=None, help="map file (default: built-in two colours)")
    parser.add_argument("--max-episode-steps", type=int, default=400)
    parser.add_argument("--target", type=float, default=0.9)
    parser.add_argument(
        "--n-steps", type=int, default=None, help="rollout length per env (default: SB3's)"
    )
    parser.add_argument("--out", type=Path, default=Path("out") / "sb3")
    args = parser.parse_args(argv)
    tracker, cpu, _ = train(
        args.algo,
        args.steps,
        args.num_envs,
        args.seed,
        args.map,
        args.max_episode_steps,
        args.target,
        args.n_steps,
    )
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"{args.algo}_envs{args.num_envs}_seed{args.seed}.csv"
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["step", "episodes", "success_rate_last_100"])
        writer.writerows(tracker.rows)
    last = tracker.rows[-1][2] if tracker.rows else float("nan")
    reached = "not reached" if tracker.reached is None else f"{tracker.reached} steps"
    print(
        f"{args.algo} envs={args.num_envs} seed={args.seed}: success {args.target} "
        f"{reached}; final success {last:.2f}; {tracker.episodes} episodes; "
        f"{args.steps / cpu:.0f} steps per CPU second; curve {path}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
