"""Shared vs separate vs flat actor-critic networks on SapientinoCase, over a few seeds.

The seed paper's comparison (Sec. 4, Figs. 7-8): A2C with one expert network per automaton
state ("separate"), with shared layers and one output head per automaton state
("shared"), and here also the plain baseline that concatenates the one-hot automaton state
to the observation ("flat").  Every run is a :func:`ldlf.rl.training.train.train` call; the
script writes,
under ``--out``:

* ``runs/<kind>_seed<s>.csv`` -- with ``--keep-runs``, one row per episode
  (``rl.training.train.write_csv``);
* ``curves.csv`` -- the moving success rate (last ``--window`` episodes) of every run on a
  common step grid;
* ``summary.csv`` -- per kind: final success rate (mean, min, max over seeds), wall time;
* ``success_rate.png`` -- mean over seeds with a min-max band, per kind.

Runs go to ``--jobs`` worker processes (one torch thread each; ``--jobs 1`` runs them in
this process).  Example::

    python examples/train/compare_networks.py --map examples/maps/two_colors.txt \\
        --steps 300000 --seeds 0 1 2 --out examples/train/two_colors
"""

from __future__ import annotations

import argparse
import csv
import time
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]

from ldlf.rl.agents import A2CConfig, EpisodeRecord  # noqa: E402
from ldlf.rl.training.train import Args, plot_curves, success_curve, train, write_csv  # noqa: E402


def _run(job: tuple[Args, bool]) -> tuple[str, int, list[tuple[int, bool]], int, float, float]:
    """One training in a worker: (kind, seed, [(step, success)], steps, wall, final rate)."""
    args, keep_runs = job
    import torch

    torch.set_num_threads(1)
    start = time.perf_counter()
    assert args.out is not None
    res = train(replace(args, out=None))  # no model files
    if keep_runs:
        runs = Path(args.out) / "runs"
        runs.mkdir(exist_ok=True)
        write_csv(res.episodes, runs / f"{args.network}_seed{args.seed}.csv", args.window)
    eps = [(e.step, bool(e.success)) for e in res.episodes]
    return (
        args.network,
        args.seed,
        eps,
        res.steps,
        time.perf_counter() - start,
        res.success_rate(),
    )


Result = tuple[str, int, list[tuple[int, bool]], int, float, float]


def _first_reach(eps: list[tuple[int, bool]], window: int, level: float) -> int | None:
    """The first step at which the last ``window`` episodes reach ``level`` success."""
    ok = np.array([o for _, o in eps], dtype=np.float64)
    if ok.size < window:
        return None
    rate = np.convolve(ok, np.ones(window), "valid") / window  # episodes window-1 .. end
    hit = np.flatnonzero(rate >= level)
    return int(eps[hit[0] + window - 1][0]) if hit.size else None


def _summarise(results: list[Result], ns: argparse.Namespace, out: Path) -> None:
    """Write curves.csv, summary.csv and the PNG; print the summary."""
    grid = np.linspace(0, ns.steps, 61)
    kinds = [k for k in ns.kinds if any(r[0] == k for r in results)]
    curves: dict[str, list[np.ndarray]] = {k: [] for k in kinds}
    with open(out / "curves.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["kind", "seed", *[int(g) for g in grid]])
        for kind, seed, eps, *_ in results:
            recs = [EpisodeRecord(s, 0, 0.0, 0, ok, True) for s, ok in eps]
            c = success_curve(recs, grid, ns.window)
            curves[kind].append(c)
            w.writerow([kind, seed, *[f"{v:.4f}" for v in c]])
    with open(out / "summary.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "kind",
                "seeds",
                "steps",
                "final_success_mean",
                "final_success_min",
                "final_success_max",
                "runs_reaching_0.9",
                "steps_to_0.9",
                "wall_time_s_mean",
            ]
        )
        for kind in kinds:
            rs = [r for r in results if r[0] == kind]
            rates = np.array([r[5] for r in rs])
            reach = [_first_reach(r[2], ns.window, 0.9) for r in rs]
            hits = [x for x in reach if x is not None]
            w.writerow(
                [
                    kind,
                    len(rs),
                    ns.steps,
                    f"{rates.mean():.3f}",
                    f"{rates.min():.3f}",
                    f"{rates.max():.3f}",
                    len(hits),
                    " ".join(map(str, sorted(hits))),
                    f"{np.mean([r[4] for r in rs]):.1f}",
                ]
            )
            print(
                f"{kind:>8}: final success {rates.mean():.3f} (min {rates.min():.3f}, max "
                f"{rates.max():.3f}) over {len(rs)} seeds; {len(hits)} reached 0.9 at "
                f"steps {sorted(hits)}"
            )
    extra = (f", shaping {ns.shaping:g}" if ns.shaping else "") + (
        ", annealed lr" if ns.anneal_lr else ""
    )
    seeds = sorted({r[1] for r in results})
    why = plot_curves(
        {k: np.stack(v) for k, v in curves.items() if v},
        grid,
        out / "success_rate.png",
        title=f"A2C on {Path(ns.map).name}{extra}\nsuccess rate (last "
        f"{ns.window} episodes): mean, min-max over seeds {seeds}",
    )
    print(f"note: {why}" if why else f"wrote {out / 'success_rate.png'}")


def _load_runs(out: Path) -> list[Result]:
    """The results kept by an earlier ``--keep-runs`` run (for ``--replot``)."""
    results: list[Result] = []
    meta = list(csv.DictReader((out / "runs" / "meta.csv").read_text().splitlines()))
    for m in meta:
        rows = csv.DictReader(
            (out / "runs" / f"{m['kind']}_seed{m['seed']}.csv").read_text().splitlines()
        )
        eps = [(int(r["step"]), r["success"] == "1") for r in rows]
        results.append(
            (
                m["kind"],
                int(m["seed"]),
                eps,
                int(m["steps"]),
                float(m["wall_time_s"]),
                float(m["final_success"]),
            )
        )
    return results


def main(argv: list[str] | None = None) -> int:
    """Run the comparison (see the module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--map", default=str(ROOT / "examples/maps/two_colors.txt"))
    p.add_argument("--kinds", nargs="+", default=["shared", "separate", "flat"])
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    p.add_argument("--steps", type=int, default=300_000)
    p.add_argument("--num-envs", type=int, default=Args().num_envs)
    p.add_argument("--n-steps", type=int, default=A2CConfig().n_steps)
    p.add_argument("--lr", type=float, default=A2CConfig().learning_rate)
    p.add_argument("--gae-lambda", type=float, default=A2CConfig().gae_lambda)
    p.add_argument(
        "--anneal-lr",
        action="store_true",
        help="decay the learning rate linearly to 0 over each run",
    )
    p.add_argument(
        "--shaping",
        type=float,
        default=0.0,
        help="automaton-distance potential shaping scale (0: off)",
    )
    p.add_argument("--ent-coef", type=float, default=A2CConfig().ent_coef)
    p.add_argument("--max-episode-steps", type=int, default=Args().max_episode_steps)
    p.add_argument("--window", type=int, default=100)
    p.add_argument("--vector", default="batched", choices=["sync", "batched"])
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument(
        "--keep-runs",
        action="store_true",
        help="also write runs/<kind>_seed<s>.csv, one row per episode",
    )
    p.add_argument(
        "--replot",
        action="store_true",
        help="no training: rebuild the CSVs and the PNG from --out's runs/",
    )
    p.add_argument("--out", default=str(ROOT / "examples/train/two_colors"))
    ns = p.parse_args(argv)
    out = Path(ns.out)
    out.mkdir(parents=True, exist_ok=True)
    base = Args(
        map=ns.map,
        steps=ns.steps,
        num_envs=ns.num_envs,
        agent=A2CConfig(
            n_steps=ns.n_steps,
            learning_rate=ns.lr,
            gae_lambda=ns.gae_lambda,
            ent_coef=ns.ent_coef,
            anneal_lr=ns.anneal_lr,
        ),
        max_episode_steps=ns.max_episode_steps,
        window=ns.window,
        vector=ns.vector,
        shaping=ns.shaping,
        out=str(out),
    )
    if ns.replot:
        _summarise(_load_runs(out), ns, out)
        return 0
    jobs = [(replace(base, network=k, seed=s), ns.keep_runs) for k in ns.kinds for s in ns.seeds]
    start = time.perf_counter()
    results: list[Result] = []
    with ProcessPoolExecutor(max_workers=ns.jobs) if ns.jobs > 1 else nullcontext() as pool:
        for r in pool.map(_run, jobs) if pool is not None else map(_run, jobs):
            kind, seed, _, steps, wall, rate = r
            print(
                f"{kind:>8} seed {seed}: {steps} steps in {wall:6.1f}s, success rate over "
                f"the last {ns.window} episodes {rate:.3f}  "
                f"[{time.perf_counter() - start:.0f}s]",
                flush=True,
            )
            results.append(r)
    if ns.keep_runs:
        with open(out / "runs" / "meta.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["kind", "seed", "steps", "wall_time_s", "final_success"])
            for kind, seed, _, steps, wall, rate in results:
                w.writerow([kind, seed, steps, f"{wall:.1f}", f"{rate:.4f}"])
    _summarise(results, ns, out)
    print(f"total {time.perf_counter() - start:.0f}s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
