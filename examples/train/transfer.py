"""Transfer (seed paper, Sec. 4, Figs. 9-12): start a harder map from a two-colour model.

Trains one network on ``examples/maps/two_colors.txt``, then trains on each target map
(default: the map with a wall, and the map with another start) twice per seed: from
scratch, and from the base model's weights (``Args.init_from``).  Writes, under ``--out``:
``base_model.pt``, ``transfer_curves.csv`` (moving success rate of every run on a step
grid), ``transfer_summary.csv`` (first step at which the last ``--window`` episodes reach
0.9 success, final success) and ``transfer.png``.  Example::

    python examples/train/transfer.py --network separate --steps 1000000 --seeds 0 1
"""

from __future__ import annotations

import argparse
import csv
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]

from ldlf.rl.agents import A2CConfig, EpisodeRecord  # noqa: E402
from ldlf.rl.training.train import Args, TrainResult, plot_curves, success_curve, train  # noqa: E402


def _first_reach(eps: list[EpisodeRecord], window: int, level: float) -> int | None:
    ok = np.array([bool(e.success) for e in eps], dtype=np.float64)
    if ok.size < window:
        return None
    hit = np.flatnonzero(np.convolve(ok, np.ones(window), "valid") / window >= level)
    return int(eps[hit[0] + window - 1].step) if hit.size else None


def main(argv: list[str] | None = None) -> int:
    """Run the transfer comparison (see the module docstring)."""
    import torch

    torch.set_num_threads(1)
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--network", default="separate", choices=["shared", "separate", "flat"])
    p.add_argument("--base-steps", type=int, default=1_500_000)
    p.add_argument("--steps", type=int, default=1_000_000, help="steps per target run")
    p.add_argument(
        "--targets",
        nargs="+",
        default=[
            str(ROOT / "examples/maps/two_colors_wall.txt"),
            str(ROOT / "examples/maps/two_colors_start.txt"),
        ],
    )
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    p.add_argument("--anneal-lr", action="store_true")
    p.add_argument("--num-envs", type=int, default=128)
    p.add_argument("--window", type=int, default=100)
    p.add_argument("--vector", default="batched", choices=["sync", "batched"])
    p.add_argument("--out", default=str(ROOT / "examples/train/transfer"))
    ns = p.parse_args(argv)
    out = Path(ns.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    common = Args(
        network=ns.network,
        num_envs=ns.num_envs,
        window=ns.window,
        vector=ns.vector,
        agent=A2CConfig(anneal_lr=ns.anneal_lr),
    )
    base = train(
        replace(
            common,
            map=str(ROOT / "examples/maps/two_colors.txt"),
            steps=ns.base_steps,
            seed=0,
        )
    )
    model = out / "base_model.pt"
    torch.save(base.network.state_dict(), model)
    print(
        f"base {ns.network} on two_colors.txt: {base.steps} steps, success "
        f"{base.success_rate():.2f}  [{time.perf_counter() - start:.0f}s]",
        flush=True,
    )
    grid = np.linspace(0, ns.steps, 41)
    runs: list[tuple[str, str, int, TrainResult]] = []
    for target in ns.targets:
        for seed in ns.seeds:
            for how, init in (("scratch", None), ("transfer", str(model))):
                res = train(replace(common, map=target, steps=ns.steps, seed=seed, init_from=init))
                runs.append((Path(target).stem, how, seed, res))
                print(
                    f"{Path(target).stem:>18} {how:>8} seed {seed}: success "
                    f"{res.success_rate():.2f}, reached 0.9 at "
                    f"{_first_reach(res.episodes, ns.window, 0.9)}  "
                    f"[{time.perf_counter() - start:.0f}s]",
                    flush=True,
                )
    with open(out / "transfer_curves.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["map", "start", "seed", *[int(g) for g in grid]])
        for m, how, seed, res in runs:
            w.writerow(
                [m, how, seed, *[f"{v:.4f}" for v in success_curve(res.episodes, grid, ns.window)]]
            )
    with open(out / "transfer_summary.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["map", "start", "seed", "steps_to_0.9", "final_success", "wall_time_s"])
        for m, how, seed, res in runs:
            w.writerow(
                [
                    m,
                    how,
                    seed,
                    _first_reach(res.episodes, ns.window, 0.9) or "",
                    f"{res.success_rate():.3f}",
                    f"{res.wall_time:.1f}",
                ]
            )
    curves = {
        f"{m} {how}": np.stack(
            [
                success_curve(r.episodes, grid, ns.window)
                for m2, h2, _, r in runs
                if (m2, h2) == (m, how)
            ]
        )
        for m, how in dict.fromkeys((m, how) for m, how, _, _ in runs)
    }
    why = plot_curves(
        curves,
        grid,
        out / "transfer.png",
        title=f"A2C {ns.network}: from scratch vs from the two-colour model\n"
        f"success rate (last {ns.window} episodes), seeds {ns.seeds}",
    )
    print(f"note: {why}" if why else f"wrote {out / 'transfer.png'}")
    print(f"total {time.perf_counter() - start:.0f}s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
