"""Steps to 0.9 success on the Sapientino maps with DQN over the product, with and without
counterfactual experience (CRM), with the tuned defaults of ``DQNConfig``.

Each (map, variant, seed) is one run, ``--jobs`` runs at a time (processes, ``nice``-d, one
torch thread).  A run stops at its map's step budget (the issue's: two colours 400k, three
1M, four 3M, five 10M), at ``--cpu-budget`` CPU seconds (the issue's 15 CPU-minutes), or
once the moving success rate (last 100 ε-greedy training episodes) has reached 0.9 and the
run has gone on for another ``--after`` of those steps (so that a collapse shows).  Every
finished run is written to ``<out>/runs/<map>_<variant>_<seed>.json``; the table
(``dqn_table.md``, printed) and the curves (``dqn_<map>.png``) are built from every run file
there, so runs made in several invocations add up (``--table-only`` rebuilds them).

Run: ``python examples/train/offpolicy_dqn.py --maps two_colors three_colors --seeds 5``;
with the count bonus (``DQNConfig.exploration``): ``--exploration count --beta 0.05 --out
examples/train/offpolicy/results/count_beta0.05``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import time
from pathlib import Path

import numpy as np

MAPS_DIR = Path(__file__).resolve().parents[1] / "maps"
#: the issue's step budget per map
BUDGETS = {
    "one_color": 200_000,
    "two_colors": 400_000,
    "three_colors": 1_000_000,
    "four_colors": 3_000_000,
    "five_colors": 10_000_000,
}
VARIANTS = {"crm": True, "plain": False}
GRID_POINTS = 201


def run(job: dict[str, object]) -> dict[str, object]:
    """One training run (in a worker process); returns its record."""
    os.nice(max(0, 10 - os.nice(0)))  # niceness 10 (os.nice adds: a worker runs several jobs)
    import torch

    torch.set_num_threads(1)
    from ldlf.rl.agents.dqn import DQN, DQNConfig, DQNProgress
    from ldlf.rl.agents.offpolicy import steps_to_threshold
    from ldlf.rl.envs import SapientinoVectorEnv, order_formula
    from ldlf.rl.labelers import IndexLabeler
    from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

    num_envs, steps = int(job["num_envs"]), int(job["steps"])  # type: ignore[call-overload]
    cpu_budget = float(job["cpu"])  # type: ignore[arg-type]
    base = SapientinoVectorEnv(num_envs, MAPS_DIR / f"{job['map']}.txt", max_episode_steps=400)
    env = VectorTemporalGoalWrapper(
        base, [(order_formula(base.colors), 1.0)], IndexLabeler("beep_color_index", base.map_colors)
    )
    cfg = DQNConfig(
        counterfactual=VARIANTS[str(job["variant"])],
        exploration=str(job["exploration"]),
        bonus_beta=float(job["beta"]),  # type: ignore[arg-type]
        **({} if job["gamma"] is None else {"gamma": float(job["gamma"])}),  # type: ignore[arg-type]
    )
    agent = DQN(env, cfg, seed=int(job["seed"]))  # type: ignore[call-overload]
    hit: dict[str, float] = {}
    after = float(job["after"])  # type: ignore[arg-type]

    def cb(a: DQN, p: DQNProgress) -> bool:
        if job["verbose"] and p.step % 50_000 < 5_000:
            print(
                f"  {job['map']} seed {job['seed']}: {p.step} steps, success {p.success_rate:.2f}"
                f", {p.cpu_seconds:.0f} CPU s",
                flush=True,
            )
        if "step" not in hit:
            n = steps_to_threshold(
                a.episodes, np.array([e.success for e in a.episodes], float), 0.9
            )
            if n is not None:
                hit["step"], hit["cpu"] = n, p.cpu_seconds
        if p.cpu_seconds > cpu_budget:
            return False
        return "step" not in hit or a.global_step < (1.0 + after) * hit["step"]

    progress = agent.learn(steps, cb, log_every=5_000)
    cpu = progress[-1].cpu_seconds if progress else 0.0
    eps = agent.episodes
    record = {
        **{k: job[k] for k in ("map", "variant", "seed", "num_envs", "steps")},
        "config": {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(cfg).items()},
        "steps_to_0.9": hit.get("step"),
        "cpu_s_to_0.9": None if "cpu" not in hit else round(hit["cpu"], 1),
        "steps_done": agent.global_step,
        "cpu_s": round(cpu, 1),
        "stopped_by": "cpu budget" if cpu > cpu_budget else "steps" if "step" not in hit else "0.9",
        "final_success": float(np.mean([e.success for e in eps[-100:]])) if eps else 0.0,
        "episode_steps": [e.step for e in eps],
        "episode_success": [int(e.success) for e in eps],
    }
    print(
        f"{job['map']} {job['variant']} seed {job['seed']}: 0.9 at {record['steps_to_0.9']} "
        f"({record['cpu_s_to_0.9']} CPU s), final {record['final_success']:.2f}, "
        f"{agent.global_step} steps, {record['cpu_s']} CPU s",
        flush=True,
    )
    return record


def _k(n: float) -> str:
    return f"{n / 1e6:.2f}M" if n >= 1e6 else f"{n / 1e3:.0f}k"


def table(out: Path) -> str:
    """The summary table over every run file under ``out/runs``; writes the PNG curves."""
    from ldlf.rl.agents.records import EpisodeRecord
    from ldlf.rl.training.train import plot_curves, success_curve

    records = [json.loads(p.read_text()) for p in sorted((out / "runs").glob("*.json"))]
    lines = [
        "| map | variant | reached 0.9 | steps to 0.9, median (range) | CPU s to 0.9, median "
        "(max) | final success, median (min–max) | budget |",
        "|---|---|--:|--:|--:|--:|---|",
    ]
    maps = [m for m in BUDGETS if any(r["map"] == m for r in records)]
    for m in maps:
        curves: dict[str, np.ndarray] = {}
        top = max(r["steps_done"] for r in records if r["map"] == m)
        grid = np.linspace(0, top, GRID_POINTS)
        for variant in VARIANTS:
            rs = sorted(
                (r for r in records if r["map"] == m and r["variant"] == variant),
                key=lambda r: r["seed"],
            )
            if not rs:
                continue
            hits = [r["steps_to_0.9"] for r in rs]
            got = sorted(float(h) for h in hits if h is not None)
            med = float(np.median([np.inf if h is None else float(h) for h in hits]))
            text = f"> {_k(rs[0]['steps'])}" if not np.isfinite(med) else _k(med)
            if got:
                text += f" ({_k(got[0])}–{_k(got[-1])}"
                missed = len(hits) - len(got)
                text += f"; {missed} never)" if missed else ")"
            cpus = [float(r["cpu_s_to_0.9"]) for r in rs if r["cpu_s_to_0.9"] is not None]
            ctext = f"{np.median(cpus):.0f} ({max(cpus):.0f})" if cpus else "–"
            fin = [float(r["final_success"]) for r in rs]
            ftext = f"{np.median(fin):.2f} ({min(fin):.2f}–{max(fin):.2f})"
            budget = f"{_k(rs[0]['steps'])} steps, {max(r['cpu_s'] for r in rs):.0f} CPU s max"
            lines.append(
                f"| {m.replace('_', ' ')} | dqn{'+crm' if variant == 'crm' else ''} | "
                f"{len(got)}/{len(rs)} | {text} | {ctext} | {ftext} | {budget} |"
            )
            ys = []
            for r in rs:
                eps = [
                    EpisodeRecord(s, 0, 0.0, 0, bool(ok), True)
                    for s, ok in zip(r["episode_steps"], r["episode_success"], strict=True)
                ]
                y = success_curve(eps, grid) if eps else np.full(len(grid), np.nan)
                ys.append(np.where(grid <= r["steps_done"], y, np.nan))
            curves[f"dqn{'+crm' if variant == 'crm' else ''}"] = np.array(ys)
        why = plot_curves(
            curves,
            grid,
            out / f"dqn_{m}.png",
            title=f"DQN over the product, {m.replace('_', ' ')} (curves end where runs stop)",
            center="median",
            threshold=0.9,
        )
        if why is not None:
            print(f"no curves for {m}: {why}")
    text = "\n".join(lines) + "\n"
    (out / "dqn_table.md").write_text(text)
    return text


def main() -> None:
    """Run the missing (map, variant, seed) runs, then print and write the table."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--maps", nargs="+", default=["two_colors"], choices=sorted(BUDGETS))
    ap.add_argument("--variants", nargs="+", default=["crm"], choices=sorted(VARIANTS))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--steps", type=int, default=None, help="step budget (default per map)")
    ap.add_argument("--cpu-budget", type=float, default=900.0, help="CPU seconds per run")
    ap.add_argument("--after", type=float, default=0.25, help="go on after 0.9 (fraction)")
    ap.add_argument("--num-envs", type=int, default=8)
    ap.add_argument(
        "--exploration", default="epsilon", choices=("epsilon", "count"), help="DQNConfig's"
    )
    ap.add_argument("--beta", type=float, default=0.05, help="DQNConfig.bonus_beta (count)")
    ap.add_argument("--gamma", type=float, default=None, help="DQNConfig.gamma (default its)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--table-only", action="store_true")
    ap.add_argument("--verbose", action="store_true", help="progress every 50k steps")
    ap.add_argument("--out", default="examples/train/offpolicy")
    args = ap.parse_args()
    out = Path(args.out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    jobs = [
        {
            "map": m,
            "variant": v,
            "seed": s,
            "steps": args.steps or BUDGETS[m],
            "cpu": args.cpu_budget,
            "after": args.after,
            "num_envs": args.num_envs,
            "exploration": args.exploration,
            "beta": args.beta,
            "gamma": args.gamma,
            "verbose": args.verbose,
        }
        for m in args.maps
        for v in args.variants
        for s in range(args.first_seed, args.first_seed + args.seeds)
    ]
    todo = [] if args.table_only else jobs
    t0 = time.time()
    with mp.get_context("spawn").Pool(max(1, args.jobs)) as pool:
        for rec in pool.imap_unordered(run, todo):
            name = f"{rec['map']}_{rec['variant']}_{rec['seed']}.json"
            (out / "runs" / name).write_text(json.dumps(rec) + "\n")
    print(table(out), end="")
    if todo:
        print(f"({len(todo)} runs, {time.time() - t0:.0f} s wall)")


if __name__ == "__main__":
    main()
