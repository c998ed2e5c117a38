"""Neural option-critic (shared MLP trunk, three heads) on four-rooms.

One-hot state features, a 64-unit trunk, 4 options; online RMSprop updates after every
step.  The goal is in the east hallway, starts are uniform, gamma = 0.99, episodes are
cut at 1000 steps.  Prints the learning curve and saves a figure comparing it with the
tabular option-critic on the same seeds.

Usage::

    python examples/options/option_critic_torch_four_rooms.py --episodes 300 --seeds 0 1 2
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

# Single-threaded BLAS: the dense solves are small and the machine is shared.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch
from recorded import recorded_args  # noqa: E402

from ldlf.rl.envs.four_rooms import FourRoomsEnv  # noqa: E402
from ldlf.rl.option_critic.neural import TorchOptionCritic, one_hot_encoder  # noqa: E402
from ldlf.rl.option_critic.tabular import TabularOptionCritic  # noqa: E402


def train(kind: str, seed: int, episodes: int, lr: float) -> dict:
    """Trains one agent and returns its steps per episode and option durations."""
    env = FourRoomsEnv(goal=(9, 7), gamma=0.99, max_episode_steps=1000)
    n = env.layout.num_states
    if kind == "torch":
        agent = TorchOptionCritic(n, 4, 4, one_hot_encoder(n), hidden=(64,), lr=lr, seed=seed)
    else:
        agent = TabularOptionCritic(n, 4, seed=seed)
    steps, durations = [], []
    start = time.time()
    for episode in range(episodes):
        result = agent.run_episode(env, seed=seed if episode == 0 else None)
        steps.append(result.steps)
        durations.append(result.steps / len(result.durations))
        if kind == "torch" and (episode + 1) % 25 == 0:
            print(
                f"{kind} seed {seed} episode {episode + 1}: mean steps (last 25) "
                f"{np.mean(steps[-25:]):.1f}, option duration {np.mean(durations[-25:]):.2f}"
                f" ({time.time() - start:.0f}s)",
                flush=True,
            )
    return {"kind": kind, "seed": seed, "steps": steps, "durations": durations}


def main() -> None:
    """Trains the torch and tabular agents over the seeds and plots their curves."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=300)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--lr", type=float, default=1e-3)
    # not the tracked figures/ folder by default (pass --out to refresh those)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    args = parser.parse_args()
    torch.set_num_threads(1)
    args.out.mkdir(parents=True, exist_ok=True)
    runs = [
        train(kind, seed, args.episodes, args.lr)
        for seed in args.seeds
        for kind in ("torch", "tabular")
    ]
    summary = {}
    for kind in ("torch", "tabular"):
        last = [np.mean(r["steps"][-50:]) for r in runs if r["kind"] == kind]
        first = [np.mean(r["steps"][:50]) for r in runs if r["kind"] == kind]
        summary[kind] = {
            "first 50 episodes": float(np.mean(first)),
            "last 50 episodes": float(np.mean(last)),
            "last 50 per seed": [float(x) for x in last],
        }
        print(
            f"{kind}: mean steps, first 50 episodes {np.mean(first):.1f}, "
            f"last 50 {np.mean(last):.1f} (per seed {np.round(last, 1).tolist()})"
        )
    (args.out / "option_critic_torch_four_rooms.json").write_text(
        json.dumps({"args": recorded_args(args), "summary": summary, "runs": runs})
    )

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    kernel = np.ones(10) / 10
    for kind in ("torch", "tabular"):
        curves = np.array(
            [np.convolve(r["steps"], kernel, mode="valid") for r in runs if r["kind"] == kind]
        )
        x = np.arange(curves.shape[1]) + 10
        ax.plot(x, curves.mean(axis=0), label=f"{kind} option-critic ({len(curves)} seeds)")
        ax.fill_between(x, curves.min(axis=0), curves.max(axis=0), alpha=0.15)
    ax.set_yscale("log")
    ax.set_xlabel("episode")
    ax.set_ylabel("steps per episode (10-episode average)")
    ax.set_title("Four-rooms, 4 options: neural vs tabular option-critic (band: min-max)")
    ax.legend()
    fig.tight_layout()
    path = args.out / "option_critic_torch_four_rooms.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("saved", path)


if __name__ == "__main__":
    main()
