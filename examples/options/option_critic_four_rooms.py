"""Option-critic vs primitive actor-critic on four-rooms with a goal change (Bacon et al. 2017).

The goal starts in the east hallway; after ``--switch`` episodes it moves to a random cell
of the lower-right room (the same cell for every agent of a seed).  Starts are uniform over
the other cells, moves are slippery (2/3 intended), reward +1 at the goal, gamma = 0.99,
episodes are cut at 1000 steps.  Agents: primitive actor-critic (AC) and option-critic with
4 and 8 options, all with the same step sizes (critic 0.5, policy 0.25, termination 0.25,
epsilon 0.01 over options; our reading of the paper's tabular setup, not tuned here) and
softmax temperature ``--temperature`` (0.01 by default; 0.1 is a kinder setting for AC).

Usage::

    python examples/options/option_critic_four_rooms.py --seeds 0 1 2 3 4 5 6 7 8 9 --workers 2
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
from ldlf.rl.option_critic.actor_critic import TabularActorCritic  # noqa: E402
from ldlf.rl.option_critic.tabular import OptionCriticConfig, TabularOptionCritic  # noqa: E402

START_GOAL = (9, 7)
AGENTS = ("AC", "OC-4", "OC-8")


def make_agent(name: str, num_states: int, seed: int, deliberation_cost: float, temperature: float):
    """Builds one of the compared agents."""
    if name == "AC":
        return TabularActorCritic(num_states, 4, seed=seed, temperature=temperature)
    num_options = int(name.split("-")[1])
    config = OptionCriticConfig(
        num_options=num_options, deliberation_cost=deliberation_cost, temperature=temperature
    )
    return TabularOptionCritic(num_states, 4, config, seed=seed)


def new_goal(env: FourRoomsEnv, seed: int) -> tuple[int, int]:
    """The post-switch goal of a seed: a random cell of the lower-right room."""
    room = sorted(env.layout.rooms()[3])
    rng = np.random.default_rng(10_000 + seed)
    return env.layout.cells[room[int(rng.integers(len(room)))]]


def run(job: tuple[str, int, int, int, float, float]) -> dict:
    """Trains one agent for one seed; returns per-episode steps and option durations."""
    name, seed, episodes, switch, deliberation_cost, temperature = job
    env = FourRoomsEnv(goal=START_GOAL, gamma=0.99, max_episode_steps=1000)
    agent = make_agent(name, env.layout.num_states, seed, deliberation_cost, temperature)
    goal = new_goal(env, seed)
    steps, durations = [], []
    start = time.time()
    for episode in range(episodes):
        if episode == switch:
            env.set_goal(goal)
        result = agent.run_episode(env, seed=seed if episode == 0 else None)
        steps.append(result.steps)
        durations.append(float(np.mean(result.durations)))
    return {
        "agent": name,
        "seed": seed,
        "goal": goal,
        "steps": steps,
        "durations": durations,
        "seconds": time.time() - start,
    }


def recovery_episode(
    steps: np.ndarray, switch: int, factor: float = 1.5, window: int = 20
) -> float:
    """Episodes after the switch until the moving average is back within ``factor`` of the
    pre-switch level (mean of the 100 episodes before the switch); ``inf`` if never."""
    before = steps[switch - 100 : switch].mean()
    moving = np.convolve(steps[switch:], np.ones(window) / window, mode="valid")
    hits = np.flatnonzero(moving <= factor * before)
    return float(hits[0] + window) if hits.size else float("inf")


def summarise(runs: list[dict], switch: int) -> dict:
    """Per-agent statistics over seeds (and paired comparisons with AC)."""
    out: dict = {}
    for name in sorted({r["agent"] for r in runs}):
        steps = np.array([r["steps"] for r in runs if r["agent"] == name], dtype=float)
        windows = {
            "before switch (last 100)": steps[:, switch - 100 : switch].mean(axis=1),
            "after switch (first 100)": steps[:, switch : switch + 100].mean(axis=1),
            "after switch (first 500)": steps[:, switch : switch + 500].mean(axis=1),
            "end (last 100)": steps[:, -100:].mean(axis=1),
        }
        out[name] = {
            "seeds": int(steps.shape[0]),
            **{
                k: {"mean": float(v.mean()), "std": float(v.std()), "median": float(np.median(v))}
                for k, v in windows.items()
            },
            "truncated episodes after switch": float((steps[:, switch:] >= 1000).mean()),
        }
        recovery = np.array([recovery_episode(row, switch) for row in steps])
        out[name]["recovered (20-episode average <= 1.5x pre-switch)"] = {
            "seeds": int(np.isfinite(recovery).sum()),
            "median episodes": (
                float(np.median(recovery)) if np.isfinite(np.median(recovery)) else None
            ),
        }
    baseline = {
        r["seed"]: np.mean(r["steps"][switch : switch + 500]) for r in runs if r["agent"] == "AC"
    }
    for name in out:
        if name != "AC" and baseline:
            mine = {
                r["seed"]: np.mean(r["steps"][switch : switch + 500])
                for r in runs
                if r["agent"] == name
            }
            common = sorted(set(mine) & set(baseline))
            out[name]["seeds with fewer steps than AC (first 500 after switch)"] = (
                f"{sum(mine[s] < baseline[s] for s in common)}/{len(common)}"
            )
    return out


def save_runs(runs: list[dict], path: Path) -> None:
    """Stores the per-episode curves compactly (``.npz``)."""
    np.savez_compressed(
        path,
        agent=np.array([r["agent"] for r in runs]),
        seed=np.array([r["seed"] for r in runs]),
        goal=np.array([r["goal"] for r in runs]),
        steps=np.array([r["steps"] for r in runs], dtype=np.int32),
        durations=np.array([r["durations"] for r in runs], dtype=np.float32),
        seconds=np.array([r.get("seconds", 0.0) for r in runs]),
    )


def load_runs(path: Path) -> list[dict]:
    """Inverse of :func:`save_runs`."""
    data = np.load(path)
    return [
        {
            "agent": str(data["agent"][i]),
            "seed": int(data["seed"][i]),
            "goal": tuple(int(x) for x in data["goal"][i]),
            "steps": data["steps"][i].tolist(),
            "durations": data["durations"][i].tolist(),
            "seconds": float(data["seconds"][i]),
        }
        for i in range(len(data["agent"]))
    ]


def plot(runs: list[dict], switch: int, path: Path, smooth: int = 20, title: str = "") -> None:
    """Mean steps per episode with an inter-quartile band over seeds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.5))
    kernel = np.ones(smooth) / smooth
    for name in AGENTS:
        steps = np.array([r["steps"] for r in runs if r["agent"] == name], dtype=float)
        if steps.size == 0:
            continue
        smoothed = np.array([np.convolve(s, kernel, mode="valid") for s in steps])
        x = np.arange(smoothed.shape[1]) + smooth
        ax.plot(x, smoothed.mean(axis=0), label=f"{name} (mean of {steps.shape[0]} seeds)")
        lo, hi = np.percentile(smoothed, [25, 75], axis=0)
        ax.fill_between(x, lo, hi, alpha=0.2)
    ax.axvline(switch, color="k", ls="--", lw=0.8)
    ax.set_yscale("log")
    ax.set_xlabel("episode")
    ax.set_ylabel(f"steps per episode ({smooth}-episode average)")
    ax.set_title(f"Four-rooms, goal moved at episode {switch} (band: 25-75% of seeds) {title}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Runs all agents over the seeds in parallel and writes the summary and figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    parser.add_argument("--episodes", type=int, default=2000)
    parser.add_argument("--switch", type=int, default=1000)
    parser.add_argument("--agents", nargs="+", default=list(AGENTS), choices=AGENTS)
    parser.add_argument("--deliberation-cost", type=float, default=0.0)
    parser.add_argument(
        "--temperature",
        type=float,
        default=0.01,
        help="softmax temperature of every agent's policies",
    )
    parser.add_argument("--workers", type=int, default=2)
    # not the tracked figures/ folder by default (pass --out to refresh those)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    parser.add_argument("--tag", default="", help="suffix of the output file names")
    parser.add_argument(
        "--from-runs",
        type=Path,
        default=None,
        help="re-summarise and re-plot saved runs (.npz) instead of training",
    )
    args = parser.parse_args()
    if not 100 <= args.switch <= args.episodes - 100:
        raise SystemExit(f"expected 100 <= switch <= episodes - 100, actually: {args.switch}")
    args.out.mkdir(parents=True, exist_ok=True)
    jobs = [
        (a, s, args.episodes, args.switch, args.deliberation_cost, args.temperature)
        for s in args.seeds
        for a in args.agents
    ]
    runs: list[dict] = []
    if args.from_runs is not None:
        runs, jobs = load_runs(args.from_runs), []
    with Pool(args.workers) as pool:
        for result in pool.imap_unordered(run, jobs):
            runs.append(result)
            steps = np.array(result["steps"])
            print(
                f"{result['agent']:5s} seed {result['seed']:3d}: "
                f"steps before switch {steps[args.switch - 100 : args.switch].mean():7.1f}, "
                f"after {steps[args.switch : args.switch + 100].mean():7.1f}, "
                f"end {steps[-100:].mean():7.1f}  ({result['seconds']:.0f}s, "
                f"{len(runs)}/{len(jobs)})",
                flush=True,
            )
    summary = summarise(runs, args.switch)
    print(json.dumps(summary, indent=2))
    stem = "option_critic_four_rooms" + (args.tag and f"_{args.tag}")
    (args.out / f"{stem}.json").write_text(
        json.dumps({"args": recorded_args(args), "summary": summary}, indent=1)
    )
    save_runs(runs, args.out / f"{stem}_runs.npz")
    path = args.out / f"{stem}.png"
    plot(runs, args.switch, path, title=f"temperature {args.temperature:g}")
    print("saved", path)


if __name__ == "__main__":
    main()
