"""SMDP Q-learning in four-rooms with primitive actions, hallway options, or both.

Goal in the east hallway, uniform random starts, gamma = 0.9, epsilon-greedy (0.1) over
the available options, constant step size 0.1 (Sutton, Precup & Singh 1999, Section 3.2).
Prints and plots steps per episode; the final greedy values are compared with the exact
optimal values of each option set.  SMDP Q-learning only updates ``Q(s, o)`` where an
option is started, so pairs that are rarely chosen at rarely visited decision states keep
large errors (compare with ``intra_option_four_rooms.py``).

Usage::

    python examples/options/smdp_q_four_rooms.py --episodes 1000 --seeds 0 1 2 3 4
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

# Single-threaded BLAS: the dense solves are small and the machine is shared.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from recorded import recorded_args  # noqa: E402

from ldlf.rl.envs import FourRoomsEnv  # noqa: E402
from ldlf.rl.options import (  # noqa: E402
    SMDPQLearning,
    exact_option_models,
    hallway_options,
    primitive_options,
    smdp_value_iteration,
)


def run(name: str, seed: int, episodes: int) -> dict:
    """Trains SMDP Q-learning with one option set; returns its curve and value error."""
    env = FourRoomsEnv(goal=(9, 7), gamma=0.9, max_episode_steps=1000)
    sets = {"A": primitive_options(4), "H": hallway_options(env.layout)}
    sets["A+H"] = sets["A"] + sets["H"]
    options = sets[name]
    agent = SMDPQLearning(
        env.layout.num_states, options, gamma=0.9, step_size=0.1, epsilon=0.1, seed=seed
    )
    steps = [agent.run_episode(env, seed=seed if i == 0 else None).steps for i in range(episodes)]
    models = exact_option_models(env.mdp, options)
    v_exact = smdp_value_iteration(models, tolerance=1e-12).values
    live = ~env.mdp.terminal
    v_learned = np.where(agent.available, agent.q, -np.inf).max(axis=1)
    return {
        "options": name,
        "seed": seed,
        "steps": steps,
        "value_max_error": float(np.abs(v_learned - v_exact)[live].max()),
    }


def main() -> None:
    """Runs the three option sets over the seeds, prints summaries and saves a figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    # not the tracked figures/ folder by default (pass --out to refresh those)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    runs = []
    for seed in args.seeds:
        for name in ("A", "H", "A+H"):
            runs.append(run(name, seed, args.episodes))
            r = runs[-1]
            print(
                f"{name:4s} seed {seed}: steps/episode first 50 {np.mean(r['steps'][:50]):7.1f}"
                f", last 100 {np.mean(r['steps'][-100:]):6.1f}; max |V - V*_O| "
                f"{r['value_max_error']:.3f}",
                flush=True,
            )
    summary = {}
    for name in ("A", "H", "A+H"):
        group = [r for r in runs if r["options"] == name]
        summary[name] = {
            "first 100 episodes": float(np.mean([np.mean(r["steps"][:100]) for r in group])),
            "last 100 episodes": float(np.mean([np.mean(r["steps"][-100:]) for r in group])),
            "value max error": float(np.mean([r["value_max_error"] for r in group])),
        }
    print(json.dumps(summary, indent=2))
    (args.out / "smdp_q_four_rooms.json").write_text(
        json.dumps({"args": recorded_args(args), "summary": summary}, indent=1)
    )

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    kernel = np.ones(20) / 20
    for name in ("A", "H", "A+H"):
        curves = np.array(
            [np.convolve(r["steps"], kernel, mode="valid") for r in runs if r["options"] == name]
        )
        x = np.arange(curves.shape[1]) + 20
        ax.plot(x, curves.mean(axis=0), label=f"{name} ({len(curves)} seeds)")
        ax.fill_between(x, *np.percentile(curves, [25, 75], axis=0), alpha=0.2)
    ax.set_yscale("log")
    ax.set_xlabel("episode")
    ax.set_ylabel("steps per episode (20-episode average)")
    ax.set_title("SMDP Q-learning in four-rooms (goal in the east hallway)")
    ax.legend()
    fig.tight_layout()
    path = args.out / "smdp_q_four_rooms.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("saved", path)


if __name__ == "__main__":
    main()
