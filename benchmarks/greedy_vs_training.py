"""The training-rate figure beside the greedy figure it replaces, on the default two-colour map.

Trains tabular Q + CRM, HRM and DQN + CRM with ``ldlf train``'s settings (128 envs, the
built-in two-colour map) for a small budget, with greedy evaluations every ``--eval-every``
steps (``eval.csv``), and writes for each run: steps to 0.9 of the moving training success
rate (last 100 epsilon-greedy episodes, what the tables used to report) and steps to 0.9
greedy evaluation success, the final figures of both, and the evaluations' share of the
wall time.  Steps to 0.9 greedy success over the seeds: rl.training.results (median, IQR,
rliable's IQM with a bootstrap interval).

    python benchmarks/greedy_vs_training.py --steps 100000 --seeds 0 --out runs/greedy
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import time
from pathlib import Path

import numpy as np
import torch

from ldlf.rl.agents.offpolicy import steps_to_threshold
from ldlf.rl.training.config import A2CConfig, Args, DQNConfig, HRMConfig, QConfig
from ldlf.rl.training.results import steps_to_success, summarise_groups, write_tables
from ldlf.rl.training.train import train

RESULTS = Path(__file__).resolve().parent / "results"
LEARNERS = {
    "q + crm": lambda: {"agent": QConfig(counterfactual=True)},
    "q + hrm": lambda: {"agent": HRMConfig(), "options": "automaton"},
    "dqn + crm": lambda: {"agent": DQNConfig(counterfactual=True)},
    # ldlf train's default trainer (not run unless asked: --learners a2c)
    "a2c": lambda: {"agent": A2CConfig()},
}
DEFAULT = ["q + crm", "q + hrm", "dqn + crm"]


def first(value: float | int | None) -> str:
    return "" if value is None or not np.isfinite(value) else f"{value:.0f}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=100_000)
    p.add_argument("--seeds", type=int, nargs="+", default=[0])
    p.add_argument("--eval-every", type=int, default=5_000)
    p.add_argument("--eval-episodes", type=int, default=20)
    p.add_argument("--learners", nargs="+", default=DEFAULT, choices=list(LEARNERS))
    p.add_argument("--out", default="runs/greedy_vs_training", help="the run folders")
    p.add_argument("--name", default="greedy_vs_training", help="results/NAME.{csv,json}")
    a = p.parse_args()
    torch.set_num_threads(1)
    os.nice(10)
    rows, groups = [], {}
    for learner in a.learners:
        groups[learner] = {}
        for seed in a.seeds:
            out = Path(a.out) / f"{learner.replace(' + ', '_')}_{seed}"
            args = Args(
                steps=a.steps,
                seed=seed,
                out=str(out),
                eval_every=a.eval_every,
                eval_episodes=a.eval_episodes,
                **LEARNERS[learner](),
            )
            t0 = time.perf_counter()
            res = train(args)
            eps = res.episodes
            ok = np.array([bool(e.success) for e in eps], dtype=np.float64)
            train_steps = steps_to_threshold(eps, ok, 0.9, window=args.window)
            greedy_steps = steps_to_success(res.evaluations, 0.9)
            groups[learner][str(out)] = res.evaluations
            rows.append(
                {
                    "learner": learner,
                    "seed": seed,
                    "steps": res.steps,
                    "train_steps_to_0.9": first(train_steps),
                    "greedy_steps_to_0.9": first(greedy_steps),
                    "final_train_success": f"{res.success_rate():.3f}",
                    "final_greedy_success": f"{res.final_eval.success_rate:.3f}",
                    "final_greedy_mean_length": f"{res.final_eval.mean_length:.1f}",
                    "evaluations": len(res.evaluations),
                    "wall_s": f"{time.perf_counter() - t0:.1f}",
                    "eval_wall_s": f"{res.eval_seconds:.1f}",
                }
            )
            print(json.dumps(rows[-1]), flush=True)
    RESULTS.mkdir(exist_ok=True)
    with open(RESULTS / f"{a.name}_runs.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    write_tables(summarise_groups(groups), RESULTS / a.name)
    print(f"wrote {RESULTS / a.name}.csv/.json and {a.name}_runs.csv")


if __name__ == "__main__":
    main()
