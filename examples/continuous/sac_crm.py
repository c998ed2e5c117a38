"""SAC with and without counterfactual experience (CRM) on Box-action tasks: steps to 0.9.

Two tasks (``--task``):

* ``point`` -- ``examples/point/point.py``'s ``PointRegions(continuous=True)`` (a point in
  the unit square, velocity actions in ``[-1, 1]^2``), goal ``examples/point/abc.ltlf``
  (a, then b, then c, never the hazard), 200-step episodes;
* ``pointmaze`` -- gymnasium-robotics' ``PointMaze_UMaze-v3`` (MuJoCo, the ``robotics``
  extra) as ``examples/pointmaze/pointmaze.py`` sets it up, goal
  ``examples/pointmaze/reach_a_then_b.ltlf`` (a, then b, never c), 300-step episodes.

Each (variant, seed) run trains :class:`~ldlf.rl.agents.sac.SAC` and every ``--eval-every``
environment steps measures the *greedy* success rate (deterministic actions: the squashed
mean of the actor's head) on a separate evaluation product (``--eval-envs`` episodes, its
own seed); a run stops at the first evaluation reaching ``--threshold`` or at its budget.
Runs go one at a time in this process (``nice`` it; one torch thread).

Writes ``examples/<task>/results/sac_<task>_evals.csv`` (one row per evaluation) and
``sac_<task>.json`` (per run: steps to the threshold or None, CPU seconds; per variant:
median and IQR over the runs that reached it, how many did); runs already in the JSON are
kept (a run of the same variant and seed is replaced).

Run: ``nice -n 10 python examples/continuous/sac_crm.py --task point --seeds 0 1 2``.
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from ldlf.rl.agents.offpolicy import greedy_success
from ldlf.rl.agents.sac import SAC, SACConfig
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

EXAMPLES = Path(__file__).resolve().parents[1]
VARIANTS = {"crm": True, "plain": False}
#: per task: episode length, the letter episodes start on (None: any)
TASKS: dict[str, dict[str, Any]] = {
    "point": {"max_episode_steps": 200, "start_letters": [0]},
    "pointmaze": {"max_episode_steps": 300, "start_letters": [0]},
}


def load_example(relative: str) -> Any:
    """The example module ``examples/<relative>`` (the user's code, not part of ldlf)."""
    path = EXAMPLES / relative
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class PointLabeler:
    """The batched form of ``point.labeler``: row ``i`` holds the regions point ``i`` is in.

    The off-policy learners read the letters of a
    :class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper`, whose labeler returns a
    boolean matrix ``[num_envs, len(atoms)]``; the disks are ``point.REGIONS``.
    """

    def __init__(self, regions: dict[str, tuple[float, float, float]]) -> None:
        """One column per region disk ``(centre x, centre y, radius)``."""
        self.atoms: tuple[str, ...] = tuple(regions)
        r = np.array([regions[a] for a in self.atoms], dtype=np.float64)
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
    point = load_example("point/point.py")

    def make() -> gym.Env[Any, Any]:
        return gym.wrappers.TimeLimit(point.PointRegions(continuous=continuous), max_episode_steps)

    base = gym.vector.SyncVectorEnv([make] * num_envs)
    spec = EXAMPLES / "point" / "abc.ltlf"
    return VectorTemporalGoalWrapper(base, str(spec), PointLabeler(point.REGIONS))


def make_task(task: str, num_envs: int) -> VectorTemporalGoalWrapper:
    """The batched product of ``task`` with ``num_envs`` sub-environments."""
    steps = int(TASKS[task]["max_episode_steps"])
    if task == "point":
        return make_point_task(num_envs, max_episode_steps=steps)
    maze: Any = load_example("pointmaze/pointmaze.py").make_task(num_envs, steps)
    return maze


def run(
    variant: str,
    seed: int,
    budget: int,
    a: argparse.Namespace,
    saved: Callable[[dict[str, object]], None],
) -> dict[str, object]:
    """One training run; its evaluations and steps to the threshold.

    ``saved(record)`` after every evaluation, with the run so far (``"finished": False``), so
    that an interrupted run still has its evaluations on disk.
    """
    env, evals = make_task(a.task, a.num_envs), make_task(a.task, a.eval_envs)
    cfg = SACConfig(
        gamma=a.gamma,
        counterfactual=VARIANTS[variant],
        batch_size=a.batch_size,
        train_freq=a.train_freq,
        learning_rate=a.learning_rate,
        learning_starts=a.learning_starts,
    )
    # episodes start outside every region: the unlabelled letter
    start = TASKS[a.task]["start_letters"]
    agent = SAC(env, cfg, hidden=tuple(a.hidden), seed=seed, start_letters=start)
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
        saved(record(finished=False))
        return rate < a.threshold

    def record(finished: bool) -> dict[str, object]:
        hit = next((r["step"] for r in rows if float(r["greedy_success"]) >= a.threshold), None)  # type: ignore[arg-type]
        return {
            "variant": variant,
            "seed": seed,
            "budget": budget,
            "finished": finished,
            "steps_to_threshold": hit,
            "steps_run": agent.global_step,
            "final_greedy_success": rows[-1]["greedy_success"] if rows else None,
            "cpu_seconds": round(time.process_time() - cpu0, 1),
            "evals": rows,
        }

    cpu0 = time.process_time()
    agent.learn(budget, evaluate, log_every=a.eval_every)
    env.close()
    evals.close()
    return record(finished=True)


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
            "iqr": [float(np.percentile(hits, 25)), float(np.percentile(hits, 75))]
            if hits
            else None,
            "budgets": sorted({int(r["budget"]) for r in mine}),  # type: ignore[call-overload]
        }
    # per seed: plain steps / CRM steps ("at least" when the run without CRM never got there)
    ratios: dict[str, str] = {}
    for seed in sorted({int(r["seed"]) for r in runs}):  # type: ignore[call-overload]
        got = {r["variant"]: r for r in runs if r["seed"] == seed}
        crm, plain = got.get("crm"), got.get("plain")
        if crm is None or plain is None or crm["steps_to_threshold"] is None:
            continue
        c = int(crm["steps_to_threshold"])  # type: ignore[call-overload]
        if plain["steps_to_threshold"] is None:  # not reached in the steps it ran
            ran = int(plain.get("steps_run", plain["budget"]))  # type: ignore[call-overload]
            ratios[str(seed)] = f">= {ran / c:.2f}"
        else:
            ratios[str(seed)] = f"{int(plain['steps_to_threshold']) / c:.2f}"  # type: ignore[call-overload]
    out["plain_over_crm_steps"] = ratios
    return out


def main() -> None:
    """Run the variants and seeds, one at a time; write the CSV and the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", choices=list(TASKS), default="point")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    p.add_argument("--budget", type=int, default=300_000, help="steps per run (CRM)")
    p.add_argument("--plain-budget", type=int, default=None, help="steps per run without CRM")
    p.add_argument(
        "--plain-factor",
        type=float,
        default=None,
        help="stop a run without CRM at this many times the steps its seed's CRM run took "
        "(enough to tell whether CRM needs FACTOR x fewer steps)",
    )
    p.add_argument("--skip-done", action="store_true", help="keep the runs already recorded")
    p.add_argument("--num-envs", type=int, default=4)
    p.add_argument("--eval-envs", type=int, default=50)
    p.add_argument("--eval-every", type=int, default=5_000)
    p.add_argument("--threshold", type=float, default=0.9)
    p.add_argument("--batch-size", type=int, default=64)
    p.add_argument("--train-freq", type=int, default=4)
    p.add_argument("--gamma", type=float, default=SACConfig().gamma)
    p.add_argument("--learning-rate", type=float, default=1e-3)
    p.add_argument("--learning-starts", type=int, default=5_000)
    p.add_argument("--hidden", type=int, nargs="+", default=[64, 64])
    p.add_argument("--out", type=Path, default=None, help="default: examples/<task>/results")
    a = p.parse_args()
    torch.set_num_threads(1)
    out = EXAMPLES / a.task / "results" if a.out is None else a.out
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"sac_{a.task}.json"
    runs: list[dict[str, object]] = json.loads(path.read_text())["runs"] if path.exists() else []
    settings = {k: (str(x) if isinstance(x, Path) else x) for k, x in vars(a).items()}

    def write(done: list[dict[str, object]]) -> None:
        doc = {"settings": settings, "summary": summary(done), "runs": done}
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(doc, indent=1) + "\n")
        tmp.replace(path)
        rows = [e for r in done for e in r["evals"]]  # type: ignore[attr-defined]
        if rows:
            with open(out / f"sac_{a.task}_evals.csv", "w", newline="") as fh:
                w = csv.DictWriter(fh, fieldnames=list(rows[0]))
                w.writeheader()
                w.writerows(rows)

    for seed in a.seeds:
        for v in a.variants:
            if a.skip_done and any(
                (r["variant"], r["seed"]) == (v, seed) and r.get("finished", True) for r in runs
            ):
                continue
            budget = a.budget if v == "crm" or a.plain_budget is None else a.plain_budget
            crm_hit = next(
                (
                    r["steps_to_threshold"]
                    for r in runs
                    if (r["variant"], r["seed"]) == ("crm", seed)
                ),
                None,
            )
            if v == "plain" and a.plain_factor is not None and crm_hit is not None:
                budget = min(budget, int(np.ceil(a.plain_factor * int(crm_hit))))  # type: ignore[call-overload]
            runs = [r for r in runs if (r["variant"], r["seed"]) != (v, seed)]
            before = list(runs)
            runs.append(run(v, seed, budget, a, lambda partial: write([*before, partial])))  # noqa: B023
            write(runs)
    print(json.dumps(summary(runs), indent=1))


if __name__ == "__main__":
    main()
