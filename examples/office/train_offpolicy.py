"""The office world: steps to 0.9 normalised reward, tabular Q-learning over the product with
and without counterfactual experience (CRM), as in the reward-machine papers (JAIR 2022).

Settings are the papers' tabular ones: α 0.5, γ 0.9, ε 0.1, Q initialised to 2, 1000-step
episodes.  *Multi-task* (the papers' ``Office-v0``): the four tasks of ``examples/office``,
one sub-environment each, run round-robin (one episode of each task in turn; ``--schedule
parallel`` steps all four at once), every task learning from every transition under CRM.
*Single-task* (``Office-single-v0``): coffee and mail.

Normalised reward (the papers' measure): an episode's reward per step, divided by that of the
task's optimal policy run ε-greedily with the same ε; averaged over the last 400 episodes
(multi-task) or 100 (single-task).  The optimal policies come from value iteration on the
product of the office's moves and the task automata (the wrapper's own counterfactual
tables); their ε-greedy reward per step is estimated over 20,000 simulated episodes.

Writes ``summary.csv``, ``table.md`` and ``<setting>.png`` under ``--out``.
Run: ``nice -n 10 python examples/office/train_offpolicy.py`` (a few CPU-minutes).
"""

from __future__ import annotations

import argparse
import csv
import multiprocessing as mp
import time
from pathlib import Path

import numpy as np

from ldlf.rl.agents.offpolicy import moving_mean, steps_to_threshold
from ldlf.rl.agents.qlearning import QConfig, TabularQ
from ldlf.rl.agents.records import EpisodeRecord
from ldlf.rl.counterfactual import Counterfactual
from ldlf.rl.envs import OFFICE_ATOMS, OfficeVectorEnv
from ldlf.rl.envs.office import OFFICE_OBJECTS, OFFICE_START, office_moves
from ldlf.rl.labelers import IndexLabeler
from ldlf.rl.training.train import plot_curves
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

TASKS = ["coffee", "mail", "coffee_and_mail", "patrol"]
SETTINGS = {"multi-task": (TASKS, 400), "single-task": (["coffee_and_mail"], 100)}
GAMMA, EPSILON, MAX_STEPS = 0.9, 0.1, 1000
# the papers' figures for their runs (results/summary of RToroIcarte/reward_machines)
PAPER = {"multi-task": {"q+crm": 31_000, "q": None}, "single-task": {"q+crm": 22_000, "q": 48_000}}


def make_task(task: str, num_envs: int = 1) -> VectorTemporalGoalWrapper:
    return VectorTemporalGoalWrapper(
        OfficeVectorEnv(num_envs, max_episode_steps=MAX_STEPS),
        str(Path(__file__).resolve().parent / f"{task}.ltlf"),
        IndexLabeler("object_index", OFFICE_ATOMS),
    )


def cell_columns() -> np.ndarray:
    """The labeler column of every flat cell (the last column: no object)."""
    cols = np.full(108, len(OFFICE_ATOMS), dtype=np.int64)
    for (x, y), atom in OFFICE_OBJECTS.items():
        cols[y * 12 + x] = OFFICE_ATOMS.index(atom)
    return cols


def optimal_policy(cf: Counterfactual) -> np.ndarray:
    """Greedy actions ``[cells, joint states]`` of value iteration with γ = 0.9."""
    moves, cols = office_moves(), cell_columns()
    nxt_cell = moves  # [108, 4]
    col = cols[nxt_cell]  # [108, 4]
    j = np.arange(cf.num_states)
    nxt_q = cf.next[j[None, :, None], col[:, None, :]]  # [108, S, 4]
    rew = cf.rewards[j[None, :, None], col[:, None, :]]
    term = cf.terminated[j[None, :, None], col[:, None, :]]
    v = np.zeros((108, cf.num_states))
    for _ in range(2000):
        qv = rew + GAMMA * np.where(term, 0.0, v[nxt_cell[:, None, :], nxt_q])
        v2 = qv.max(axis=2)
        if np.abs(v2 - v).max() < 1e-12:
            break
        v = v2
    return qv.argmax(axis=2)


def epsilon_optimal_arps(task: str, episodes: int = 20_000, seed: int = 0) -> float:
    """The mean reward per step of the optimal policy run ε-greedily (the normaliser)."""
    env = make_task(task)
    cf = Counterfactual.for_wrapper(env, start_letters=[0])
    pi = optimal_policy(cf)
    moves, cols = office_moves(), cell_columns()
    rng = np.random.default_rng(seed)
    n = episodes
    cell = np.full(n, OFFICE_START[1] * 12 + OFFICE_START[0])
    q = np.full(n, cf.next[0, len(OFFICE_ATOMS)])
    ret, length = np.zeros(n), np.zeros(n)
    alive = np.ones(n, dtype=bool)
    for _ in range(MAX_STEPS):
        a = np.where(rng.random(n) < EPSILON, rng.integers(0, 4, n), pi[cell, q])
        cell2 = moves[cell, a]
        c = cols[cell2]
        ret += np.where(alive, cf.rewards[q, c], 0.0)
        length += alive
        ended = cf.terminated[q, c]
        cell, q = cell2, cf.next[q, c]
        alive &= ~ended
        if not alive.any():
            break
    return float(np.mean(ret / length))


def normalised(episodes: list[EpisodeRecord], arps: list[float]) -> np.ndarray:
    return np.array([(e.ret / e.length) / arps[e.task] for e in episodes])


def run_job(
    job: tuple[str, str, bool, int, int, str, dict[str, float]],
) -> tuple[dict[str, object], np.ndarray]:
    """One training run (in a worker process): its summary row and normalised-reward curve."""
    setting, variant, crm, seed, steps, schedule, arps = job
    tasks, window = SETTINGS[setting]
    cpu0 = time.process_time()
    agent = TabularQ(
        [make_task(t) for t in tasks],
        QConfig(counterfactual=crm, gamma=GAMMA, epsilon=EPSILON),
        seed=seed,
        schedule=schedule,
    )
    agent.learn(steps, log_every=steps)
    norm = normalised(agent.episodes, [arps[t] for t in tasks])
    row = {
        "setting": setting,
        "variant": variant,
        "seed": seed,
        "steps_to_0.9": steps_to_threshold(agent.episodes, norm, 0.9, window),
        "final_normalised_reward": round(float(norm[-window:].mean()), 4),
        "episodes": len(agent.episodes),
        "cpu_s": round(time.process_time() - cpu0, 2),
    }
    print(row, flush=True)
    return row, moving_mean(agent.episodes, norm, np.linspace(0, steps, 101), window)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--steps", type=int, default=100_000)
    ap.add_argument("--schedule", default="round_robin", choices=["round_robin", "parallel"])
    ap.add_argument("--settings", nargs="*", default=list(SETTINGS), choices=list(SETTINGS))
    ap.add_argument("--jobs", type=int, default=1, help="worker processes")
    ap.add_argument("--out", default="examples/office/results")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    arps = {t: epsilon_optimal_arps(t) for t in TASKS}
    print("ε-greedy optimal reward per step:", {t: round(v, 5) for t, v in arps.items()})
    grid = np.linspace(0, args.steps, 101)
    jobs = [
        (setting, variant, crm, seed, args.steps, args.schedule, arps)
        for setting in args.settings
        for variant, crm in (("q", False), ("q+crm", True))
        for seed in range(args.seeds)
    ]
    with mp.get_context("spawn").Pool(args.jobs) as pool:
        results = pool.map(run_job, jobs, chunksize=1)
    rows = [r for r, _ in results]
    for setting in args.settings:
        window = SETTINGS[setting][1]
        curves = {
            v: np.array([c for r, c in results if r["setting"] == setting and r["variant"] == v])
            for v in ("q", "q+crm")
        }
        plot_curves(
            curves,
            grid,
            out / f"{setting}.png",
            title=f"office world, {setting} ({args.schedule}): tabular Q, {args.seeds} seeds",
            ylabel=f"normalised reward (last {window} episodes)",
            center="median",
            threshold=0.9,
        )
    with open(out / "summary.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = [
        "| setting | variant | steps to 0.9 normalised reward, median (range) | final "
        "(median) | paper (median) |",
        "|---|---|---|---|---|",
    ]
    for setting in args.settings:
        for variant in ("q", "q+crm"):
            rs = [r for r in rows if r["setting"] == setting and r["variant"] == variant]
            hits = [r["steps_to_0.9"] for r in rs]
            got = [h for h in hits if h is not None]
            med = np.median([h if h is not None else np.inf for h in hits])
            text = "never" if not np.isfinite(med) else f"{med / 1e3:.1f}k"
            if got:
                text += f" ({min(got) / 1e3:.1f}–{max(got) / 1e3:.1f}k)"
            if len(got) < len(hits):
                text += f", {len(hits) - len(got)} of {len(hits)} never in {args.steps // 1000}k"
            fin = np.median([r["final_normalised_reward"] for r in rs])
            paper = PAPER[setting][variant]
            ptext = "never in 100k" if paper is None else f"{paper / 1e3:.0f}k"
            lines.append(f"| {setting} | {variant} | {text} | {fin:.2f} | {ptext} |")
    (out / "table.md").write_text(
        "ε-greedy optimal reward per step: "
        + ", ".join(f"{t} {v:.4f}" for t, v in arps.items())
        + "\n\n"
        + "\n".join(lines)
        + "\n"
    )
    print("\n".join(lines))


if __name__ == "__main__":
    main()
