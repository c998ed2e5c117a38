"""The point task: which DQN setting makes the *greedy* policy reach 0.9 (over seeds)?

``ldlf train --env examples.point.point:PointRegions ...`` with the defaults chooses DQN + CRM
(``encoding scale``); its training success (ε-greedy, ε 0.05) reached 0.9 at 100-119k steps
while greedy evaluation stayed at 0.35-0.50 after 150k.  This script runs the default and
variants of :class:`~ldlf.rl.agents.config.DQNConfig` through ``examples/your_env/measure.py``'s
``run`` (greedy evaluation every ``--eval-every`` steps, 20 episodes; a run stops at 0.9)::

    nice -n 10 python examples/your_env/point_variants.py --variants default gamma0.99 \
        --seeds 0 1 2 --steps 100000

Writes ``examples/your_env/results/point_variants.csv`` (rewritten after every run).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import measure  # examples/your_env/measure.py, beside this script: one run to greedy 0.9
import torch

from ldlf.rl.agents.config import DQNConfig

#: variant -> DQNConfig fields besides the automatic choice's
VARIANTS: dict[str, dict[str, Any]] = {
    "default": {},
    "gamma0.95": {"gamma": 0.95},
    "gamma0.99": {"gamma": 0.99},
    "target10k": {"target_update": 10_000},
    "lr3e-4": {"learning_rate": 3e-4},
    "explore50k": {"exploration_steps": 50_000},
    "eps0.01": {"epsilon_end": 0.01},
    "normalize": {"normalize_obs": True},
}


def main() -> None:
    """Run every variant over the seeds; print and write one row per run."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--variants", nargs="+", default=["default"], choices=list(VARIANTS))
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    p.add_argument("--steps", type=int, default=100_000)
    p.add_argument("--eval-every", type=int, default=10_000)
    p.add_argument(
        "--out", type=Path, default=measure.RESULTS / "point_variants.csv", help="CSV file"
    )
    a = p.parse_args()
    torch.set_num_threads(1)
    settings = measure.TASKS["point"][0]
    rows = []
    for variant in a.variants:
        for seed in a.seeds:
            agent = DQNConfig(encoding="scale", **VARIANTS[variant])
            row = {
                "variant": variant,
                **measure.run(
                    "point", seed, a.steps, eval_every=a.eval_every, agent=agent, settings=settings
                ),
            }
            print(
                f"{variant:<11} seed {seed} greedy 0.9 at {row['greedy_steps_to_0.9'] or '-':>7} "
                f"(final {row['final_greedy_success']}, length {row['final_greedy_length']}); "
                f"training 0.9 at {row['training_steps_to_0.9'] or '-':>7} ({row['cpu_s']} cpu-s)",
                flush=True,
            )
            rows.append(row)
            measure.write_rows(rows, a.out)


if __name__ == "__main__":
    main()
