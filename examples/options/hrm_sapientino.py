"""HRM (automaton-derived options) on SapientinoCase and the office world: steps to 0.9.

For each map (or office task) and seed, tabular HRM (:mod:`ldlf.rl.agents.hrm`) learns on
the batched environment with the goal compiled from LTLf/LDLf.  Two success rates:

* **training**: the moving rate over the last 100 finished training episodes (the
  epsilon-greedy behaviour), as ``ldlf train`` reports it for the policy-gradient agents;
* **greedy**: every ``--eval-every`` steps, the greedy policies (no exploration) on 50
  fresh episodes of a separate batch (the reward-machine papers evaluate this way).

Prints a table (median and range over seeds of the first step at which each rate reaches
0.9, CPU seconds), writes ``hrm_sapientino.json`` and ``hrm_sapientino.png``.

Usage::

    python examples/options/hrm_sapientino.py --maps two_colors three_colors \\
        --office coffee patrol --seeds 0 1 2 3 4 --out examples/options/figures
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from recorded import recorded_args  # noqa: E402

from ldlf.rl.agents.hrm import HRM, HRMConfig
from ldlf.rl.training.hrm_tasks import make_office_hrm, make_sapientino_hrm
from ldlf.rl.training.train import success_curve

EXAMPLES = Path(__file__).resolve().parents[1]


#: episodes in the moving success rate
WINDOW = 100


def factory(target: str, num_envs: int) -> tuple[Callable[[HRMConfig, int], HRM], int]:
    """The agent factory of ``target`` (``office:<task>`` or a map name), its step limit."""
    if target.startswith("office:"):
        task = EXAMPLES / "office" / f"{target.split(':', 1)[1]}.ltlf"
        return (lambda c, s: make_office_hrm(task, c, seed=s, num_envs=num_envs)), 1000
    path = EXAMPLES / "maps" / f"{target}.txt"
    return (lambda c, s: make_sapientino_hrm(c, map_file=path, seed=s, num_envs=num_envs)), 400


def first_at(grid: np.ndarray, curve: np.ndarray, level: float = 0.9) -> int | None:
    """The first grid step where ``curve`` reaches ``level``."""
    hit = np.flatnonzero(np.nan_to_num(curve) >= level)
    return int(grid[hit[0]]) if hit.size else None


def run(target: str, seed: int, steps: int, config: HRMConfig, args: argparse.Namespace) -> dict:
    """One seeded run: both success curves and the first steps at 0.9."""
    make, limit = factory(target, args.num_envs)
    agent = make(config, seed)
    judge = make(config, seed + 10_000).envs  # evaluation batch, its own environments
    greedy: list[tuple[int, float]] = []

    def evaluate(a: HRM, _: object) -> None:
        rate = a.evaluate(judge, 50, seed=seed + len(greedy), max_episode_steps=limit)
        greedy.append((a.global_step, rate))

    start = time.process_time()
    res = agent.learn(steps, evaluate, args.eval_every)
    cpu = time.process_time() - start
    grid = np.arange(args.every, res.steps + 1, args.every)
    curve = np.nan_to_num(success_curve(res.episodes, grid, WINDOW))
    g_steps = np.array([g for g, _ in greedy])
    g_rate = np.array([r for _, r in greedy])
    return {
        "target": target,
        "seed": seed,
        "steps": res.steps,
        "episodes": len(res.episodes),
        "cpu_seconds": cpu,
        "steps_to_0.9": first_at(grid, curve),
        "greedy_steps_to_0.9": first_at(g_steps, g_rate) if greedy else None,
        "final_success": res.success_rate(WINDOW),
        "final_greedy_success": float(g_rate[-1]) if greedy else None,
        "grid": grid.tolist(),
        "curve": curve.tolist(),
        "greedy_grid": g_steps.tolist(),
        "greedy_curve": g_rate.tolist(),
        "options": [o.name + ": " + o.guard for o in agent.options],
    }


def _stats(values: list[int | None]) -> tuple[int, float | None, int | None, int | None]:
    hits = [v for v in values if v is not None]
    if not hits:
        return 0, None, None, None
    return len(hits), float(np.median(hits)), min(hits), max(hits)


def summary(runs: list[dict]) -> dict:
    """Median and range of the steps to 0.9 (runs that never reach it are counted apart)."""
    out: dict = {"seeds": len(runs)}
    for key in ("steps_to_0.9", "greedy_steps_to_0.9"):
        n, med, lo, hi = _stats([r[key] for r in runs])
        out[key] = {"reached": n, "median": med, "min": lo, "max": hi}
    out["final_success_median"] = float(np.median([r["final_success"] for r in runs]))
    out["cpu_seconds_median"] = float(np.median([r["cpu_seconds"] for r in runs]))
    return out


def _cell(s: dict) -> str:
    if not s["reached"]:
        return "never"
    return f"{s['median']:,.0f} ({s['min']:,}–{s['max']:,}), {s['reached']} seeds"


def plot(results: dict[str, list[dict]], path: Path) -> None:
    """Median training success per target with the min-max band over seeds."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, runs in results.items():
        n = min(len(r["grid"]) for r in runs)
        x = np.array(runs[0]["grid"][:n])
        y = np.array([r["curve"][:n] for r in runs])
        ax.plot(x, np.median(y, axis=0), label=f"{name} (median of {len(runs)} seeds)")
        ax.fill_between(x, y.min(axis=0), y.max(axis=0), alpha=0.15)
    ax.axhline(0.9, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("training success rate (last 100 episodes)")
    ax.set_title("HRM: automaton-derived options (band: min-max over seeds)")
    ax.set_ylim(0, 1.02)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Runs every target and seed, prints the table, writes JSON and PNG."""
    d = HRMConfig()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="*", default=["two_colors", "three_colors"])
    parser.add_argument("--office", nargs="*", default=[], help="office tasks (coffee, ...)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--steps", type=int, default=300_000)
    parser.add_argument("--every", type=int, default=1000, help="training-curve resolution")
    parser.add_argument("--eval-every", type=int, default=5000, help="greedy evaluations")
    parser.add_argument("--num-envs", type=int, default=16)
    parser.add_argument("--epsilon", type=float, default=d.epsilon)
    parser.add_argument("--failure-reward", type=float, default=d.failure_reward)
    parser.add_argument("--q-init", type=float, default=d.q_init)
    parser.add_argument("--option-q-init", type=float, default=d.option_q_init)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    parser.add_argument("--tag", default="", help="suffix of the output file names")
    args = parser.parse_args()
    config = HRMConfig(
        epsilon=args.epsilon,
        failure_reward=args.failure_reward,
        q_init=args.q_init,
        option_q_init=args.option_q_init,
    )
    targets = list(args.maps) + [f"office:{t}" for t in args.office]
    results: dict[str, list[dict]] = {}
    print("| target | steps to 0.9, training | steps to 0.9, greedy | final training | CPU s |")
    print("|---|--:|--:|--:|--:|")
    for name in targets:
        results[name] = [run(name, s, args.steps, config, args) for s in args.seeds]
        s = summary(results[name])
        print(
            f"| {name} | {_cell(s['steps_to_0.9'])} | {_cell(s['greedy_steps_to_0.9'])} | "
            f"{s['final_success_median']:.2f} | {s['cpu_seconds_median']:.1f} |",
            flush=True,
        )
    args.out.mkdir(parents=True, exist_ok=True)
    stem = "hrm_sapientino" + (f"_{args.tag}" if args.tag else "")
    payload = {
        "args": recorded_args(args),
        "config": config.__dict__,
        "summary": {name: summary(runs) for name, runs in results.items()},
        "runs": results,
    }
    (args.out / f"{stem}.json").write_text(json.dumps(payload, indent=1))
    plot(results, args.out / f"{stem}.png")
    print(f"saved {args.out / stem}.json and .png")


if __name__ == "__main__":
    main()
