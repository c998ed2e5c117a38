"""Interrupting hallway options in four-rooms (Sutton, Precup & Singh 1999, Theorem 2).

For a policy ``mu`` over the eight hallway options (goal in the east hallway) we compute
``V^mu`` exactly, then the value of the interrupted policy that abandons the running option
whenever ``Q^mu(s, o) < V^mu(s)``.  Theorem 2 says the latter is never lower.  Two policies
are shown: the uniformly random policy over available options and the greedy policy for
``Q*_H`` (for which interruption cannot help: it is already optimal over H and never has a
strictly better option to switch to along its paths).

Usage::

    python examples/options/interruption_four_rooms.py
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

# Single-threaded BLAS: the dense solves are small and the machine is shared.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from ldlf.rl.envs import FourRoomsEnv  # noqa: E402
from ldlf.rl.options import (  # noqa: E402
    exact_option_models,
    hallway_options,
    option_values,
    smdp_value_iteration,
)
from ldlf.rl.options.interruption import evaluate_interruption  # noqa: E402
from ldlf.rl.tabular import greedy_policy, value_iteration  # noqa: E402


def main() -> None:
    """Evaluates both policies with and without interruption; prints and plots the gains."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    # not the tracked figures/ folder by default (pass --out to refresh those)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    env = FourRoomsEnv(goal=(9, 7), gamma=0.9)
    options = hallway_options(env.layout)
    models = exact_option_models(env.mdp, options)
    live = ~env.mdp.terminal
    uniform = models.available / models.available.sum(axis=1, keepdims=True)
    q_star = option_values(models, smdp_value_iteration(models, tolerance=1e-13).values)
    policies = {
        "uniform over H": uniform,
        "greedy for Q*_H": greedy_policy(q_star, models.available),
    }
    v_star = value_iteration(env.mdp, tolerance=1e-13).values
    report, gains = {}, {}
    for name, mu in policies.items():
        res = evaluate_interruption(env.mdp, options, mu)
        gain = (res.interrupted_values - res.values)[live]
        gains[name] = res.interrupted_values - res.values
        report[name] = {
            "mean V^mu": float(res.values[live].mean()),
            "mean V^mu'": float(res.interrupted_values[live].mean()),
            "min gain": float(gain.min()),
            "max gain": float(gain.max()),
            "states improved (>1e-9)": int((gain > 1e-9).sum()),
            "mean V* (primitives)": float(v_star[live].mean()),
        }
        print(name, json.dumps(report[name]))
    (args.out / "interruption_four_rooms.json").write_text(json.dumps(report, indent=2))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    top = max(float(g.max()) for g in gains.values())
    for ax, (name, gain) in zip(axes, gains.items(), strict=True):
        # Round-off (|gain| < 1e-12) is shown as zero; both panels share one colour scale.
        shown = env.layout.render(np.where(np.abs(gain) < 1e-12, 0.0, gain))
        image = ax.imshow(shown, cmap="magma", vmin=0.0, vmax=top)
        ax.set_title(f"V^mu' - V^mu, mu = {name}")
        ax.set_xticks([])
        ax.set_yticks([])
        fig.colorbar(image, ax=ax, fraction=0.046)
    fig.tight_layout()
    path = args.out / "interruption_four_rooms.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("saved", path)


if __name__ == "__main__":
    main()
