"""SB3 DQN with and without :class:`~ldlf.rl.integrations.sb3.CounterfactualReplayBuffer`.

Two tasks, one script, the same settings for both arms:

* ``three_colors`` -- Sapientino, ``examples/maps/three_colors.txt``, the map's colour-order
  goal, episodes of at most 400 steps (as ``examples/sb3/train_sb3.py`` builds it);
* ``point`` -- ``examples/point/point.py`` (five discrete moves, continuous ``(x, y)``
  observation) with ``examples/point/abc.ltlf``, episodes of at most 200 steps
  (``gymnasium.wrappers.TimeLimit`` inside the product wrapper).

Sapientino starts every episode on the map's start cell and its dynamics are deterministic,
so every greedy episode of a policy is the same: its evaluation runs one episode (success 0 or
1); the point task starts at a random point and runs ``--eval-episodes``.

Each run trains SB3 ``DQN("MultiInputPolicy")`` (the wrapper's ``Dict`` observation, SB3
one-hot encoding the automaton states; ``--policy multihead``: ldlf's multi-head Q-network,
:class:`~ldlf.rl.integrations.sb3.MultiHeadDQNPolicy`, shared trunk, the grid one-hot and
the point's coordinates scaled) with
SB3's stock ``DictReplayBuffer`` (``plain``) or the counterfactual buffer (``crm``,
``--ratio`` its ``counterfactual_ratio``, the acting states of episodes that start
unlabelled).  The hyper-parameters are ldlf's tuned DQN defaults
(``DQNConfig``: Adam 1e-3, γ 0.9, buffer 100k, batch 64, learning from step 1,000, a gradient
step every 8 steps, target copy every 2,000, ε 1 → 0.05 over 20k steps) mapped onto SB3's
arguments, the same for both arms.  Every ``--eval-every`` steps a callback (SB3
``EvalCallback``-like) runs ``--eval-episodes`` greedy episodes (``deterministic=True``) on a
separate evaluation environment with its own seeds; the success of an episode is every goal
satisfied at its end.  A run stops at the first evaluation at or above 0.9 (its step count
is the figure) or at ``--budget`` steps (censored: reported as "> budget").

Runs go one at a time (torch on one thread), each appended to
``benchmarks/results/sb3_counterfactual_runs.jsonl`` as it ends (a rerun skips the runs
already there, so the script can be resumed); the summary (median and IQR of the steps to
0.9 per task and arm, censored runs counted at the budget, which makes the median a lower
bound when some are censored; the ratio plain / crm of the medians; the 2x target: MET,
MISSED, or UNDECIDED when both medians are censored) goes to ``sb3_counterfactual.csv``,
``sb3_counterfactual.json`` and standard output.

Usage::

    nice -n 10 python benchmarks/sb3_counterfactual.py --seeds 0 1 2 3 4 --budget 100000
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import DQN
from stable_baselines3.common.callbacks import BaseCallback

from ldlf.rl import TemporalGoalWrapper
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
from ldlf.rl.integrations.sb3 import (
    CounterfactualReplayBuffer,
    MultiHeadDQNPolicy,
    counterfactual_kwargs,
)

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
TASKS = ("three_colors", "point")
ARMS = ("plain", "crm")
TARGET = 0.9
TARGET_RATIO = 2.0
#: evaluation episodes per task (None: ``--eval-episodes``); see the module docstring
EVAL_EPISODES = {"three_colors": 1, "point": None}


def _point_module() -> Any:
    spec = importlib.util.spec_from_file_location("point", ROOT / "examples/point/point.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def make_env(task: str) -> TemporalGoalWrapper:
    """The product env of ``task`` (see the module docstring)."""
    if task == "three_colors":
        base = SapientinoCase(ROOT / "examples/maps/three_colors.txt", max_episode_steps=400)
        return TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler())
    point = _point_module()
    limited = gym.wrappers.TimeLimit(point.PointRegions(), max_episode_steps=200)
    return TemporalGoalWrapper(limited, ROOT / "examples/point/abc.ltlf", point.labeler)


class GreedyEval(BaseCallback):
    """Greedy success on a separate env every ``every`` steps; stops the run at ``TARGET``."""

    def __init__(self, env: gym.Env[Any, Any], every: int, episodes: int, seed: int) -> None:
        super().__init__()
        self.env, self.every, self.episodes, self.seed = env, every, episodes, seed
        self.curve: list[tuple[int, float]] = []
        self.reached: int | None = None
        self._next = every

    def success_rate(self) -> float:
        """The fraction of ``episodes`` greedy episodes that satisfy every goal."""
        wins = 0
        for k in range(self.episodes):
            obs, info = self.env.reset(seed=self.seed + k)
            done = False
            while not done:
                action, _ = self.model.predict(obs, deterministic=True)
                obs, _, term, trunc, info = self.env.step(action)
                done = term or trunc
            wins += bool(np.all(info["satisfied"]))
        return wins / self.episodes

    def _on_step(self) -> bool:
        if self.num_timesteps < self._next:
            return True
        self._next += self.every
        rate = self.success_rate()
        self.curve.append((self.num_timesteps, rate))
        if rate >= TARGET:
            self.reached = self.num_timesteps
            return False
        return True


def run(task: str, arm: str, seed: int, args: argparse.Namespace) -> dict[str, Any]:
    """One training run; the steps to 0.9 greedy success (None: not within the budget)."""
    torch.set_num_threads(1)
    env = make_env(task)
    extra: dict[str, Any] = {}
    if arm == "crm":
        extra["replay_buffer_class"] = CounterfactualReplayBuffer
        extra["replay_buffer_kwargs"] = counterfactual_kwargs(
            env, counterfactual_ratio=args.ratio, start_letters=[0]
        )
    if args.policy == "multihead":
        # the grid's cells one-hot (as ldlf's DQN), the point's coordinates in [0, 1] scaled
        encoding = "onehot" if task == "three_colors" else "scale"
        extra["policy_kwargs"] = {"network": "shared", "encoding": encoding, "seed": seed}
    model = DQN(
        MultiHeadDQNPolicy if args.policy == "multihead" else "MultiInputPolicy",
        env,
        learning_rate=1e-3,
        gamma=0.9,
        buffer_size=100_000,
        batch_size=64,
        learning_starts=1_000,
        train_freq=8,
        target_update_interval=2_000,
        exploration_initial_eps=1.0,
        exploration_final_eps=0.05,
        exploration_fraction=min(1.0, 20_000 / args.budget),
        seed=seed,
        device="cpu",
        verbose=0,
        **extra,
    )
    episodes = EVAL_EPISODES[task] or args.eval_episodes
    evaluator = GreedyEval(make_env(task), args.eval_every, episodes, 1_000_003 * (seed + 1))
    start = time.process_time()
    model.learn(total_timesteps=args.budget, callback=evaluator)
    return {
        "task": task,
        "arm": arm,
        "policy": args.policy,
        "seed": seed,
        "budget": args.budget,
        "ratio": args.ratio if arm == "crm" else 0.0,
        "steps_to_target": evaluator.reached,
        "steps_run": int(model.num_timesteps),
        "final_success": evaluator.curve[-1][1] if evaluator.curve else None,
        "cpu_seconds": round(time.process_time() - start, 1),
        "curve": evaluator.curve,
    }


def summarise(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Median and IQR of the steps to 0.9 per task and arm (censored at the budget)."""
    rows = []
    for task in TASKS:
        medians = {}
        for arm in ARMS:
            mine = [r for r in runs if r["task"] == task and r["arm"] == arm]
            if not mine:
                continue
            steps = np.array([r["steps_to_target"] or r["budget"] for r in mine], dtype=float)
            reached = sum(r["steps_to_target"] is not None for r in mine)
            q1, med, q3 = np.percentile(steps, [25, 50, 75])
            medians[arm] = med
            rows.append(
                {
                    "task": task,
                    "arm": arm,
                    "seeds": len(mine),
                    "reached": reached,
                    "median_steps": float(med),
                    "iqr_low": float(q1),
                    "iqr_high": float(q3),
                    "median_is_lower_bound": bool(
                        reached < len(mine) and med >= min(r["budget"] for r in mine)
                    ),
                    "cpu_seconds": float(sum(r["cpu_seconds"] for r in mine)),
                }
            )
        if len(medians) == 2:
            ratio = medians["plain"] / medians["crm"]
            mine = {row["arm"]: row for row in rows if row["task"] == task}
            if mine["crm"]["median_is_lower_bound"]:
                # the crm median is only a lower bound: the ratio is unknown, or below 1
                verdict = "UNDECIDED" if mine["plain"]["median_is_lower_bound"] else "MISSED"
            else:  # a plain lower bound makes the ratio a lower bound too
                verdict = "MET" if ratio >= TARGET_RATIO else "MISSED"
            for row in mine.values():
                row["plain_over_crm"] = float(ratio)
                row["target_2x"] = verdict
    return rows


def table(rows: list[dict[str, Any]]) -> str:
    """The summary as a Markdown table."""
    out = [
        "| task | arm | seeds reached 0.9 | median steps (IQR) | plain / crm | 2x target |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        bound = ">" if r["median_is_lower_bound"] else ""
        out.append(
            f"| {r['task']} | {r['arm']} | {r['reached']}/{r['seeds']} | "
            f"{bound}{r['median_steps'] / 1e3:.0f}k ({r['iqr_low'] / 1e3:.0f}k-"
            f"{r['iqr_high'] / 1e3:.0f}k) | {r.get('plain_over_crm', float('nan')):.2f} | "
            f"{r.get('target_2x', '-')} |"
        )
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """Run the missing runs one at a time, then write and print the summary."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tasks", nargs="+", choices=TASKS, default=list(TASKS))
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    p.add_argument("--budget", type=int, default=100_000, help="steps per run at most")
    p.add_argument("--ratio", type=float, default=0.8, help="counterfactual_ratio of crm")
    p.add_argument(
        "--policy",
        choices=("mlp", "multihead"),
        default="mlp",
        help="mlp: SB3's MultiInputPolicy; multihead: MultiHeadDQNPolicy (shared trunk)",
    )
    p.add_argument("--eval-every", type=int, default=4_000)
    p.add_argument("--eval-episodes", type=int, default=10)
    p.add_argument(
        "--summarise-only", action="store_true", help="write the summary of the runs logged so far"
    )
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    log = args.out / "sb3_counterfactual_runs.jsonl"
    runs = [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []

    def key(r: dict[str, Any]) -> tuple[Any, ...]:
        return r["task"], r["arm"], r.get("policy", "mlp"), r["ratio"], r["seed"], r["budget"]

    done = {key(r) for r in runs}
    # seeds outermost: every task and arm gets its first seeds early
    for seed in [] if args.summarise_only else args.seeds:
        for task in args.tasks:
            for arm in ARMS:
                ratio = args.ratio if arm == "crm" else 0.0
                if (task, arm, args.policy, ratio, seed, args.budget) in done:
                    continue
                r = run(task, arm, seed, args)
                runs.append(r)
                with log.open("a") as f:
                    f.write(json.dumps(r) + "\n")
                print(
                    f"{task} {arm} seed {seed}: steps to {TARGET} "
                    f"{r['steps_to_target'] or '> ' + str(r['budget'])}, "
                    f"{r['cpu_seconds']} CPU-s",
                    flush=True,
                )
    mine = [
        r
        for r in runs
        if r.get("policy", "mlp") == args.policy
        and r["budget"] == args.budget
        and r["ratio"] in (0.0, args.ratio)
        and r["task"] in args.tasks
    ]
    rows = summarise(mine)
    fields = [k for k in rows[0] if k != "curve"] if rows else []
    fields += [k for k in ("plain_over_crm", "target_2x") if k not in fields]
    with (args.out / "sb3_counterfactual.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    summary = {"budget": args.budget, "ratio": args.ratio, "policy": args.policy, "rows": rows}
    (args.out / "sb3_counterfactual.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
