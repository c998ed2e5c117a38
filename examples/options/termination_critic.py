"""The termination critic (ACTC) beside option-critic with and without deliberation cost.

Harutyunyan et al. (2019) optimise terminations for predictability, independently of the
option policies: each option's termination logits descend the entropy of its
termination-state distribution, while critic and option policies learn as in option-critic.
Here the tabular version with the exact gradient (:mod:`ldlf.rl.option_critic.termination_critic`)
runs beside tabular option-critic (Bacon et al. 2017) with ``eta = 0`` and with a
deliberation cost (Harb et al. 2018) on four-rooms: 4 options, goal in the east hallway
(9, 7), uniform starts, gamma = 0.99 (the setting of ``deliberation_cost.py``).

Reported, as the seed's figures do:

* the termination profiles ``beta(s, o)`` of the first seed (seed Fig. 3);
* steps per episode and option duration over training (seed Fig. 4 plots returns);
* the predictability objective ``-H`` (mean over options, uniform start distribution)
  against planning performance with the final options plus primitives: the value averaged
  over states, over the first 10 sweeps of SMDP value iteration and over every goal cell
  (seed Fig. 5, our reading of "averaging the policy value during ten iterations of value
  iteration and all possible goal locations").

Usage::

    python examples/options/termination_critic.py --seeds 0 1 2 3 4 --episodes 600
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace
from multiprocessing import Pool
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from recorded import recorded_args  # noqa: E402

from ldlf.rl.envs.four_rooms import FourRoomsEnv  # noqa: E402
from ldlf.rl.option_critic.tabular import OptionCriticConfig, TabularOptionCritic  # noqa: E402
from ldlf.rl.option_critic.termination_critic import (  # noqa: E402
    ActorTerminationCritic,
    predictability,
    termination_distribution,
)
from ldlf.rl.options.models import exact_option_models, smdp_value_iteration  # noqa: E402
from ldlf.rl.options.option import Option, primitive_options  # noqa: E402

GOAL = (9, 7)


def make_agent(
    name: str, env: FourRoomsEnv, seed: int, cost: float, lr: float
) -> TabularOptionCritic:
    """``OC``, ``OC+DC`` (deliberation cost ``cost``) or ``ACTC`` (termination step ``lr``)."""
    config = OptionCriticConfig(num_options=4)
    if name == "OC":
        return TabularOptionCritic(env.layout.num_states, 4, config, seed=seed)
    if name == "OC+DC":
        config = replace(config, deliberation_cost=cost)
        return TabularOptionCritic(env.layout.num_states, 4, config, seed=seed)
    return ActorTerminationCritic(env.mdp, replace(config, termination_lr=lr), seed=seed)


def option_predictability(env: FourRoomsEnv, agent: TabularOptionCritic) -> float:
    """Mean over options of ``-H`` of the termination distribution, uniform starts."""
    start = env.mdp.continuation
    pis, betas = agent.policies(), agent.terminations()
    return float(
        np.mean(
            [
                predictability(termination_distribution(env.mdp, pis[o], betas[o]), start)
                for o in range(pis.shape[0])
            ]
        )
    )


def planning_value(agent: TabularOptionCritic, goals: int, sweeps: int = 10) -> float:
    """Value averaged over states, the first ``sweeps`` SMDP sweeps and ``goals`` goal cells."""
    base = FourRoomsEnv(gamma=0.99)
    n = base.layout.num_states
    pis, betas = agent.policies(), agent.terminations()
    learned = [
        Option(np.ones(n, dtype=bool), pis[o], betas[o], name=f"o{o}") for o in range(len(pis))
    ]
    options = learned + primitive_options(4)
    cells = [base.layout.cells[s] for s in np.linspace(0, n - 1, goals).round().astype(int)]
    values = []
    for cell in cells:
        env = FourRoomsEnv(goal=cell, gamma=0.99)
        models = exact_option_models(env.mdp, options)
        history = smdp_value_iteration(models, max_sweeps=sweeps, tolerance=1e-12).history
        values.append(history[1 : sweeps + 1][:, env.mdp.continuation > 0].mean())
    return float(np.mean(values))


def run(job: tuple[str, int, int, float, float, int, int]) -> dict:
    """Trains one agent; per-episode steps and option durations, periodic predictability."""
    name, seed, episodes, cost, lr, every, goals = job
    env = FourRoomsEnv(goal=GOAL, gamma=0.99, max_episode_steps=1000)
    agent = make_agent(name, env, seed, cost, lr)
    steps, durations, decisions, checkpoints = [], [], [], []
    start = time.process_time()
    for episode in range(episodes):
        result = agent.run_episode(env, seed=seed if episode == 0 else None)
        steps.append(result.steps)
        durations.append(result.steps / len(result.durations))
        decisions.append(len(result.durations))
        if (episode + 1) % every == 0 or episode + 1 == episodes:
            checkpoints.append([episode + 1, option_predictability(env, agent)])
    return {
        "agent": name,
        "seed": seed,
        "steps": steps,
        "durations": durations,
        "decisions": decisions,
        "predictability": checkpoints,
        "planning value": planning_value(agent, goals),
        "beta": agent.terminations().tolist(),
        "cpu_seconds": time.process_time() - start,
    }


def summarise(runs: list[dict], last: int) -> dict:
    """Per agent: mean and std over seeds of the final-window statistics."""
    out = {}
    for name in dict.fromkeys(r["agent"] for r in runs):
        group = [r for r in runs if r["agent"] == name]

        def stat(values: list[float]) -> dict:
            return {"mean": float(np.mean(values)), "std": float(np.std(values))}

        out[name] = {
            "seeds": len(group),
            "option duration": stat(
                [np.sum(r["steps"][-last:]) / np.sum(r["decisions"][-last:]) for r in group]
            ),
            "steps per episode": stat([np.mean(r["steps"][-last:]) for r in group]),
            "predictability": stat([r["predictability"][-1][1] for r in group]),
            "planning value": stat([r["planning value"] for r in group]),
        }
    return out


def plot(runs: list[dict], path: Path, smooth: int) -> None:
    """Profiles (first seed), learning curves, predictability against planning value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    layout = FourRoomsEnv().layout
    names = list(dict.fromkeys(r["agent"] for r in runs))
    fig = plt.figure(figsize=(15, 3.2 * len(names) + 3.5))
    grid = fig.add_gridspec(len(names) + 1, 4)
    for row, name in enumerate(names):
        first = min((r for r in runs if r["agent"] == name), key=lambda r: r["seed"])
        for o, beta in enumerate(first["beta"]):
            ax = fig.add_subplot(grid[row, o])
            image = layout.render(np.asarray(beta))
            ax.imshow(image, cmap="viridis", vmin=0, vmax=1)
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"{name} seed {first['seed']}: beta of option {o}", fontsize=9)
    kernel = np.ones(smooth) / smooth
    panels = [fig.add_subplot(grid[len(names), k]) for k in range(3)]
    for name in names:
        group = [r for r in runs if r["agent"] == name]
        for ax, key in zip(panels[:2], ("steps", "durations"), strict=True):
            curves = np.array([np.convolve(r[key], kernel, mode="valid") for r in group])
            x = np.arange(curves.shape[1]) + smooth
            ax.plot(x, curves.mean(axis=0), label=name)
            ax.fill_between(x, *np.percentile(curves, [25, 75], axis=0), alpha=0.15)
        panels[2].scatter(
            [r["predictability"][-1][1] for r in group],
            [r["planning value"] for r in group],
            label=name,
        )
    panels[0].set_ylabel("steps per episode")
    panels[0].set_yscale("log")
    panels[1].set_ylabel("steps per option run")
    panels[1].set_yscale("log")
    for ax in panels[:2]:
        ax.set_xlabel("episode")
    panels[2].set_xlabel("predictability -H (nats)")
    panels[2].set_ylabel("planning value (10 sweeps, all goals)")
    for ax in panels:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    """Runs every (agent, seed) pair, prints and saves the results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--agents", nargs="+", default=["OC", "OC+DC", "ACTC"], choices=["OC", "OC+DC", "ACTC"]
    )
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(5)))
    parser.add_argument("--episodes", type=int, default=600)
    parser.add_argument("--cost", type=float, default=0.03, help="deliberation cost of OC+DC")
    parser.add_argument("--lr", type=float, default=200.0, help="ACTC termination step size")
    parser.add_argument("--every", type=int, default=50, help="episodes between checkpoints")
    parser.add_argument("--goals", type=int, default=26, help="goal cells for planning value")
    parser.add_argument("--last", type=int, default=100, help="episodes in the final window")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    args = parser.parse_args()
    for flag in ("episodes", "every", "goals", "last", "workers"):
        if getattr(args, flag) < 1:
            parser.error(f"--{flag} must be at least 1")
    args.out.mkdir(parents=True, exist_ok=True)
    jobs = [
        (a, s, args.episodes, args.cost, args.lr, args.every, args.goals)
        for s in args.seeds
        for a in args.agents
    ]
    runs = []
    with Pool(args.workers) as pool:
        for result in pool.imap_unordered(run, jobs):
            runs.append(result)
            print(
                f"{result['agent']:<6} seed {result['seed']}: steps "
                f"{np.mean(result['steps'][-args.last :]):.1f}, duration "
                f"{np.mean(result['durations'][-args.last :]):.2f}, predictability "
                f"{result['predictability'][-1][1]:.3f}, planning value "
                f"{result['planning value']:.4f} ({result['cpu_seconds']:.0f} CPU-s)",
                flush=True,
            )
    runs.sort(key=lambda r: (args.agents.index(r["agent"]), r["seed"]))
    summary = summarise(runs, args.last)
    print(json.dumps(summary, indent=2))
    (args.out / "termination_critic.json").write_text(
        json.dumps({"args": recorded_args(args), "summary": summary, "runs": runs})
    )
    path = args.out / "termination_critic.png"
    plot(runs, path, smooth=min(25, args.episodes))
    print("saved", path)


if __name__ == "__main__":
    main()
