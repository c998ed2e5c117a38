"""A2C on two colours with the grid's one-hot input (``encoding auto``) against the scaled one.

``encoding="auto"`` reads Sapientino's ``GridBox`` as a grid and one-hot encodes it (as DQN
always did); before the encoders A2C and PPO read the scaled ``(x, y, cos, sin)``.  One
seeded ``ldlf train`` run per (encoding, seed) with the README's best A2C settings
(counterfactual critics, progress shaping), the step at which the moving training success
reached 0.9, and the greedy success of ``ldlf evaluate`` (20 episodes).  Results:
``benchmarks/results/a2c_encoding.json``.

Run: ``nice -n 10 python benchmarks/a2c_encoding.py --steps 300000 --seeds 0``.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from ldlf.rl.agents.offpolicy import steps_to_threshold
from ldlf.rl.training.evaluate import evaluate, load_run
from ldlf.rl.training.train import Args, train

ROOT = Path(__file__).resolve().parents[1]


def run(encoding: str, seed: int, steps: int) -> dict[str, object]:
    """One run's figures."""
    from ldlf.rl.agents.config import A2CConfig

    out = tempfile.mkdtemp(prefix=f"a2c_{encoding}_")
    args = Args(
        map=str(ROOT / "examples/maps/two_colors.txt"),
        steps=steps,
        seed=seed,
        vector="batched",
        shaping=1.0,
        shaping_kind="progress",
        out=out,
        agent=A2CConfig(counterfactual=True, encoding=encoding),
    )
    cpu = time.process_time()
    result = train(args)
    cpu = time.process_time() - cpu
    eps = result.episodes
    reached = steps_to_threshold(eps, np.array([bool(e.success) for e in eps], float), 0.9)
    loaded, agent = load_run(out)
    ev = evaluate(loaded, agent, episodes=20)
    return {
        "encoding": encoding,
        "encoder": agent.network.encoder.describe(),
        "seed": seed,
        "steps": steps,
        "train_steps_to_0.9": reached,
        "final_train_success_100": float(np.mean([bool(e.success) for e in eps[-100:]])),
        "greedy_success_20": ev.success_rate,
        "greedy_mean_length": ev.mean_length,
        "cpu_seconds": round(cpu, 1),
    }


def main() -> None:
    """Run every (encoding, seed), write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300_000)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--encodings", nargs="+", default=["auto", "scale"])
    ap.add_argument("--output", type=Path, default=ROOT / "benchmarks/results/a2c_encoding.json")
    a = ap.parse_args()
    torch.set_num_threads(1)
    rows = [run(e, s, a.steps) for s in a.seeds for e in a.encodings]
    path = a.output
    path.write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")
    for r in rows:
        print(r)


if __name__ == "__main__":
    main()
