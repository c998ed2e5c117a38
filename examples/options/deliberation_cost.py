"""Deliberation cost lengthens the options learned by option-critic (Harb et al. 2018).

Tabular option-critic with 4 options on four-rooms (goal in the east hallway, uniform
starts, gamma = 0.99), trained with several switching costs ``eta``.  The cost is charged
in the critic whenever an option terminates and is added to the advantage in the
termination gradient.  Reported per ``eta``: the average option duration (primitive steps
per option run) and the steps per episode over the last episodes, mean and spread over
seeds.

Usage::

    python examples/options/deliberation_cost.py --costs 0 0.01 0.03 0.1 --seeds 0 1 2 3 4
"""

from __future__ import annotations

import argparse
import json
import os
import time
from multiprocessing import Pool
from pathlib import Path

# Single-threaded BLAS: the dense solves are small and the machine is shared.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from recorded import recorded_args  # noqa: E402

from ldlf.rl.envs.four_rooms import FourRoomsEnv  # noqa: E402
from ldlf.rl.option_critic.tabular import OptionCriticConfig, TabularOptionCritic  # noqa: E402


def run(job: tuple[float, int, int]) -> dict:
    """Trains one agent; returns per-episode mean option duration, decisions and steps."""
    cost, seed, episodes = job
    env = FourRoomsEnv(goal=(9, 7), gamma=0.99, max_episode_steps=1000)
    agent = TabularOptionCritic(
        env.layout.num_states,
        4,
        OptionCriticConfig(num_options=4, deliberation_cost=cost),
        seed=seed,
    )
    steps, durations, decisions = [], [], []
    start = time.time()
    for episode in range(episodes):
        result = agent.run_episode(env, seed=seed if episode == 0 else None)
        steps.append(result.steps)
        durations.append(result.steps / len(result.durations))
        decisions.append(len(result.durations))
    return {
        "cost": cost,
        "seed": seed,
        "steps": steps,
        "durations": durations,
        "decisions": decisions,
        "mean_beta": float(agent.terminations().mean()),
        "seconds": time.time() - start,
    }


def summarise(runs: list[dict], last: int) -> dict:
    """Mean and std over seeds of the last-episode statistics, per cost."""
    out = {}
    for cost in sorted({r["cost"] for r in runs}):
        group = [r for r in runs if r["cost"] == cost]
        # Option duration over the window: total steps / total option runs, per seed.
        dur = np.array([np.sum(r["steps"][-last:]) / np.sum(r["decisions"][-last:]) for r in group])
        steps = np.array([np.mean(r["steps"][-last:]) for r in group])
        out[str(cost)] = {
            "seeds": len(group),
            "option duration": {"mean": float(dur.mean()), "std": float(dur.std())},
            "steps per episode": {"mean": float(steps.mean()), "std": float(steps.std())},
            "mean beta": float(np.mean([r["mean_beta"] for r in group])),
        }
    return out


def plot(runs: list[dict], path: Path, smooth: int = 25) -> None:
    """Option duration and steps per episode over training, one curve per cost."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    kernel = np.ones(smooth) / smooth
    for cost in sorted({r["cost"] for r in runs}):
        group = [r for r in runs if r["cost"] == cost]
        for ax, key in zip(axes, ("durations", "steps"), strict=True):
            curves = np.array([np.convolve(r[key], kernel, mode="valid") for r in group])
            x = np.arange(curves.shape[1]) + smooth
            ax.plot(x, curves.mean(axis=0), label=f"eta = {cost:g}")
            ax.fill_between(x, *np.percentile(curves, [25, 75], axis=0), alpha=0.15)
    axes[0].set_ylabel("steps per option run")
    axes[1].set_ylabel("steps per episode")
    axes[1].set_yscale("log")
    for ax in axes:
        ax.set_xlabel("episode")
        ax.legend()
    fig.suptitle(f"Option-critic (4 options) with deliberation cost eta; {len(runs)} runs")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Runs every (cost, seed) pair in parallel, prints and saves the results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--costs", type=float, nargs="+", default=[0.0, 0.01, 0.03, 0.1])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    parser.add_argument("--episodes", type=int, default=1500)
    parser.add_argument("--last", type=int, default=300, help="episodes in the final window")
    parser.add_argument("--workers", type=int, default=2)
    # not the tracked figures/ folder by default (pass --out to refresh those)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    jobs = [(c, s, args.episodes) for s in args.seeds for c in args.costs]
    runs = []
    with Pool(args.workers) as pool:
        for result in pool.imap_unordered(run, jobs):
            runs.append(result)
            window = slice(-args.last, None)
            duration = np.sum(result["steps"][window]) / np.sum(result["decisions"][window])
            print(
                f"eta {result['cost']:<5g} seed {result['seed']:3d}: duration {duration:.2f}"
                f", steps {np.mean(result['steps'][-args.last :]):.1f} "
                f"({result['seconds']:.0f}s, {len(runs)}/{len(jobs)})",
                flush=True,
            )
    summary = summarise(runs, args.last)
    print(json.dumps(summary, indent=2))
    (args.out / "deliberation_cost.json").write_text(
        json.dumps({"args": recorded_args(args), "summary": summary}, indent=1)
    )
    path = args.out / "deliberation_cost.png"
    plot(runs, path)
    print("saved", path)


if __name__ == "__main__":
    main()
