"""Planning with hallway options in four-rooms (Sutton, Precup & Singh 1999, Section 3).

Synchronous value iteration from V = 0, with primitive actions (A), the eight hallway
options (H) and both (A+H), counting the sweeps needed to get within a tolerance of the
optimal values of each option set, at the start state and at every state.

Two tasks, as in the paper: the goal in the east hallway (H alone can reach it) and the
goal inside the lower-right room (H alone cannot plan there; A+H is needed).

Usage::

    python examples/options/plan_four_rooms.py --out examples/options/figures
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

# Single-threaded BLAS: the dense solves are small and the machine is shared.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from ldlf.rl.options import (  # noqa: E402
    FourRoomsEnv,
    exact_option_models,
    hallway_options,
    primitive_options,
    smdp_value_iteration,
    sweeps_to_tolerance,
    value_iteration,
)

TOLERANCES = (1e-2, 1e-4, 1e-6)
START = (1, 1)


def run_task(goal: tuple[int, int], gamma: float) -> dict:
    """Sweep counts of A, H and A+H for one goal position."""
    env = FourRoomsEnv(goal=goal, gamma=gamma)
    mdp, layout = env.mdp, env.layout
    start = layout.state_of(START)
    v_star = value_iteration(mdp, tolerance=1e-14).values
    sets = {"A": primitive_options(4), "H": hallway_options(layout)}
    sets["A+H"] = sets["A"] + sets["H"]
    out: dict = {"goal": goal, "gamma": gamma, "V*(start)": float(v_star[start])}
    histories = {}
    for name, options in sets.items():
        models = exact_option_models(mdp, options)
        try:
            final = smdp_value_iteration(models, tolerance=1e-14).values
        except ValueError as err:
            out[name] = {"error": str(err)}
            continue
        history = smdp_value_iteration(models, tolerance=1e-14, max_sweeps=400).history
        histories[name] = (history, final)
        row: dict = {
            "V_O(start)": float(final[start]),
            "max |V_O - V*|": float(np.abs(final - v_star).max()),
        }
        for tol in TOLERANCES:
            row[f"sweeps to {tol:g} at start"] = sweeps_to_tolerance(
                history, final, tol, np.array([start])
            )
            row[f"sweeps to {tol:g} everywhere"] = sweeps_to_tolerance(history, final, tol)
        out[name] = row
    out["_histories"] = histories
    out["_layout"] = layout
    return out


def plot(results: list[dict], out_dir: Path) -> list[Path]:
    """Value maps after the first sweeps and error-vs-sweep curves."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    first = results[0]
    layout = first["_layout"]
    fig, axes = plt.subplots(2, 4, figsize=(12, 6.2))
    for row, name in enumerate(("A", "H")):
        history, _ = first["_histories"][name]
        for col, sweep in enumerate((1, 2, 3, 4)):
            ax = axes[row, col]
            ax.imshow(layout.render(history[sweep]), cmap="viridis", vmin=0, vmax=1)
            ax.set_title(f"{name}: sweep {sweep}")
            ax.set_xticks([])
            ax.set_yticks([])
    fig.suptitle(f"Value iteration, goal at hallway {first['goal']} (gamma={first['gamma']})")
    fig.tight_layout()
    path = out_dir / "four_rooms_planning_values.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    paths.append(path)

    fig, axes = plt.subplots(1, len(results), figsize=(5.5 * len(results), 4))
    for ax, res in zip(np.atleast_1d(axes), results, strict=True):
        for name, (history, final) in res["_histories"].items():
            err = np.abs(history - final[None, :]).max(axis=1)
            ax.semilogy(np.arange(len(err)), np.maximum(err, 1e-16), label=name)
        ax.set_xlim(0, 120)
        ax.set_ylim(1e-8, 2)
        ax.set_xlabel("sweep")
        ax.set_ylabel("max_s |V_k(s) - V_O(s)|")
        ax.set_title(f"goal {res['goal']}")
        ax.legend()
    fig.tight_layout()
    path = out_dir / "four_rooms_planning_sweeps.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    paths.append(path)
    return paths


def main() -> None:
    """Runs both planning tasks, prints the sweep counts and saves the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gamma", type=float, default=0.9)
    # not the tracked figures/ folder by default (pass --out to refresh those)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    results = [run_task((9, 7), args.gamma), run_task((9, 9), args.gamma)]
    report = []
    for res in results:
        print(f"goal {res['goal']}, gamma {res['gamma']}, V*(start) = {res['V*(start)']:.6f}")
        for name in ("A", "H", "A+H"):
            print(f"  {name:4s} {res[name]}")
        report.append({k: v for k, v in res.items() if not k.startswith("_")})
    (args.out / "four_rooms_planning.json").write_text(json.dumps(report, indent=2))
    for path in plot(results, args.out):
        print("saved", path)


if __name__ == "__main__":
    main()
