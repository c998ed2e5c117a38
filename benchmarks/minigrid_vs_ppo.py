"""ldlf's default learner vs Stable-Baselines3 PPO on MiniGrid DoorKey: steps to 0.9 greedy.

Both learners get the same product environment: MiniGrid's own observation
(``--wrapper flat``: ``minigrid.wrappers:FlatObsWrapper``, the default; ``img``:
``ImgObsWrapper``), the goal ``F(has_key & F(door_open & F at_goal))``
(``examples/minigrid/doorkey.ltlf``) with the labeler ``examples/minigrid/labelers.py``, made
by ``ldlf.rl.training.environments.resolve_environment`` exactly as ``ldlf train --env ...
--env-wrapper ... --labeler ... --spec ...`` makes it.

* **ldlf**: ``ldlf train`` with its defaults (``--algo auto``), through
  ``examples/your_env/measure.py``'s ``run`` (greedy evaluation every ``--eval-every``
  steps, 20 episodes on evaluation envs of their own; the run stops at 0.9).
* **PPO**: SB3's ``PPO("MultiInputPolicy")`` on the product's ``Dict`` observation (as
  ``examples/sb3/train_sb3.py``), with rl-baselines3-zoo's ``MiniGrid-DoorKey-5x5-v0``
  hyper-parameters (``hyperparams/ppo.yml``: ``normalize: true`` i.e. ``VecNormalize`` of
  the observation (the ``obs`` key) and the reward, 8 envs, ``n_steps`` 128, ``batch_size``
  64, ``gae_lambda`` 0.95, ``gamma`` 0.99, ``n_epochs`` 10, ``ent_coef`` 0,
  ``learning_rate`` 2.5e-4, ``clip_range`` 0.2); the zoo has no 8x8 DoorKey entry, so 8x8
  uses the same.  Greedy evaluation (``deterministic=True``, the training normalisation
  frozen) every ``--eval-every`` steps, 20 episodes on an env seeded apart; stops at 0.9.

Writes ``benchmarks/results/minigrid_vs_ppo.csv`` (one row per run, rewritten after every
run) and ``minigrid_vs_ppo_ppo_evals.csv`` (PPO's evaluation curve)::

    pip install ".[minigrid,sb3]"
    nice -n 10 python benchmarks/minigrid_vs_ppo.py --envs 5x5 --seeds 0 1 2
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from ldlf.rl.training.config import Args
from ldlf.rl.training.environments import RunEnvironment, resolve_environment

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "examples" / "your_env"))
import measure  # noqa: E402  (examples/your_env/measure.py: one ldlf run to greedy 0.9)

RESULTS = ROOT / "benchmarks" / "results"
LEVEL = measure.LEVEL

#: name -> (gymnasium id, default step budget)
ENVS: dict[str, tuple[str, int]] = {
    "5x5": ("MiniGrid-DoorKey-5x5-v0", 300_000),
    "8x8": ("MiniGrid-DoorKey-8x8-v0", 1_000_000),
}
WRAPPERS = {"flat": "minigrid.wrappers:FlatObsWrapper", "img": "minigrid.wrappers:ImgObsWrapper"}

#: rl-baselines3-zoo hyperparams/ppo.yml, MiniGrid-DoorKey-5x5-v0 (normalize: true)
ZOO_PPO: dict[str, Any] = {
    "n_steps": 128,
    "batch_size": 64,
    "gae_lambda": 0.95,
    "gamma": 0.99,
    "n_epochs": 10,
    "ent_coef": 0.0,
    "learning_rate": 2.5e-4,
    "clip_range": 0.2,
}
ZOO_ENVS = 8


def settings(env_id: str, wrapper: str) -> dict[str, Any]:
    """The ``Args`` of the run besides the defaults (the ``ldlf train`` flags)."""
    return {
        "env": env_id,
        "env_wrapper": (WRAPPERS[wrapper],),
        "labeler": f"{ROOT / 'examples/minigrid/labelers.py'}:labeler",
        "spec": str(ROOT / "examples/minigrid/doorkey.ltlf"),
    }


def success(info: dict[str, Any]) -> bool:
    """An episode succeeded if every goal was satisfied at its end."""
    return bool(np.all(info.get("satisfied", False)))


class GreedyEval(BaseCallback):
    """Greedy evaluation every ``every`` steps on ``env``; stops training at ``LEVEL``."""

    def __init__(self, env: Any, norm: VecNormalize, every: int, episodes: int, seed: int):
        super().__init__()
        self.env, self.norm, self.every, self.episodes = env, norm, every, episodes
        self.seed, self.next_at = seed, every
        self.rows: list[tuple[int, float, float]] = []
        self.reached: int | None = None

    def evaluate(self) -> tuple[float, float]:
        """Success rate and mean length of ``episodes`` greedy episodes."""
        wins, lengths = 0, []
        for i in range(self.episodes):
            obs, _ = self.env.reset(seed=self.seed + i)
            done, n, info = False, 0, {}
            while not done:
                action, _ = self.model.predict(self.norm.normalize_obs(obs), deterministic=True)
                obs, _, term, trunc, info = self.env.step(action)
                done, n = term or trunc, n + 1
            wins += success(info)
            lengths.append(n)
        return wins / self.episodes, float(np.mean(lengths))

    def _on_step(self) -> bool:
        if self.num_timesteps < self.next_at:
            return True
        self.next_at += self.every
        rate, length = self.evaluate()
        self.rows.append((self.num_timesteps, rate, length))
        if rate >= LEVEL:
            self.reached = self.num_timesteps
            return False
        return True


def ppo_run(name: str, env: RunEnvironment, seed: int, budget: int, every: int) -> dict[str, Any]:
    """One PPO run (rl-zoo hyper-parameters) to greedy 0.9 or ``budget``: its row and curve."""
    make = env.single()
    vec = DummyVecEnv([lambda: Monitor(make(), info_keywords=("satisfied",))] * ZOO_ENVS)
    vec.seed(seed)
    norm = VecNormalize(vec, norm_obs_keys=["obs"], gamma=ZOO_PPO["gamma"])
    model = PPO("MultiInputPolicy", norm, seed=seed, device="cpu", verbose=0, **ZOO_PPO)
    evaluator = GreedyEval(make(), norm, every, measure.EVAL_EPISODES, 1_000_000 + seed * 1000)
    start = time.process_time()
    model.learn(total_timesteps=budget, callback=evaluator)
    last = evaluator.rows[-1] if evaluator.rows else None
    return {
        "task": name,
        "learner": "sb3 ppo (rl-zoo)",
        "seed": seed,
        "budget": budget,
        "steps": model.num_timesteps,
        "greedy_steps_to_0.9": "" if evaluator.reached is None else evaluator.reached,
        "final_greedy_success": "" if last is None else f"{last[1]:.3f}",
        "cpu_s": round(time.process_time() - start, 1),
        "curve": evaluator.rows,
    }


def write(rows: list[dict[str, Any]], path: Path) -> None:
    """Write ``rows`` (their common keys) to the CSV ``path``, replacing it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    keys = [k for k in rows[0] if all(k in r for r in rows)]
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    tmp.replace(path)


def main() -> None:
    """Run the learners over the envs and seeds; print and write one row per run."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--envs", nargs="+", default=["5x5"], choices=list(ENVS))
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    p.add_argument("--learners", nargs="+", default=["ldlf", "ppo"], choices=["ldlf", "ppo"])
    p.add_argument("--steps", type=int, default=None, help="budget of every run")
    p.add_argument("--wrapper", default="flat", choices=list(WRAPPERS))
    p.add_argument("--eval-every", type=int, default=10_000)
    p.add_argument("--out", type=Path, default=RESULTS / "minigrid_vs_ppo.csv")
    a = p.parse_args()
    torch.set_num_threads(1)
    rows: list[dict[str, Any]] = []
    curves: list[dict[str, Any]] = []
    for name in a.envs:
        env_id, default_budget = ENVS[name]
        budget = a.steps or default_budget
        run_settings = settings(env_id, a.wrapper)
        label = f"{name} {a.wrapper}"
        for seed in a.seeds:
            for learner in a.learners:
                if learner == "ldlf":
                    row = measure.run(
                        label, seed, budget, eval_every=a.eval_every, settings=run_settings
                    )
                else:
                    env = resolve_environment(Args(**run_settings))
                    row = ppo_run(label, env, seed, budget, a.eval_every)
                    curves += [
                        {"task": label, "seed": seed, "step": s, "success_rate": r, "length": n}
                        for s, r, n in row.pop("curve")
                    ]
                    write(curves, a.out.with_name(a.out.stem + "_ppo_evals.csv"))
                print(
                    f"{label:<9} seed {seed} {row['learner']:<18} greedy 0.9 at "
                    f"{row['greedy_steps_to_0.9'] or '-':>7} (final "
                    f"{row['final_greedy_success']}; {row['steps']} steps, {row['cpu_s']} cpu-s)",
                    flush=True,
                )
                rows.append(row)
                write(rows, a.out)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
