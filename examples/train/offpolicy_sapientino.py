"""Steps to 0.9 success on the Sapientino maps: tabular Q-learning over the product, with and
without counterfactual experience (CRM), several seeds.

For every map and variant, each seed trains until the moving success rate (last 100 training
episodes, ε-greedy) first reaches 0.9 -- then for half as many steps again, to show that it
stays -- or until the map's step budget.  Writes, under ``--out``:

* ``summary.csv``: map, variant, seed, steps and episodes to 0.9 (empty: never), CPU seconds
  to 0.9 and in total, final moving success;
* ``table.md``: median and range per map and variant, with the issue's targets MET/MISSED;
* ``<map>.png``: the success curves (median and min-max band over the seeds).

Run: ``nice -n 10 python examples/train/offpolicy_sapientino.py`` (about 15 CPU-minutes).
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
import time
from pathlib import Path

import numpy as np

from ldlf.rl.agents.offpolicy import steps_to_threshold
from ldlf.rl.agents.qlearning import QConfig, TabularQ
from ldlf.rl.envs import SapientinoVectorEnv, order_formula
from ldlf.rl.labelers import IndexLabeler
from ldlf.rl.training.train import plot_curves, success_curve
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

#: map -> (step budget, the issue's target: 0.9 within this many steps, or None)
MAPS = {
    "one_color": (200_000, None),
    "two_colors": (1_000_000, 200_000),
    "three_colors": (1_000_000, 1_000_000),
    "four_colors": (3_000_000, 3_000_000),
    "five_colors": (10_000_000, 10_000_000),
}
VARIANTS = {"q": False, "q+crm": True}
CPU_LIMIT_S = 15 * 60
MAPS_DIR = Path(__file__).resolve().parents[1] / "maps"


def make_env(map_name: str, num_envs: int) -> VectorTemporalGoalWrapper:
    base = SapientinoVectorEnv(num_envs, MAPS_DIR / f"{map_name}.txt", max_episode_steps=400)
    return VectorTemporalGoalWrapper(
        base,
        [(order_formula(base.colors), 1.0)],
        IndexLabeler("beep_color_index", base.map_colors),
    )


def run_job(job: tuple[str, bool, int, int, int]) -> dict[str, object]:
    """One run in a worker process (the curve on the map's grid instead of the episodes)."""
    m, crm, seed, budget, num_envs = job
    r = run(m, crm, seed, budget, num_envs)
    grid = np.linspace(0, budget, 201)
    eps = r.pop("_episodes")
    r["_curve"] = np.where(grid <= r["steps"], success_curve(eps, grid), np.nan)  # type: ignore[arg-type, operator]
    print(
        f"{m:13s} {r['variant']:6s} seed {seed}: 0.9 at {r['steps_to_0.9']} steps "
        f"({r['episodes_to_0.9']} episodes, {r['cpu_s_to_0.9']} CPU s); "
        f"ran {r['steps']} steps, {r['cpu_s']} CPU s",
        flush=True,
    )
    return r


def run(map_name: str, crm: bool, seed: int, budget: int, num_envs: int) -> dict[str, object]:
    """One training run until 1.5 times the steps to 0.9, or the budget."""
    agent = TabularQ(make_env(map_name, num_envs), QConfig(counterfactual=crm), seed=seed)
    hit: dict[str, float] = {}
    cpu0 = time.process_time()

    def cb(a: TabularQ, p: object) -> bool:
        if "step" not in hit:
            ok = np.array([e.success for e in a.episodes], float)
            n = steps_to_threshold(a.episodes, ok, 0.9)
            if n is not None:
                hit["step"] = n
                hit["episodes"] = next(i + 1 for i, e in enumerate(a.episodes) if e.step >= n)
                hit["cpu"] = time.process_time() - cpu0
        return "step" not in hit or a.global_step < 1.5 * hit["step"]

    agent.learn(budget, cb, log_every=max(2_000, budget // 400))
    eps = agent.episodes
    return {
        "map": map_name,
        "variant": "q+crm" if crm else "q",
        "seed": seed,
        "steps_to_0.9": hit.get("step"),
        "episodes_to_0.9": hit.get("episodes"),
        "cpu_s_to_0.9": None if "cpu" not in hit else round(hit["cpu"], 2),
        "steps": agent.global_step,
        "cpu_s": round(time.process_time() - cpu0, 2),
        "final_success": float(np.mean([e.success for e in eps[-100:]])) if eps else 0.0,
        "_episodes": eps,
    }


def fmt(values: list[float | None], unit: float = 1e3, suffix: str = "k", digits: int = 0) -> str:
    got = [v for v in values if v is not None]
    if not got:
        return f"never (0/{len(values)})"
    med = np.median([v if v is not None else np.inf for v in values])
    lo, hi = min(got), max(got)
    miss = len(values) - len(got)
    text = f"{med / unit:.{digits}f}{suffix}" if np.isfinite(med) else "never"
    text += f" ({lo / unit:.{digits}f}–{hi / unit:.{digits}f}{suffix})"
    return text + (f", {miss} of {len(values)} never" if miss else "")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--maps", nargs="*", default=list(MAPS))
    ap.add_argument("--steps", type=int, default=None, help="step budget (default: the map's)")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes")
    ap.add_argument("--variants", nargs="*", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--out", default="examples/train/offpolicy")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    budgets = {m: MAPS[m][0] if args.steps is None else args.steps for m in args.maps}
    jobs = [
        (m, crm, seed, budgets[m], args.envs)
        for m in args.maps
        for crm in (VARIANTS[v] for v in args.variants)
        for seed in range(args.seeds)
    ]
    with mp.get_context("spawn").Pool(args.jobs) as pool:
        rows = pool.map(run_job, jobs, chunksize=1)
    for m in args.maps:
        grid = np.linspace(0, budgets[m], 201)
        curves = {
            v: np.array([r["_curve"] for r in rows if r["map"] == m and r["variant"] == v])
            for v in args.variants
        }
        plot_curves(
            curves,
            grid,
            out / f"{m}.png",
            title=f"tabular Q over the product, {m.replace('_', ' ')}, {args.seeds} seeds",
            center="median",
            threshold=0.9,
        )
    keys = [k for k in rows[0] if not k.startswith("_")]
    with open(out / "summary.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    lines = [
        "| map | variant | steps to 0.9, median (range) | episodes to 0.9 | CPU s to 0.9 "
        "| target | |",
        "|---|---|---|---|---|---|---|",
    ]
    for m in args.maps:
        budget, target = MAPS[m]
        for variant in args.variants:
            rs = [r for r in rows if r["map"] == m and r["variant"] == variant]
            steps = [r["steps_to_0.9"] for r in rs]
            epis = [r["episodes_to_0.9"] for r in rs]
            cpus = [r["cpu_s_to_0.9"] for r in rs]
            verdict = ""
            if target is not None:
                ok = all(s is not None and s <= target for s in steps) and all(
                    c is not None and c <= CPU_LIMIT_S for c in cpus
                )
                med = np.median([s if s is not None else np.inf for s in steps])
                verdict = "MET" if ok else ("MET (median)" if med <= target else "MISSED")
            lines.append(
                f"| {m} | {variant} | {fmt(steps)} | {fmt(epis, 1, '')} | "
                f"{fmt(cpus, 1, ' s', 1)} | {'' if target is None else f'≤ {target / 1e6:g}M'} "
                f"| {verdict} |"
            )
    (out / "table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
