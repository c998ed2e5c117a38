"""Options discovered from bottleneck states, against the hand-made hallway options.

Four-rooms state graph (networkx): bottlenecks by betweenness (local maxima within two
steps) and by graph partitioning (greedy modularity into four blocks, the cut's most
evenly split state); subgoal options between the regions they separate
(:mod:`ldlf.rl.options.discovery`).  Do the hallways come out?  Then the option sets are
compared as Sutton, Precup & Singh (1999) compared A, H and A+H:

* planning: sweeps of SMDP value iteration from V = 0 until within 1e-2 / 1e-4 of the
  set's optimal values at the start (1, 1) and at every state, goal in the east hallway
  (9, 7) and inside the lower-right room (9, 9), gamma = 0.9;
* learning: SMDP Q-learning (epsilon 0.1, step 0.1, uniform starts, goal (9, 7)), steps
  per episode, total steps over the run.

Usage::

    python examples/options/option_discovery.py --episodes 300 --seeds 0 1 2 3 4
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from recorded import recorded_args  # noqa: E402

from ldlf.rl.envs.four_rooms import FourRoomsEnv  # noqa: E402
from ldlf.rl.options.discovery import (  # noqa: E402
    betweenness_bottlenecks,
    bottleneck_options,
    partition_bottlenecks,
    state_graph,
)
from ldlf.rl.options.hallway import hallway_options  # noqa: E402
from ldlf.rl.options.models import exact_option_models, smdp_value_iteration  # noqa: E402
from ldlf.rl.options.option import Option, primitive_options  # noqa: E402
from ldlf.rl.options.smdp_q import SMDPQLearning  # noqa: E402
from ldlf.rl.tabular.mdp import sweeps_to_tolerance  # noqa: E402

START = (1, 1)
GAMMA = 0.9


def discover() -> tuple[dict, dict[str, list[Option]]]:
    """Bottlenecks by both methods, their distance to the hallways, and the option sets."""
    env = FourRoomsEnv(gamma=GAMMA)
    layout, mdp = env.layout, env.mdp
    graph = state_graph(mdp)
    halls = list(layout.hallways())
    found = {
        "betweenness": betweenness_bottlenecks(graph, len(halls)),
        "partition": partition_bottlenecks(graph, len(layout.rooms()))[0],
    }
    report: dict = {"hallways": [layout.cells[h] for h in halls]}
    sets = {"A": primitive_options(4), "A+H": primitive_options(4) + hallway_options(layout)}
    for name, states in found.items():
        cells = [layout.cells[s] for s in states]
        distance = [
            min(abs(x - layout.cells[h][0]) + abs(y - layout.cells[h][1]) for h in halls)
            for x, y in cells
        ]
        report[name] = {
            "bottlenecks": cells,
            "hallways found exactly": sum(d == 0 for d in distance),
            "grid distance to the nearest hallway": distance,
        }
        options = bottleneck_options(mdp, states, graph=graph)
        report[name]["options"] = len(options)
        sets[f"A+{name[0].upper()}"] = primitive_options(4) + options
    return report, sets


def planning(sets: dict[str, list[Option]], goal: tuple[int, int]) -> dict:
    """Sweeps to 1e-2 / 1e-4 of each set's own optimum, at the start and everywhere."""
    env = FourRoomsEnv(goal=goal, gamma=GAMMA)
    start = env.layout.state_of(START)
    live = np.flatnonzero(env.mdp.continuation > 0)
    out: dict = {}
    for name, options in sets.items():
        models = exact_option_models(env.mdp, options)
        final = smdp_value_iteration(models, tolerance=1e-14).values
        history = smdp_value_iteration(models, tolerance=1e-14, max_sweeps=400).history
        row: dict = {"V(start)": float(final[start])}
        for tol in (1e-2, 1e-4):
            row[f"sweeps to {tol:g} at start"] = sweeps_to_tolerance(
                history, final, tol, np.array([start])
            )
            row[f"sweeps to {tol:g} everywhere"] = sweeps_to_tolerance(history, final, tol, live)
        out[name] = row
    return out


def learning(sets: dict[str, list[Option]], seeds: list[int], episodes: int) -> dict:
    """SMDP Q-learning curves (steps per episode) for every option set and seed."""
    out: dict = {}
    for name, options in sets.items():
        curves = []
        for seed in seeds:
            env = FourRoomsEnv(goal=(9, 7), gamma=GAMMA, max_episode_steps=1000)
            agent = SMDPQLearning(
                env.layout.num_states, options, gamma=GAMMA, step_size=0.1, epsilon=0.1, seed=seed
            )
            curves.append(
                [
                    agent.run_episode(env, seed=seed if i == 0 else None).steps
                    for i in range(episodes)
                ]
            )
        out[name] = curves
    return out


def plot(curves: dict, path: Path, smooth: int) -> None:
    """Steps per episode of SMDP Q-learning with each option set (mean, quartile band)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    kernel = np.ones(smooth) / smooth
    for name, runs in curves.items():
        c = np.array([np.convolve(r, kernel, mode="valid") for r in runs])
        x = np.arange(c.shape[1]) + smooth
        ax.plot(x, c.mean(axis=0), label=name)
        ax.fill_between(x, *np.percentile(c, [25, 75], axis=0), alpha=0.15)
    ax.set_yscale("log")
    ax.set_xlabel("episode")
    ax.set_ylabel("steps per episode")
    ax.set_title("SMDP Q-learning, goal (9, 7): hand-made (H) vs discovered (B, P) options")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Discovers, plans, learns; prints and saves the results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(5)))
    parser.add_argument("--episodes", type=int, default=300)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error("--episodes must be at least 1")
    args.out.mkdir(parents=True, exist_ok=True)
    report, sets = discover()
    for name in ("betweenness", "partition"):
        r = report[name]
        print(
            f"{name}: bottlenecks {r['bottlenecks']}, hallways found exactly "
            f"{r['hallways found exactly']}/{len(report['hallways'])}, distances "
            f"{r['grid distance to the nearest hallway']}, {r['options']} options"
        )
    report["planning"] = {str(g): planning(sets, g) for g in ((9, 7), (9, 9))}
    for goal, rows in report["planning"].items():
        for name, row in rows.items():
            print(f"plan goal {goal} {name:<5} " + ", ".join(f"{k} {v}" for k, v in row.items()))
    curves = learning(sets, args.seeds, args.episodes)
    report["learning"] = {
        name: {
            "total steps": {
                "mean": float(np.mean([sum(r) for r in runs])),
                "std": float(np.std([sum(r) for r in runs])),
            },
            "last 50 episodes": float(np.mean([np.mean(r[-50:]) for r in runs])),
        }
        for name, runs in curves.items()
    }
    for name, row in report["learning"].items():
        print(
            f"learn {name:<5} total steps {row['total steps']['mean']:.0f} "
            f"± {row['total steps']['std']:.0f}, last 50 episodes {row['last 50 episodes']:.1f}"
        )
    (args.out / "option_discovery.json").write_text(
        json.dumps(
            {"args": recorded_args(args), **report, "curves": curves},
            default=list,
        )
    )
    path = args.out / "option_discovery.png"
    plot(curves, path, smooth=min(10, args.episodes))
    print("saved", path)


if __name__ == "__main__":
    main()
