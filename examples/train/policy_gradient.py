"""Steps to 0.9 success on Sapientino: our A2C/PPO (± counterfactual critics, ± shaping)
beside stock Stable-Baselines3 A2C and PPO with their defaults, in one run.

Every run trains until the success rate over the last 100 finished episodes first reaches
0.9 (then it stops: the figure is that step count) or until the budget is spent (then the
figure is "not reached").  Success means the goal automaton accepted at the episode's end.
The table gives, per variant and map, the median steps-to-0.9 over the seeds and their
range, counting a run that did not get there as "> budget" (so a median of "> budget" says
that half or more of the seeds missed).

Variants (names as in the table):

* ``a2c``, ``ppo`` -- ``ldlf train --algo a2c|ppo`` with the defaults of
  :mod:`ldlf.rl.training.config` (shared network, 128 batched environments);
* ``+cf`` -- ``--counterfactual``: every head's critic also learns from the counterfactual
  transitions;
* ``+prog`` -- ``--shaping 1 --shaping-kind progress``; ``+pot`` -- ``--shaping 1`` (the
  potential, which a sink takes back);
* ``sb3-a2c``, ``sb3-ppo`` -- ``stable_baselines3.A2C/PPO("MultiInputPolicy", env)`` with
  SB3's defaults on 16 ``TemporalGoalWrapper(SapientinoCase)`` environments (the issue's
  setting: 16 envs × 5 steps, lr 7e-4 for A2C; 16 × 2048 steps, 10 epochs for PPO).

Writes ``OUT/summary.csv`` (one row per run), ``OUT/curves.csv`` and ``OUT/<map>.png``
(moving success against steps: mean over seeds, band from min to max; a run
that stopped at 0.9 is held at its last value), and prints the
table.  Every run uses one torch thread; ``--jobs`` runs go in parallel processes.

Example (a smoke run)::

    python examples/train/policy_gradient.py --maps two_colors --variants a2c sb3-a2c \
        --seeds 0 --budget 2000 --out out/pg
"""

from __future__ import annotations

import argparse
import csv
import os
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
LEVEL, WINDOW = 0.9, 100

#: our variants: (algo, counterfactual, shaping kind or None)
OURS: dict[str, tuple[str, bool, str | None]] = {
    "a2c": ("a2c", False, None),
    "a2c+cf": ("a2c", True, None),
    "a2c+prog": ("a2c", False, "progress"),
    "a2c+pot": ("a2c", False, "potential"),
    "a2c+cf+prog": ("a2c", True, "progress"),
    "ppo": ("ppo", False, None),
    "ppo+cf": ("ppo", True, None),
    "ppo+prog": ("ppo", False, "progress"),
    "ppo+pot": ("ppo", False, "potential"),
    "ppo+cf+prog": ("ppo", True, "progress"),
}
SB3 = ("sb3-a2c", "sb3-ppo")
VARIANTS = (*OURS, *SB3)


class Tracker:
    """Episode outcomes in order; the step where the moving success first reached LEVEL."""

    def __init__(self) -> None:
        self.steps: list[int] = []
        self.success: list[bool] = []
        self.reached: int | None = None

    def add(self, step: int, ok: bool) -> None:
        self.steps.append(step)
        self.success.append(ok)
        full = len(self.success) >= WINDOW
        if self.reached is None and full and np.mean(self.success[-WINDOW:]) >= LEVEL:
            self.reached = step


def _run_ours(variant: str, map_file: str, seed: int, budget: int) -> Tracker:
    from ldlf.rl.training.config import ALGORITHMS, Args

    algo, cf, shaping = OURS[variant]
    config = ALGORITHMS[algo].config(counterfactual=cf)
    args = Args(
        map=map_file,
        seed=seed,
        steps=budget,
        agent=config,
        shaping=1.0 if shaping else 0.0,
        shaping_kind=shaping or "potential",
    )
    from ldlf.rl.training.train import train

    tracker = Tracker()

    def stop(agent: Any, stats: Any) -> bool:
        for e in stats.episodes:
            tracker.add(e.step, bool(e.success))
        return tracker.reached is None

    train(replace(args), stop)
    return tracker


def _run_sb3(variant: str, map_file: str, seed: int, budget: int) -> Tracker:
    import gymnasium as gym
    from stable_baselines3 import A2C, PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env

    from ldlf import rl
    from ldlf.rl.envs import ENV_ID, SapientinoLabeler
    from ldlf.rl.envs.sapientino import order_formula, resolve_map

    colors = list(resolve_map(map_file).colors)

    def make() -> gym.Env:
        base = gym.make(ENV_ID, map_file=map_file, colors=colors, max_episode_steps=400)
        return rl.TemporalGoalWrapper(base, [(order_formula(colors), 1.0)], SapientinoLabeler())

    envs = make_vec_env(make, n_envs=16, seed=seed)
    tracker = Tracker()

    class Stop(BaseCallback):
        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"], strict=True):
                if done:
                    tracker.add(self.num_timesteps, bool(np.all(info["satisfied"])))
            return tracker.reached is None

    cls = A2C if variant == "sb3-a2c" else PPO
    model = cls("MultiInputPolicy", envs, seed=seed, device="cpu")
    model.learn(total_timesteps=budget, callback=Stop())
    return tracker


def _job(job: tuple[str, str, int, int]) -> dict[str, Any]:
    variant, map_file, seed, budget = job
    import torch

    torch.set_num_threads(1)
    start = time.process_time()
    run = _run_sb3 if variant in SB3 else _run_ours
    tracker = run(variant, map_file, seed, budget)
    return {
        "variant": variant,
        "map": Path(map_file).stem,
        "seed": seed,
        "budget": budget,
        "steps_to_0.9": tracker.reached,
        "cpu_s": round(time.process_time() - start, 1),
        "episodes": len(tracker.steps),
        "final_success": float(np.mean(tracker.success[-WINDOW:])) if tracker.success else 0.0,
        "ep_steps": tracker.steps,
        "ep_success": tracker.success,
    }


def _finals(runs: Sequence[dict[str, Any]]) -> tuple[float, float, float]:
    """Median, min and max over runs of the success rate of each run's last 100 episodes."""
    f = [float(np.mean(r["ep_success"][-WINDOW:])) if r["ep_success"] else 0.0 for r in runs]
    return float(np.median(f)), min(f), max(f)


def _fmt(steps: float) -> str:
    return f"{steps / 1e3:.0f}k" if steps < 1e6 else f"{steps / 1e6:.2f}M"


def summarise(rows: Sequence[dict[str, Any]]) -> list[dict[str, str]]:
    """Median and range of steps-to-0.9 per (map, variant); misses count as > budget."""
    out = []
    keys = sorted(
        {(r["map"], r["variant"]) for r in rows}, key=lambda k: (k[0], VARIANTS.index(k[1]))
    )
    for m, v in keys:
        runs = [r for r in rows if r["map"] == m and r["variant"] == v]
        budget = max(r["budget"] for r in runs)
        vals = np.array(
            [r["steps_to_0.9"] if r["steps_to_0.9"] is not None else np.inf for r in runs]
        )
        med = float(np.median(vals))
        hit = int(np.isfinite(vals).sum())
        lo, hi = float(vals.min()), float(vals.max())
        out.append(
            {
                "map": m,
                "variant": v,
                "seeds": str(len(runs)),
                "reached": f"{hit}/{len(runs)}",
                "median": _fmt(med) if np.isfinite(med) else f"> {_fmt(budget)}",
                "range": (
                    f"{_fmt(lo)}-{_fmt(hi)}"
                    if np.isfinite(hi)
                    else (f"{_fmt(lo)}-(> {_fmt(budget)})" if np.isfinite(lo) else "-")
                ),
                "cpu_min": f"{np.median([r['cpu_s'] for r in runs]) / 60:.1f}",
                "final": "{:.2f} ({:.2f}-{:.2f})".format(*_finals(runs)),
            }
        )
    return out


def _curves(rows: Sequence[dict[str, Any]], out: Path) -> None:
    from ldlf.rl.agents import EpisodeRecord
    from ldlf.rl.training.train import plot_curves, success_curve

    with open(out / "curves.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["map", "variant", "seed", "step", "success_rate_100"])
        for m in sorted({r["map"] for r in rows}):
            budget = max(r["budget"] for r in rows if r["map"] == m)
            grid = np.linspace(0, budget, 81)
            curves: dict[str, np.ndarray] = {}
            for v in VARIANTS:
                runs = [r for r in rows if r["map"] == m and r["variant"] == v]
                if not runs:
                    continue
                ys = []
                for r in runs:
                    eps = [
                        EpisodeRecord(s, 0, 0.0, 0, ok, True)
                        for s, ok in zip(r["ep_steps"], r["ep_success"], strict=True)
                    ]
                    y = success_curve(eps, grid, WINDOW)
                    # a run stopped at 0.9: hold its last value to the end of the grid
                    last = r["ep_steps"][-1] if r["ep_steps"] else 0
                    if r["steps_to_0.9"] is not None:
                        y = np.where(grid > last, y[np.searchsorted(grid, last) - 1], y)
                    ys.append(y)
                    for g, val in zip(grid, y, strict=True):
                        w.writerow([m, v, r["seed"], int(g), "" if np.isnan(val) else f"{val:.3f}"])
                curves[v] = np.array(ys)
            plot_curves(
                curves,
                grid,
                out / f"{m}.png",
                title=f"{m}: moving success (100 episodes), runs stop at 0.9",
            )


def main(argv: Sequence[str] | None = None) -> int:
    """Run the comparison (see the module docstring); 0 on success."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--maps", nargs="+", default=["two_colors", "three_colors"])
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    p.add_argument(
        "--budget",
        nargs="+",
        type=int,
        default=[600_000, 1_500_000],
        help="step budget per map (one value for all, or one per map)",
    )
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--out", default=str(ROOT / "examples/train/policy_gradient"))
    p.add_argument(
        "--tables-from",
        nargs="+",
        metavar="DIR",
        help="no training: rebuild the table and curves in --out from these runs' folders",
    )
    ns = p.parse_args(argv)
    out = Path(ns.out)
    out.mkdir(parents=True, exist_ok=True)
    if ns.tables_from:
        rows = [r for d in ns.tables_from for r in _load_runs(Path(d))]
        _report(rows, out)
        return 0
    budgets = ns.budget * len(ns.maps) if len(ns.budget) == 1 else ns.budget
    if len(budgets) != len(ns.maps):
        p.error("expected one --budget, or one per map")
    jobs = [
        (v, str(ROOT / "examples/maps" / f"{m}.txt"), s, b)
        for m, b in zip(ns.maps, budgets, strict=True)
        for s in ns.seeds
        for v in ns.variants
    ]
    rows: list[dict[str, Any]] = []
    fields = [
        "variant",
        "map",
        "seed",
        "budget",
        "steps_to_0.9",
        "cpu_s",
        "episodes",
        "final_success",
    ]
    with open(out / "summary.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        pool_cm = ProcessPoolExecutor(max_workers=ns.jobs) if ns.jobs > 1 else nullcontext()
        with pool_cm as pool:
            results = pool.map(_job, jobs) if pool is not None else map(_job, jobs)
            for r in results:
                rows.append(r)
                w.writerow(r)
                fh.flush()
                _save_run(r, out)
                print(
                    f"{r['map']:>12} {r['variant']:>12} seed {r['seed']}: steps to 0.9 "
                    f"{r['steps_to_0.9']}, final {r['final_success']:.2f}, {r['cpu_s']:.0f} CPU s",
                    flush=True,
                )
    _report(rows, out)
    return 0


def _save_run(r: dict[str, Any], out: Path) -> None:
    """``OUT/runs/<map>_<variant>_seed<s>.csv``: the run's settings line, then its episodes."""
    runs = out / "runs"
    runs.mkdir(exist_ok=True)
    with open(runs / f"{r['map']}_{r['variant']}_seed{r['seed']}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([r["variant"], r["map"], r["seed"], r["budget"], r["steps_to_0.9"], r["cpu_s"]])
        w.writerows(zip(r["ep_steps"], map(int, r["ep_success"]), strict=True))


def _load_runs(folder: Path) -> list[dict[str, Any]]:
    rows = []
    for path in sorted((folder / "runs").glob("*.csv")):
        lines = list(csv.reader(path.read_text().splitlines()))
        variant, m, seed, budget, reached, cpu = lines[0]
        eps = [(int(a), b == "1") for a, b in lines[1:]]
        rows.append(
            {
                "variant": variant,
                "map": m,
                "seed": int(seed),
                "budget": int(budget),
                "steps_to_0.9": int(reached) if reached else None,
                "cpu_s": float(cpu),
                "ep_steps": [a for a, _ in eps],
                "ep_success": [b for _, b in eps],
            }
        )
    return rows


def _report(rows: Sequence[dict[str, Any]], out: Path) -> None:
    table = summarise(rows)
    with open(out / "table.md", "w") as fh:
        fh.write(
            "| map | variant | seeds reaching 0.9 | median steps to 0.9 | range | "
            "success at the end (median, min-max) | CPU min/run |\n"
        )
        fh.write("|---|---|---|---|---|---|---|\n")
        for t in table:
            fh.write(
                f"| {t['map']} | {t['variant']} | {t['reached']} | {t['median']} | "
                f"{t['range']} | {t['final']} | {t['cpu_min']} |\n"
            )
    print((out / "table.md").read_text())
    _curves(rows, out)


if __name__ == "__main__":
    os.nice(5)
    raise SystemExit(main())
