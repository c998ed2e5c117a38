"""SAC with and without counterfactual experience (CRM) on the Box-action point task.

The task: ``PointRegions(continuous=True)`` (a point in the unit square, velocity actions in
``[-1, 1]^2``), goal ``abc.ltlf`` (a, then b, then c, never the hazard), 200-step episodes.
Each (variant, seed) run trains :class:`~ldlf.rl.agents.sac.SAC` and every ``--eval-every``
environment steps measures the *greedy* success rate (deterministic actions: the squashed
mean of the actor's head) on a separate evaluation product (``--eval-envs`` episodes, its
own seed); a run stops at the first evaluation reaching ``--threshold`` or at its budget.

Writes ``results/sac_point_evals.csv`` (one row per evaluation) and
``results/sac_point.json`` (per run: steps to the threshold or None, CPU seconds; per
variant: median and IQR over the runs that reached it, how many did).

Run: ``nice -n 10 python examples/point/sac_point.py --seeds 0 1 2``.
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from ldlf.rl.agents.offpolicy import greedy_success
from ldlf.rl.agents.sac import SAC, SACConfig
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
#: the goal: a, then b, then c, never the hazard
SPEC = HERE / "abc.ltlf"
VARIANTS = {"crm": True, "plain": False}


def _point_module() -> Any:
    """``point.py`` next to this script (the user's environment, not part of ldlf)."""
    spec = importlib.util.spec_from_file_location("point", HERE / "point.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


point = _point_module()


class RegionLabeler:
    """The batched form of ``point.labeler``: row ``i`` holds the regions point ``i`` is in.

    The off-policy learners read the letters of a
    :class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper`, whose labeler returns a
    boolean matrix ``[num_envs, len(atoms)]``; the disks are ``point.REGIONS``.
    """

    def __init__(self) -> None:
        """One column per region."""
        self.atoms: tuple[str, ...] = tuple(point.REGIONS)
        r = np.array([point.REGIONS[a] for a in self.atoms], dtype=np.float64)
        self._centres, self._radii2 = r[:, :2], r[:, 2] ** 2

    def __call__(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        """``[num_envs, len(atoms)]`` from the observations' ``(x, y)``."""
        xy = np.asarray(obs, dtype=np.float64).reshape(-1, 2)
        d2 = ((xy[:, None, :] - self._centres[None, :, :]) ** 2).sum(axis=2)
        return d2 <= self._radii2[None, :]


def make_point_task(
    num_envs: int, *, continuous: bool = True, max_episode_steps: int = 200
) -> VectorTemporalGoalWrapper:
    """The product of ``num_envs`` time-limited point environments with ``abc.ltlf``."""

    def make() -> gym.Env[Any, Any]:
        return gym.wrappers.TimeLimit(point.PointRegions(continuous=continuous), max_episode_steps)

    base = gym.vector.SyncVectorEnv([make] * num_envs)
    return VectorTemporalGoalWrapper(base, str(SPEC), RegionLabeler())


def run(variant: str, seed: int, budget: int, a: argparse.Namespace) -> dict[str, object]:
    """One training run; its evaluations and steps to the threshold."""
    env = make_point_task(a.num_envs, max_episode_steps=a.max_episode_steps)
    evals = make_point_task(a.eval_envs, max_episode_steps=a.max_episode_steps)
    cfg = SACConfig(
        counterfactual=VARIANTS[variant],
        batch_size=a.batch_size,
        train_freq=a.train_freq,
        learning_rate=a.learning_rate,
        learning_starts=a.learning_starts,
    )
    # episodes start outside every region: the unlabelled letter
    agent = SAC(env, cfg, hidden=tuple(a.hidden), seed=seed, start_letters=[0])
    rows: list[dict[str, object]] = []

    def evaluate(ag: SAC, p: object) -> bool:
        rate = greedy_success(
            lambda x, h: ag.act(x, h, deterministic=True), ag.product, evals, seed=10_000 + seed
        )
        rows.append(
            {
                "variant": variant,
                "seed": seed,
                "step": ag.global_step,
                "greedy_success": rate,
                "train_success": ag.success_rate(),
                "alpha": round(ag.alpha, 5),
                "cpu_s": round(time.process_time() - cpu0, 1),
            }
        )
        print(rows[-1], flush=True)
        return rate < a.threshold

    cpu0 = time.process_time()
    agent.learn(budget, evaluate, log_every=a.eval_every)
    hit = next((r["step"] for r in rows if float(r["greedy_success"]) >= a.threshold), None)  # type: ignore[arg-type]
    env.close()
    evals.close()
    return {
        "variant": variant,
        "seed": seed,
        "budget": budget,
        "steps_to_threshold": hit,
        "final_greedy_success": rows[-1]["greedy_success"] if rows else None,
        "cpu_seconds": round(time.process_time() - cpu0, 1),
        "evals": rows,
    }


def summary(runs: list[dict[str, object]]) -> dict[str, object]:
    """Median and IQR of the steps to the threshold, per variant."""
    out: dict[str, object] = {}
    for v in VARIANTS:
        mine = [r for r in runs if r["variant"] == v]
        hits = [int(r["steps_to_threshold"]) for r in mine if r["steps_to_threshold"] is not None]  # type: ignore[call-overload]
        out[v] = {
            "runs": len(mine),
            "reached": len(hits),
            "median": float(np.median(hits)) if hits else None,
            "iqr": [float(np.percentile(hits, 25)), float(np.percentile(hits, 75))] if hits else None,
            "budgets": sorted({int(r["budget"]) for r in mine}),  # type: ignore[call-overload]
        }
    return out


def main() -> None:
    """Run the variants and seeds, one at a time; write the CSV and the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    p.add_argument("--budget", type=int, default=300_000, help="steps per run (CRM)")
    p.add_argument("--plain-budget", type=int, default=None, help="steps per run without CRM")
    p.add_argument("--num-envs", type=int, default=4)
    p.add_argument("--eval-envs", type=int, default=50)
    p.add_argument("--eval-every", type=int, default=5_000)
    p.add_argument("--threshold", type=float, default=0.9)
    p.add_argument("--max-episode-steps", type=int, default=200)
    p.add_argument("--batch-size", type=int, default=64)
    p.add_argument("--train-freq", type=int, default=4)
    p.add_argument("--learning-rate", type=float, default=1e-3)
    p.add_argument("--learning-starts", type=int, default=1_000)
    p.add_argument("--hidden", type=int, nargs="+", default=[64, 64])
    p.add_argument("--out", type=Path, default=RESULTS)
    a = p.parse_args()
    torch.set_num_threads(1)
    a.out.mkdir(parents=True, exist_ok=True)
    path = a.out / "sac_point.json"
    runs: list[dict[str, object]] = json.loads(path.read_text())["runs"] if path.exists() else []
    for seed in a.seeds:
        for v in a.variants:
            budget = a.budget if v == "crm" or a.plain_budget is None else a.plain_budget
            runs = [r for r in runs if (r["variant"], r["seed"]) != (v, seed)]
            runs.append(run(v, seed, budget, a))
            settings = {k: (str(x) if isinstance(x, Path) else x) for k, x in vars(a).items()}
            record = {"settings": settings, "summary": summary(runs), "runs": runs}
            tmp = path.with_suffix(".tmp")
            tmp.write_text(json.dumps(record, indent=1) + "\n")
            tmp.replace(path)
            with open(a.out / "sac_point_evals.csv", "w", newline="") as fh:
                w = csv.DictWriter(fh, fieldnames=list(runs[0]["evals"][0]))  # type: ignore[index]
                w.writeheader()
                for r in runs:
                    w.writerows(r["evals"])  # type: ignore[arg-type]
    print(json.dumps(summary(runs), indent=1))


if __name__ == "__main__":
    main()
