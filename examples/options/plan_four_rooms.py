"""Planning with hallway options in four-rooms (Sutton, Precup & Singh 1999, Section 3).

Synchronous value iteration from V = 0, with primitive actions (A), the eight hallway
options (H) and both (A+H), counting the sweeps needed to get within a tolerance of the
optimal values of each option set, at the start state and at every state.

Two tasks, as in the paper: the goal in the east hallway (H alone can reach it) and the
goal inside the lower-right room (H alone cannot plan there; A+H is needed).  Each is
planned with both tie-breaks of the hallway options (the paper's "avoid_other_hallway" and
the "lowest_action" variant).  For the goal inside the room, the hallway options' models
are computed as in the paper, "assuming there is no goal state" (goal-free), and as the
variant that stops at the goal and collects its reward (goal-stopping).

Usage::

    python examples/options/plan_four_rooms.py --out examples/options/figures
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
from typing import Any

# Single-threaded BLAS: the dense solves are small and the machine is shared.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from ldlf.rl.envs import FourRoomsEnv  # noqa: E402
from ldlf.rl.options import (  # noqa: E402
    TIE_BREAKS,
    OptionModels,
    concatenate_option_models,
    exact_option_models,
    hallway_options,
    primitive_options,
    smdp_value_iteration,
)
from ldlf.rl.tabular import sweeps_to_tolerance, value_iteration  # noqa: E402

TOLERANCES = (1e-2, 1e-4, 1e-6)
START = (1, 1)
HALLWAY_GOAL = (9, 7)
ROOM_GOAL = (9, 9)


def option_sets(goal: tuple[int, int], gamma: float, tie_break: str, models: str) -> dict:
    """The task's MDP and the models of A, H and A+H (hallway models as ``models`` says)."""
    env = FourRoomsEnv(goal=goal, gamma=gamma)
    mdp = env.mdp
    hallway = hallway_options(env.layout, tie_break=tie_break)  # type: ignore[arg-type]
    primitive = exact_option_models(mdp, primitive_options(4))
    source = mdp if models == "goal-stopping" else FourRoomsEnv(goal=None, gamma=gamma).mdp
    h = exact_option_models(source, hallway)
    h = OptionModels(h.reward, h.transition, h.available, mdp.terminal.copy())
    return {
        "env": env,
        "A": primitive,
        "H": h,
        "A+H": concatenate_option_models([primitive, h], mdp.terminal),
    }


def run_task(goal: tuple[int, int], gamma: float, tie_break: str, models: str) -> dict:
    """Sweep counts of A, H and A+H for one goal, tie-break and kind of hallway models."""
    sets = option_sets(goal, gamma, tie_break, models)
    env = sets["env"]
    layout = env.layout
    start = layout.state_of(START)
    v_star = value_iteration(env.mdp, tolerance=1e-14).values
    out: dict[str, Any] = {
        "goal": goal,
        "gamma": gamma,
        "tie_break": tie_break,
        "hallway option models": models,
        "V*(start)": float(v_star[start]),
    }
    histories = {}
    for name in ("A", "H", "A+H"):
        option_models = sets[name]
        try:
            final = smdp_value_iteration(option_models, tolerance=1e-14).values
        except ValueError as err:
            out[name] = {"error": str(err)}
            continue
        history = smdp_value_iteration(option_models, tolerance=1e-14, max_sweeps=400).history
        histories[name] = (history, final)
        valued = np.flatnonzero(history[:, start] > 0)
        row: dict[str, Any] = {
            "V_O(start)": float(final[start]),
            "max |V_O - V*|": float(np.abs(final - v_star).max()),
            "valued states after sweeps 1-5": [int((h > 0).sum()) for h in history[1:6]],
            f"first sweep valuing {START}": int(valued[0]) if valued.size else None,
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


def _value_maps(rows: list[tuple[str, np.ndarray]], layout: Any, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(rows), 4, figsize=(12, 3.1 * len(rows)))
    for row, (name, history) in enumerate(rows):
        for col, sweep in enumerate((1, 2, 3, 4)):
            ax = axes[row, col]
            ax.imshow(layout.render(history[sweep]), cmap="viridis", vmin=0, vmax=1)
            valued = int((history[sweep] > 0).sum())
            ax.set_title(f"sweep {sweep}: {valued} states valued", fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
            if col == 0:
                ax.set_ylabel(name, fontsize=9)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot(results: list[dict], out_dir: Path) -> list[Path]:
    """Value maps after the first sweeps (both tasks) and error-vs-sweep curves."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def find(goal: tuple[int, int], tie_break: str, models: str) -> dict:
        return next(
            r
            for r in results
            if r["goal"] == goal
            and r["tie_break"] == tie_break
            and r["hallway option models"] == models
        )

    paths = []
    hall = find(HALLWAY_GOAL, "avoid_other_hallway", "goal-stopping")
    path = out_dir / "four_rooms_planning_values.png"
    _value_maps(
        [(name, hall["_histories"][name][0]) for name in ("A", "H")],
        hall["_layout"],
        f"Value iteration, goal at hallway {HALLWAY_GOAL} (gamma={hall['gamma']})",
        path,
    )
    paths.append(path)
    free = find(ROOM_GOAL, "avoid_other_hallway", "goal-free")
    stop = find(ROOM_GOAL, "avoid_other_hallway", "goal-stopping")
    path = out_dir / "four_rooms_planning_room_goal_values.png"
    _value_maps(
        [
            ("A+H, goal-free H models (paper)", free["_histories"]["A+H"][0]),
            ("A+H, goal-stopping H models", stop["_histories"]["A+H"][0]),
        ],
        free["_layout"],
        f"Value iteration, goal inside a room {ROOM_GOAL} (gamma={free['gamma']})",
        path,
    )
    paths.append(path)

    panels = [
        (HALLWAY_GOAL, "goal-stopping", "goal in the east hallway"),
        (ROOM_GOAL, "goal-free", "goal in a room, goal-free H models (paper)"),
        (ROOM_GOAL, "goal-stopping", "goal in a room, goal-stopping H models"),
    ]
    fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4))
    for ax, (goal, models, title) in zip(axes, panels, strict=True):
        for tie_break, style in zip(TIE_BREAKS, ("-", ":"), strict=True):
            res = find(goal, tie_break, models)
            for name, (history, final) in res["_histories"].items():
                err = np.abs(history - final[None, :]).max(axis=1)
                label = f"{name} ({tie_break})"
                ax.semilogy(np.arange(len(err)), np.maximum(err, 1e-16), style, label=label)
        ax.set_xlim(0, 120)
        ax.set_ylim(1e-8, 2)
        ax.set_xlabel("sweep")
        ax.set_ylabel("max_s |V_k(s) - V_O(s)|")
        ax.set_title(f"{title} {goal}", fontsize=9)
        ax.legend(fontsize=7)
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
    results = []
    for tie_break in TIE_BREAKS:
        results.append(run_task(HALLWAY_GOAL, args.gamma, tie_break, "goal-stopping"))
        for models in ("goal-free", "goal-stopping"):
            results.append(run_task(ROOM_GOAL, args.gamma, tie_break, models))
    report = []
    for res in results:
        print(
            f"goal {res['goal']}, gamma {res['gamma']}, tie-break {res['tie_break']}, "
            f"{res['hallway option models']} H models, V*(start) = {res['V*(start)']:.6f}"
        )
        for name in ("A", "H", "A+H"):
            print(f"  {name:4s} {res[name]}")
        report.append({k: v for k, v in res.items() if not k.startswith("_")})
    (args.out / "four_rooms_planning.json").write_text(json.dumps(report, indent=2))
    for path in plot(results, args.out):
        print("saved", path)


if __name__ == "__main__":
    main()
