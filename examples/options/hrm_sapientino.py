"""HRM (automaton-derived options) on SapientinoCase: steps to 0.9 success over seeds.

For each map and seed, tabular HRM (:mod:`ldlf.rl.options.hrm`) learns on the batched
discrete SapientinoCase with the colour-order goal; the success rate is the moving rate of
the last 100 finished (training, epsilon-greedy) episodes, as ``ldlf train`` reports it.
Prints a table (median and range of the steps at which it first reaches 0.9, CPU seconds),
writes ``hrm_sapientino.json`` and ``hrm_sapientino.png`` (median curve, min-max band).

Usage::

    python examples/options/hrm_sapientino.py --maps two_colors three_colors \\
        --seeds 0 1 2 3 4 --steps 300000 --out examples/options/figures
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from ldlf.rl.options.hrm import HRMConfig, make_sapientino_hrm
from ldlf.rl.train import success_curve

MAPS = Path(__file__).resolve().parents[1] / "maps"


def run(map_name: str, seed: int, steps: int, config: HRMConfig, every: int) -> dict:
    """One seeded run: the success curve on a grid of steps and the first step at 0.9."""
    agent = make_sapientino_hrm(config, map_file=MAPS / f"{map_name}.txt", seed=seed)
    start = time.process_time()
    res = agent.learn(steps)
    cpu = time.process_time() - start
    grid = np.arange(every, res.steps + 1, every)
    curve = success_curve(res.episodes, grid, config.window)
    hit = np.flatnonzero(np.nan_to_num(curve) >= 0.9)
    return {
        "map": map_name,
        "seed": seed,
        "steps": res.steps,
        "episodes": len(res.episodes),
        "cpu_seconds": cpu,
        "steps_to_0.9": int(grid[hit[0]]) if hit.size else None,
        "final_success": res.success_rate(config.window),
        "grid": grid.tolist(),
        "curve": np.nan_to_num(curve).tolist(),
        "options": [o.name + ": " + o.guard for o in agent.options],
    }


def summary(runs: list[dict]) -> dict:
    """Median and range of the steps to 0.9 (runs that never reach it are listed apart)."""
    hits = [r["steps_to_0.9"] for r in runs if r["steps_to_0.9"] is not None]
    return {
        "seeds": len(runs),
        "reached": len(hits),
        "median": float(np.median(hits)) if hits else None,
        "min": min(hits) if hits else None,
        "max": max(hits) if hits else None,
        "final_success_median": float(np.median([r["final_success"] for r in runs])),
        "cpu_seconds_median": float(np.median([r["cpu_seconds"] for r in runs])),
    }


def plot(results: dict[str, list[dict]], path: Path) -> None:
    """Median success curve per map with the min-max band over seeds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for name, runs in results.items():
        n = min(len(r["grid"]) for r in runs)
        x = np.array(runs[0]["grid"][:n])
        y = np.array([r["curve"][:n] for r in runs])
        ax.plot(x, np.median(y, axis=0), label=f"{name} (median of {len(runs)} seeds)")
        ax.fill_between(x, y.min(axis=0), y.max(axis=0), alpha=0.2)
    ax.axhline(0.9, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("success rate (last 100 episodes)")
    ax.set_title("HRM on SapientinoCase (band: min-max over seeds)")
    ax.set_ylim(0, 1.02)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Runs every map and seed, prints the table, writes JSON and PNG."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="+", default=["two_colors", "three_colors"])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--steps", type=int, default=300_000)
    parser.add_argument("--every", type=int, default=1000, help="curve resolution in steps")
    parser.add_argument("--epsilon", type=float, default=HRMConfig().epsilon)
    parser.add_argument("--num-envs", type=int, default=HRMConfig().num_envs)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "figures")
    parser.add_argument("--tag", default="", help="suffix of the output file names")
    args = parser.parse_args()
    config = HRMConfig(num_envs=args.num_envs, epsilon=args.epsilon)
    results: dict[str, list[dict]] = {}
    print("| map | seeds reaching 0.9 | steps to 0.9: median (range) | final success | CPU s |")
    print("|---|--:|--:|--:|--:|")
    for name in args.maps:
        results[name] = [run(name, s, args.steps, config, args.every) for s in args.seeds]
        s = summary(results[name])
        rng = f"{s['median']:,.0f} ({s['min']:,}–{s['max']:,})" if s["reached"] else "never"
        print(
            f"| {name} | {s['reached']}/{s['seeds']} | {rng} | "
            f"{s['final_success_median']:.2f} | {s['cpu_seconds_median']:.1f} |",
            flush=True,
        )
    args.out.mkdir(parents=True, exist_ok=True)
    stem = "hrm_sapientino" + (f"_{args.tag}" if args.tag else "")
    payload = {
        "args": {k: str(v) if isinstance(v, Path) else v for k, v in vars(args).items()},
        "config": config.__dict__,
        "summary": {name: summary(runs) for name, runs in results.items()},
        "runs": results,
    }
    (args.out / f"{stem}.json").write_text(json.dumps(payload, indent=1))
    plot(results, args.out / f"{stem}.png")
    print(f"saved {args.out / stem}.json and .png")


if __name__ == "__main__":
    main()
