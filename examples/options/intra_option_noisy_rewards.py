"""Intra-option Q-learning in four-rooms: the 1999 paper's Fig. 10 setting, and error curves.

Part 1 follows Sutton, Precup & Singh (1999, Section 6, Fig. 10): rewards drawn from a
normal distribution with standard deviation 0.1 around a mean different for every
state-action pair, the means drawn uniformly from [-1, 0] at the start of every run; no
goal state (a continuing task, gamma 0.9); experience from the uniformly random policy over
the four primitive actions; intra-option Q-learning over A∪H (the four primitives as
one-step options and the eight hallway options), every option consistent with each
transition updated, primitives included; 30 repetitions.  Measured: the value of the greedy
policy over A∪H (call-and-return, evaluated exactly with the run's mean rewards), averaged
over all states, against the optimal value, over time.

Part 2 is the project's zero-reward setting (goal +1 in the east hallway, 0 elsewhere,
episodes restart uniformly after the goal, H only): max |Q - Q*| over the hallway options
as a curve over 30 seeds, for both hallway tie-breaks, instead of one snapshot.

Both use the visit-count step size 1 / n(s, o)^0.6 per run; the runs are vectorised
(``ldlf.rl.option_critic.batched``).

Usage::

    nice -n 10 python examples/options/intra_option_noisy_rewards.py --out examples/options/figures
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path
from typing import Any

# Single-threaded BLAS: the machine is shared.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from recorded import recorded_args  # noqa: E402

from ldlf.rl.envs import FourRoomsEnv  # noqa: E402
from ldlf.rl.option_critic.batched import (  # noqa: E402
    BatchedIntraOptionQ,
    GoalGridRuns,
    RunSteps,
)
from ldlf.rl.options import (  # noqa: E402
    TIE_BREAKS,
    evaluate_with_models,
    exact_option_models,
    hallway_options,
    option_values,
    primitive_options,
    smdp_value_iteration,
)
from ldlf.rl.options.models import markov_option_arrays  # noqa: E402
from ldlf.rl.tabular import TabularMDP, greedy_policy, value_iteration  # noqa: E402

GAMMA = 0.9
GOAL = (9, 7)
NOISE = 0.1


def checkpoints(steps: int, count: int) -> np.ndarray:
    """Roughly log-spaced step counts up to ``steps`` (always including it)."""
    points = np.unique(np.geomspace(min(1000, steps), steps, count).astype(np.int64))
    return points


def band(values: np.ndarray) -> dict[str, list[float]]:
    """Mean, 95% CI half-width, min and max over runs (axis 0) per checkpoint."""
    n = values.shape[0]
    half = 1.96 * values.std(axis=0, ddof=1) / np.sqrt(n) if n > 1 else np.zeros(values.shape[1])
    return {
        "mean": values.mean(axis=0).tolist(),
        "ci95": np.asarray(half).tolist(),
        "min": values.min(axis=0).tolist(),
        "max": values.max(axis=0).tolist(),
    }


def noisy_rewards(runs: int, steps: int, seed: int, exponent: float) -> dict[str, Any]:
    """Part 1: greedy-policy value of intra-option Q-learning over A∪H, noisy rewards."""
    env = FourRoomsEnv(goal=None, gamma=GAMMA)
    p, layout = env.mdp.transitions, env.layout
    options = primitive_options(4) + hallway_options(layout)
    pi, beta, available = markov_option_arrays(env.mdp, options)
    rng = np.random.default_rng(seed)
    means = rng.uniform(-1.0, 0.0, size=(runs, layout.num_states, 4))
    mdps = [TabularMDP(p, means[i], GAMMA) for i in range(runs)]
    models = [exact_option_models(mdp, options) for mdp in mdps]
    v_star = np.array([value_iteration(mdp, tolerance=1e-12).values.mean() for mdp in mdps])
    uniform = available / available.sum(axis=1, keepdims=True)
    v_uniform = np.array([evaluate_with_models(m, uniform).mean() for m in models])
    learner = BatchedIntraOptionQ(runs, pi, beta, available, gamma=GAMMA, exponent=exponent)
    grid = GoalGridRuns(p, np.full(runs, -1), rng, max_episode_steps=2**62)
    all_runs = np.arange(runs)
    points = checkpoints(steps, 40)
    greedy = np.zeros((runs, points.size))
    k = 0
    for t in range(1, steps + 1):
        states = grid.state.copy()
        actions = rng.integers(4, size=runs)
        nxt, _, terminated, truncated = grid.step(all_runs, actions)
        rewards = means[all_runs, states, actions] + NOISE * rng.standard_normal(runs)
        learner.update(RunSteps(all_runs, states, actions, rewards, nxt, terminated, truncated))
        if t == points[k]:
            for i in range(runs):
                mu = greedy_policy(learner.q[i], available)
                greedy[i, k] = evaluate_with_models(models[i], mu).mean()
            k += 1
    return {
        "steps": points.tolist(),
        "greedy value (mean over states)": band(greedy),
        "optimal value (mean over states)": band(v_star[:, None]),
        "uniform policy over A+H (mean over states)": band(v_uniform[:, None]),
        "_greedy": greedy,
        "_optimal": v_star,
    }


def zero_reward_errors(
    runs: int, steps: int, seed: int, exponent: float, tie_break: str, every: int
) -> dict[str, Any]:
    """Part 2: max |Q - Q*| over the hallway options, goal +1 in the east hallway."""
    env = FourRoomsEnv(goal=GOAL, gamma=GAMMA)
    mdp, layout = env.mdp, env.layout
    options = hallway_options(layout, tie_break=tie_break)  # type: ignore[arg-type]
    models = exact_option_models(mdp, options)
    q_star = option_values(models, smdp_value_iteration(models, tolerance=1e-13).values)
    mask = models.available & ~mdp.terminal[:, None]
    pi, beta, available = markov_option_arrays(mdp, options)
    learner = BatchedIntraOptionQ(runs, pi, beta, available, gamma=GAMMA, exponent=exponent)
    rng = np.random.default_rng(seed)
    free = FourRoomsEnv(goal=None, gamma=GAMMA).mdp.transitions
    goal = layout.state_of(GOAL)
    grid = GoalGridRuns(free, np.full(runs, goal), rng, max_episode_steps=2**62)
    all_runs = np.arange(runs)
    points = np.arange(every, steps + 1, every)
    errors = np.zeros((runs, points.size))
    k = 0
    for t in range(1, steps + 1):
        states = grid.state.copy()
        actions = rng.integers(4, size=runs)
        nxt, rewards, terminated, truncated = grid.step(all_runs, actions)
        learner.update(RunSteps(all_runs, states, actions, rewards, nxt, terminated, truncated))
        if terminated.any():
            grid.reset(all_runs[terminated])
        if k < points.size and t == points[k]:
            errors[:, k] = np.abs(learner.q - q_star[None])[:, mask].max(axis=1)
            k += 1
    late = errors[:, points >= steps // 2]
    return {
        "tie_break": tie_break,
        "steps": points.tolist(),
        "max |Q - Q*|": band(errors),
        "at the last step: min, max over runs": [
            float(errors[:, -1].min()),
            float(errors[:, -1].max()),
        ],
        "second half of the curve: min, max over runs and steps": [
            float(late.min()),
            float(late.max()),
        ],
        "_errors": errors,
    }


def plot(report: dict[str, Any], path: Path) -> None:
    """Greedy value with its 95% band; max |Q - Q*| curves with their min-max bands."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    part1 = report["part 1 (Fig. 10 setting)"]
    runs = report["args"]["runs"]
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
    ax = axes[0]
    x = np.array(part1["steps"])
    greedy = part1["greedy value (mean over states)"]
    mean, half = np.array(greedy["mean"]), np.array(greedy["ci95"])
    ax.plot(x, mean, label=f"greedy policy over A+H (mean of {runs} runs)")
    ax.fill_between(x, mean - half, mean + half, alpha=0.3, label="95% CI of the mean")
    optimal = part1["optimal value (mean over states)"]["mean"][0]
    ax.axhline(optimal, color="k", ls="--", lw=0.8, label="optimal")
    ax.set_xscale("log")
    ax.set_xlabel("primitive steps of random behaviour")
    ax.set_ylabel("value, mean over states and runs")
    ax.set_title("Fig. 10 setting: noisy rewards, intra-option Q over A+H", fontsize=9)
    ax.legend(fontsize=8)
    ax = axes[1]
    for res in report["part 2 (zero reward, goal +1)"]:
        x = np.array(res["steps"])
        curve = res["max |Q - Q*|"]
        ax.plot(x, curve["mean"], label=f"{res['tie_break']} (mean of {runs} seeds)")
        ax.fill_between(x, curve["min"], curve["max"], alpha=0.2)
    ax.set_yscale("log")
    ax.set_xlabel("primitive steps of random behaviour")
    ax.set_ylabel("max |Q - Q*| over hallway options")
    ax.set_title("goal +1 in the east hallway, H only (band: min-max over seeds)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Runs both parts, prints the figures, writes the JSON summary and the plot."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--every", type=int, default=10_000, help="part 2 checkpoint spacing")
    parser.add_argument("--exponent", type=float, default=0.6)
    parser.add_argument("--seed", type=int, default=0)
    # not the tracked figures/ folder by default (pass --out to refresh those)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    parser.add_argument(
        "--from-json",
        type=Path,
        default=None,
        help="re-plot a saved intra_option_noisy_rewards.json instead of running",
    )
    args = parser.parse_args()
    if args.from_json is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        path = args.out / "intra_option_noisy_rewards.png"
        plot(json.loads(args.from_json.read_text()), path)
        print("saved", path)
        return
    if args.runs < 2 or args.steps < 1 or not 1 <= args.every <= args.steps:
        parser.error(
            f"expected --runs >= 2 and 1 <= --every <= --steps, actually: runs {args.runs}, "
            f"steps {args.steps}, every {args.every}"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.process_time()
    part1 = noisy_rewards(args.runs, args.steps, args.seed, args.exponent)
    g = part1["greedy value (mean over states)"]
    print(
        f"part 1: greedy value {g['mean'][0]:.4f} at {part1['steps'][0]} steps -> "
        f"{g['mean'][-1]:.4f} ± {g['ci95'][-1]:.4f} at {part1['steps'][-1]}; optimal "
        f"{part1['optimal value (mean over states)']['mean'][0]:.4f} "
        f"({time.process_time() - start:.0f} s CPU)",
        flush=True,
    )
    part2 = []
    for k, tie_break in enumerate(TIE_BREAKS):
        res = zero_reward_errors(
            args.runs, args.steps, args.seed + 1 + k, args.exponent, tie_break, args.every
        )
        part2.append(res)
        print(
            f"part 2 ({tie_break}): max|Q-Q*| at the end "
            f"{res['at the last step: min, max over runs']}, second half "
            f"{res['second half of the curve: min, max over runs and steps']} "
            f"({time.process_time() - start:.0f} s CPU)",
            flush=True,
        )
    report = {
        "args": recorded_args(args),
        "part 1 (Fig. 10 setting)": {k: v for k, v in part1.items() if not k.startswith("_")},
        "part 2 (zero reward, goal +1)": [
            {k: v for k, v in r.items() if not k.startswith("_")} for r in part2
        ],
    }
    (args.out / "intra_option_noisy_rewards.json").write_text(json.dumps(report, indent=1))
    path = args.out / "intra_option_noisy_rewards.png"
    plot(report, path)
    print("saved", path)


if __name__ == "__main__":
    main()
