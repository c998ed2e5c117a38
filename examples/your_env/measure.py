"""``ldlf train`` with its defaults on maps and an env it was never tuned on, over seeds.

What a new user gets with nothing but an environment, a labeler and a spec: ``--algo auto``
(the default) on

* ``examples/maps/three_colors.txt`` (shipped),
* ``examples/maps/three_colors_walls.txt`` and ``three_colors_far.txt`` (written for this
  script, never tuned on),
* the point task, ``--env examples.point.point:PointRegions --labeler
  examples.point.point:labeler --spec examples/point/abc.ltlf``,

each with the run's defaults (128 sub-environments, 400-step episodes) and a budget, over
seeds.  The figure is **greedy evaluation**: every ``EVAL_EVERY`` steps, ``EVAL_EPISODES``
greedy episodes on evaluation environments of their own (``ldlf train --eval-every``), and
the first evaluation step whose success rate reaches 0.9; a run stops there (or at its
budget).  Beside it, the training figure it replaces: the first step at which the moving
success rate over the last 100 finished (exploring) training episodes reached 0.9.

Run (small budgets, one process at a time)::

    nice -n 10 python examples/your_env/measure.py --seeds 0 1

Writes ``examples/your_env/results/defaults.csv``.  ``--algo q`` (tabular Q + CRM) instead
of the automatic choice measures the alternative for grids (``results/q_crm.csv``)::

    nice -n 10 python examples/your_env/measure.py --algo q --tasks three_colors \
        three_colors_walls three_colors_far --out examples/your_env/results/q_crm.csv
"""

from __future__ import annotations

import argparse
import csv
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ldlf.rl.agents.offpolicy import steps_to_threshold
from ldlf.rl.training.auto import choose_learner
from ldlf.rl.training.config import ALGORITHMS, Args
from ldlf.rl.training.evaluation import EVAL_NAME, read_eval_csv
from ldlf.rl.training.train import train

ROOT = Path(__file__).resolve().parents[2]
RESULTS = Path(__file__).resolve().parent / "results"
LEVEL, WINDOW = 0.9, 100
EVAL_EVERY, EVAL_EPISODES = 10_000, 20

#: task -> (the run's settings besides the defaults, step budget)
TASKS: dict[str, tuple[dict[str, Any], int]] = {
    "three_colors": ({"map": str(ROOT / "examples/maps/three_colors.txt")}, 300_000),
    "three_colors_walls": ({"map": str(ROOT / "examples/maps/three_colors_walls.txt")}, 300_000),
    "three_colors_far": ({"map": str(ROOT / "examples/maps/three_colors_far.txt")}, 300_000),
    "point": (
        {
            "env": "examples.point.point:PointRegions",
            "labeler": "examples.point.point:labeler",
            "spec": str(ROOT / "examples/point/abc.ltlf"),
        },
        150_000,
    ),
}


def run(task: str, seed: int, budget: int | None, algo: str = "auto") -> dict[str, Any]:
    settings, default_budget = TASKS[task]
    steps = default_budget if budget is None else budget
    agent = None if algo == "auto" else ALGORITHMS[algo].config()
    out = Path(tempfile.mkdtemp(prefix="ldlf_measure_"))
    args, why = choose_learner(
        Args(
            **settings,
            steps=steps,
            seed=seed,
            agent=agent,
            out=str(out),
            eval_every=EVAL_EVERY,
            eval_episodes=EVAL_EPISODES,
            checkpoint_every=0,
        )
    )
    why = why or f"--algo {algo}"

    def greedy_reached(agent: Any, stats: Any) -> bool:
        path = out / EVAL_NAME
        rows = read_eval_csv(path) if path.is_file() else []
        return not (rows and rows[-1].success_rate >= LEVEL)

    start = time.process_time()
    try:
        res = train(args, greedy_reached)
    finally:
        shutil.rmtree(out, ignore_errors=True)
    ok = np.array([bool(e.success) for e in res.episodes], dtype=np.float64)
    trained = steps_to_threshold(res.episodes, ok, LEVEL, WINDOW)
    greedy = next((r.step for r in res.evaluations if r.success_rate >= LEVEL), None)
    last = res.evaluations[-1] if res.evaluations else None
    return {
        "task": task,
        "learner": args.learner,
        "why": why,
        "seed": seed,
        "budget": steps,
        "steps": res.steps,
        "greedy_steps_to_0.9": "" if greedy is None else greedy,
        "final_greedy_success": "" if last is None else f"{last.success_rate:.3f}",
        "training_steps_to_0.9": "" if trained is None else trained,
        "final_training_success": f"{res.success_rate(WINDOW):.3f}",
        "eval_every": EVAL_EVERY,
        "eval_episodes": EVAL_EPISODES,
        "cpu_s": round(time.process_time() - start, 1),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--tasks", nargs="+", default=list(TASKS), choices=list(TASKS))
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    p.add_argument(
        "--steps", type=int, default=None, help="budget of every run (default: each task's)"
    )
    p.add_argument("--algo", default="auto", choices=["auto", "q", "dqn"], help="the trainer")
    p.add_argument("--out", type=Path, default=RESULTS / "defaults.csv")
    a = p.parse_args()
    torch.set_num_threads(1)
    rows = []
    for task in a.tasks:
        for seed in a.seeds:
            row = run(task, seed, a.steps, a.algo)
            print(
                f"{task:<20} seed {seed}  {row['learner']:<18} greedy 0.9 at "
                f"{row['greedy_steps_to_0.9'] or '-':>7} (final {row['final_greedy_success']}); "
                f"training 0.9 at {row['training_steps_to_0.9'] or '-':>7}  "
                f"({row['steps']} steps, {row['cpu_s']} cpu-s)",
                flush=True,
            )
            rows.append(row)
    a.out.parent.mkdir(parents=True, exist_ok=True)
    with open(a.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
