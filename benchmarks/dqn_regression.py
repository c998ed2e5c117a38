"""DQN with its default input encoding on two colours: the figures that a refactoring must keep.

One seeded run per seed (default budget 20k steps, 8 envs, the defaults of ``DQNConfig``):
the moving training success every 2k steps, the mean loss, a checksum of the final weights
and the greedy success over 20 episodes on separate evaluation envs (seeds 10_000 + i).  Run
it before and after a change of the networks (``--label before`` / ``--label after``) and
compare the JSON files under ``benchmarks/results/``: equal checksums mean the same run.

Run: ``nice -n 10 python benchmarks/dqn_regression.py --label after``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch

from ldlf.rl.agents.dqn import DQN, DQNConfig
from ldlf.rl.envs import SapientinoVectorEnv, order_formula
from ldlf.rl.labelers import IndexLabeler
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

MAP = Path(__file__).resolve().parents[1] / "examples" / "maps" / "two_colors.txt"


def _env(num_envs: int) -> VectorTemporalGoalWrapper:
    base = SapientinoVectorEnv(num_envs, MAP, max_episode_steps=400)
    return VectorTemporalGoalWrapper(
        base, [(order_formula(base.colors), 1.0)], IndexLabeler("beep_color_index", base.map_colors)
    )


def greedy_success(agent: DQN, episodes: int = 20, seed: int = 10_000) -> float:
    """Greedy success on a separate batched env (episode ``i`` reset with ``seed + i``)."""
    env = _env(1)
    wins = 0
    for i in range(episodes):
        obs, _ = env.reset(seed=seed + i)
        while True:
            x = agent.observe(obs["obs"])
            q = agent.product.global_ids(0, obs["automata"])
            with torch.no_grad():
                a = agent.network(torch.from_numpy(x), torch.from_numpy(q)).argmax(1).numpy()
            obs, _, term, trunc, info = env.step(a)
            if term[0] or trunc[0]:
                wins += int(np.all(info["satisfied"][0]))
                break
    return wins / episodes


def run(seed: int, steps: int, num_envs: int) -> dict[str, object]:
    """One seeded run's figures."""
    agent = DQN(_env(num_envs), DQNConfig(), seed=seed)
    progress = agent.learn(steps, log_every=2_000)
    checksum = float(sum(p.double().abs().sum().item() for p in agent.network.parameters()))
    return {
        "seed": seed,
        "steps": steps,
        "num_envs": num_envs,
        "in_features": int(agent.network.in_features),
        "success_rate": [round(p.success_rate, 4) for p in progress],
        "loss": [round(p.loss, 6) for p in progress],
        "episodes": len(agent.episodes),
        "weights_abs_sum": checksum,
        "greedy_success_20": greedy_success(agent),
    }


def main() -> None:
    """Run the seeds, write ``benchmarks/results/dqn_regression_<label>.json``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--label", required=True)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--steps", type=int, default=20_000)
    ap.add_argument("--num-envs", type=int, default=8)
    args = ap.parse_args()
    torch.set_num_threads(1)
    out = Path(__file__).resolve().parent / "results" / f"dqn_regression_{args.label}.json"
    runs = [run(s, args.steps, args.num_envs) for s in args.seeds]
    out.write_text(json.dumps(runs, indent=1) + "\n", encoding="utf-8")
    for r in runs:
        print(r)


if __name__ == "__main__":
    main()
