"""Option-critic on four-rooms with a goal change, as Bacon, Harb & Precup (2017) ran it.

Their four-rooms experiment: primitive moves fail with probability 1/3 and then go
to a random empty adjacent cell; reward +1 on entering the goal, 0 otherwise; gamma 0.99;
the goal starts in the east hallway and after 1000 episodes moves to a random cell of the
lower-right room; starts uniform over the other cells; all weights start at zero; every
Boltzmann policy has temperature 0.001; curves averaged over 350 runs.  Agents: SARSA(0)
with a Boltzmann policy (no traces), primitive actor-critic (AC-PG) and option-critic with
4 and 8 options (policy over options learned by intra-option Q-learning, as theirs; its
exploration, not stated in the paper, is epsilon-greedy 0.01 on Q_Omega here).  Step sizes
(our choice, the same as the one-run learners' defaults): critic and SARSA 0.5, policies
0.25, terminations 0.25.  Episodes are cut at 1000 steps.

The tabular learners run vectorised across runs (``ldlf.rl.option_critic.batched``), one process.

Usage::

    nice -n 10 python examples/options/option_critic_goal_change.py --out examples/options/figures
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

# Single-threaded BLAS: the machine is shared.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from recorded import recorded_args  # noqa: E402

from ldlf.rl.envs.four_rooms import SLIPS, FourRoomsEnv  # noqa: E402
from ldlf.rl.option_critic.batched import (  # noqa: E402
    BatchedActorCritic,
    BatchedLearner,
    BatchedOptionCritic,
    BatchedSarsa,
    run_goal_change,
)
from ldlf.rl.option_critic.tabular import OptionCriticConfig  # noqa: E402

FIRST_GOAL = (9, 7)
AGENTS = ("SARSA(0)", "AC-PG", "OC-4", "OC-8")
GOAL_ROOM = 3  # the lower-right room


def make_learner(name: str, temperature: float, num_states: int) -> Any:
    """``(num_runs, rng) -> learner`` for one of :data:`AGENTS`."""

    def build(num_runs: int, rng: np.random.Generator) -> BatchedLearner:
        if name == "SARSA(0)":
            return BatchedSarsa(num_runs, num_states, 4, rng, temperature=temperature)
        if name == "AC-PG":
            return BatchedActorCritic(num_runs, num_states, 4, rng, temperature=temperature)
        config = OptionCriticConfig(num_options=int(name.split("-")[1]), temperature=temperature)
        return BatchedOptionCritic(num_runs, num_states, 4, rng, config)

    return build


def window_stats(steps: np.ndarray, lo: int, hi: int) -> dict[str, float]:
    """Mean over runs of the per-run mean steps in episodes ``[lo, hi)``, with a 95% CI."""
    per_run = steps[:, lo:hi].mean(axis=1)
    half = 1.96 * per_run.std(ddof=1) / np.sqrt(per_run.size) if per_run.size > 1 else 0.0
    return {"mean": float(per_run.mean()), "ci95": float(half)}


def recovery(mean_curve: np.ndarray, switch: int, factor: float = 1.5, window: int = 10) -> int:
    """Episodes after the switch until the run-averaged curve (``window``-episode moving
    average) is back within ``factor`` of its level over the 100 episodes before; -1 if never."""
    before = mean_curve[max(0, switch - 100) : switch].mean()
    after = mean_curve[switch:]
    if after.size < window:
        return -1
    moving = np.convolve(after, np.ones(window) / window, mode="valid")
    hits = np.flatnonzero(moving <= factor * before)
    return int(hits[0] + window) if hits.size else -1


def plot(curves: dict[str, np.ndarray], switch: int, path: Path, title: str) -> None:
    """Mean steps per episode over runs with a 95% confidence band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
    for ax, (lo, hi) in zip(axes, ((0, None), (switch - 50, switch + 400)), strict=True):
        for name, steps in curves.items():
            mean = steps.mean(axis=0)
            half = 1.96 * steps.std(axis=0, ddof=1) / np.sqrt(steps.shape[0])
            x = np.arange(steps.shape[1])[lo:hi]
            ax.plot(x, mean[lo:hi], lw=0.8, label=f"{name} ({steps.shape[0]} runs)")
            ax.fill_between(x, (mean - half)[lo:hi], (mean + half)[lo:hi], alpha=0.25)
        ax.axvline(switch, color="k", ls="--", lw=0.8)
        ax.set_xlabel("episode")
        ax.set_ylabel("steps per episode (mean over runs)")
        ax.set_yscale("log")
    axes[0].set_title(title, fontsize=9)
    axes[1].set_title("around the goal change (band: 95% CI of the mean)", fontsize=9)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Trains every agent over all runs, writes the summary, the curves and the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=350)
    parser.add_argument("--episodes", type=int, default=2000)
    parser.add_argument("--switch", type=int, default=1000)
    parser.add_argument("--agents", nargs="+", default=list(AGENTS), choices=AGENTS)
    parser.add_argument("--temperature", type=float, default=0.001)
    parser.add_argument("--slip", default="empty_neighbour", choices=SLIPS)
    parser.add_argument("--max-episode-steps", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    # not the tracked figures/ folder by default (pass --out to refresh those)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    parser.add_argument("--tag", default="", help="suffix of the output file names")
    args = parser.parse_args()
    if args.runs < 2 or not 1 <= args.switch < args.episodes:
        parser.error(
            f"expected --runs >= 2 and 1 <= --switch < --episodes, actually: runs {args.runs}, "
            f"switch {args.switch}, episodes {args.episodes}"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    env = FourRoomsEnv(goal=None, slip=args.slip)
    layout = env.layout
    room = np.array(sorted(layout.rooms()[GOAL_ROOM]))
    # the same new goal for run i of every agent
    new_goals = room[np.random.default_rng(args.seed).integers(room.size, size=args.runs)]
    first = layout.state_of(FIRST_GOAL)
    curves: dict[str, np.ndarray] = {}
    summary: dict[str, Any] = {}
    for k, name in enumerate(args.agents):
        start = time.process_time()
        result = run_goal_change(
            make_learner(name, args.temperature, layout.num_states),
            env.mdp.transitions,
            first,
            new_goals,
            episodes=args.episodes,
            switch=args.switch,
            seed=args.seed + 1 + k,
            max_episode_steps=args.max_episode_steps,
        )
        seconds = time.process_time() - start
        steps = result.steps.astype(float)
        curves[name] = steps
        sw = args.switch
        summary[name] = {
            "runs": args.runs,
            "before the change (last 100)": window_stats(steps, max(0, sw - 100), sw),
            "after the change (first 100)": window_stats(steps, sw, sw + 100),
            "after the change (first 500)": window_stats(steps, sw, sw + 500),
            "end (last 100)": window_stats(steps, args.episodes - 100, args.episodes),
            "episodes to recover (10-episode mean curve <= 1.5x before)": recovery(
                steps.mean(axis=0), sw
            ),
            "truncated episodes": float((result.steps >= args.max_episode_steps).mean()),
            "mean option duration, last 100 episodes": float(
                result.steps[:, -100:].sum() / result.decisions[:, -100:].sum()
            ),
            "CPU seconds": round(seconds, 1),
        }
        row = summary[name]
        print(
            f"{name:9s} before {row['before the change (last 100)']['mean']:7.1f}  "
            f"after {row['after the change (first 100)']['mean']:7.1f}  "
            f"end {row['end (last 100)']['mean']:7.1f}  "
            f"recovery {row['episodes to recover (10-episode mean curve <= 1.5x before)']}  "
            f"({seconds:.0f} s CPU)",
            flush=True,
        )
    stem = "option_critic_goal_change" + (args.tag and f"_{args.tag}")
    (args.out / f"{stem}.json").write_text(
        json.dumps({"args": recorded_args(args), "summary": summary}, indent=1)
    )
    np.savez_compressed(
        args.out / f"{stem}_curves.npz",
        agents=np.array(list(curves)),
        mean=np.array([c.mean(axis=0) for c in curves.values()]),
        std=np.array([c.std(axis=0, ddof=1) for c in curves.values()]),
        runs=args.runs,
    )
    path = args.out / f"{stem}.png"
    title = (
        f"Four-rooms, goal moved at episode {args.switch}; slip {args.slip}, "
        f"temperature {args.temperature:g}"
    )
    plot(curves, args.switch, path, title)
    print("saved", path)


if __name__ == "__main__":
    main()
