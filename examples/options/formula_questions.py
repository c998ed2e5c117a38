"""Temporal formulas as GVF questions, learned off-policy in parallel by a Horde.

Every formula of a spec file asks "will it be satisfied, and how soon?" under a target
policy: the probability (continuation 1) and the discounted time ``E[gamma^T]`` of the
first satisfaction, GVFs over the product with the formula's DFA
(:mod:`ldlf.rl.gvf.formula_gvf`).  One uniformly random behaviour stream teaches all
of them at once, off-policy.

* Four rooms (Sutton, Precup & Singh 1999 dynamics, no goal): the target policy heads for
  the far corner (11, 11) with probability 0.7 and acts uniformly otherwise.  The learned
  answers from every start cell are compared with the exact ones (the product MDP solved).
* SapientinoCase, two-colour map (discrete dynamics): a fixed stochastic target policy;
  the learned answers at the start are compared with Monte Carlo rollouts of the target.

Usage::

    python examples/options/formula_questions.py --steps 400000 --sapientino-steps 400000
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from recorded import recorded_args  # noqa: E402

from ldlf.errors import LdlfError  # noqa: E402
from ldlf.rl.agents.product_states import GridHeadingStates  # noqa: E402
from ldlf.rl.envs.four_rooms import FourRoomsEnv  # noqa: E402
from ldlf.rl.envs.sapientino import SapientinoCase, SapientinoLabeler  # noqa: E402
from ldlf.rl.gvf.formula_gvf import (  # noqa: E402
    QUESTIONS,
    FormulaHorde,
    FormulaQuestion,
    answer,
    exact_formula_values,
    grid_labels,
    spec_questions,
)
from ldlf.rl.gvf.horde import behaviour_stream  # noqa: E402
from ldlf.rl.options.hallway import shortest_path_policy  # noqa: E402
from ldlf.rl.tabular.sampling import sample_index  # noqa: E402

HERE = Path(__file__).resolve().parent
#: the Sapientino target policy over (left, right, forward, noop, beep)
SAPIENTINO_TARGET = np.array([0.15, 0.15, 0.45, 0.05, 0.2])


def four_rooms(
    questions: list[FormulaQuestion], steps: int, every: int, seed: int, lam: float
) -> dict:
    """Learns every question from a random walk; errors against the exact answers."""
    env = FourRoomsEnv(gamma=0.9)
    layout = env.layout
    n = layout.num_states
    labels = grid_labels(layout)
    everywhere = set(range(n))
    target = 0.7 * shortest_path_policy(layout, layout.state_of((11, 11)), everywhere) + 0.075
    gamma = 0.95
    exact = {
        q.name: [
            np.array([answer(q, v, s, labels[s]) for s in range(n)])
            for v in (
                exact_formula_values(env.mdp.transitions, labels, q, target, g)
                for g in (1.0, gamma)
            )
        ]
        for q in questions
    }
    horde = FormulaHorde(
        questions, n, 4, default_policy=target, gamma=gamma, exponent=0.6, trace_decay=lam
    )
    behaviour = np.full((n, 4), 0.25)
    curve: list[dict] = []
    start = time.process_time()
    for i, (s, a, s2, prob, _) in enumerate(behaviour_stream(env.mdp, behaviour, steps, seed=seed)):
        horde.update(s, a, labels[s2], s2, prob)
        if (i + 1) % every == 0 or i + 1 == steps:
            point: dict = {"steps": i + 1}
            for q in questions:
                for k, kind in enumerate(QUESTIONS):
                    learned = np.array(
                        [answer(q, horde.table(q.name)[k], s, labels[s]) for s in range(n)]
                    )
                    err = np.abs(learned - exact[q.name][k])
                    point[f"{q.name}/{kind}"] = [float(err.mean()), float(err.max())]
            curve.append(point)
    home = layout.state_of((1, 1))
    table = {}
    for q in questions:
        learned = horde.answers(home, labels[home])[q.name]
        table[q.name] = {
            kind: {"exact": float(exact[q.name][k][home]), "learned": learned[k]}
            for k, kind in enumerate(QUESTIONS)
        }
    return {
        "gamma": gamma,
        "steps": steps,
        "cpu_seconds": time.process_time() - start,
        "start_cell": [1, 1],
        "answers": table,
        "curve": curve,
    }


def _first_satisfaction(
    questions: list[FormulaQuestion], env: SapientinoCase, rng: np.random.Generator, horizon: int
) -> list[int | None]:
    labeler = SapientinoLabeler()
    _, info = env.reset()
    letter = labeler(None, info)
    q = [question.start(letter) for question in questions]
    times: list[int | None] = [
        0 if qs.accepting[x] else None for qs, x in zip(questions, q, strict=True)
    ]
    for t in range(1, horizon + 1):
        if all(
            x is not None or qs.decided[y] for x, qs, y in zip(times, questions, q, strict=True)
        ):
            break
        _, _, _, _, info = env.step(sample_index(SAPIENTINO_TARGET, rng))
        letter = labeler(None, info)
        for i, question in enumerate(questions):
            if times[i] is None and not question.decided[q[i]]:
                q[i] = question.dfa.step(q[i], letter)
                if question.accepting[q[i]]:
                    times[i] = t
    return times


def sapientino(
    questions: list[FormulaQuestion], steps: int, rollouts: int, horizon: int, seed: int, lam: float
) -> dict:
    """Learns every question from a random behaviour; Monte Carlo check at the start."""
    gamma = 0.98
    env = SapientinoCase(HERE.parent / "maps" / "two_colors.txt", max_episode_steps=200)
    index = GridHeadingStates.from_env(env)
    labeler = SapientinoLabeler()
    num_actions = int(env.action_space.n)
    target = np.tile(SAPIENTINO_TARGET, (index.num_states, 1))
    horde = FormulaHorde(
        questions,
        index.num_states,
        num_actions,
        default_policy=target,
        gamma=gamma,
        exponent=0.6,
        trace_decay=lam,
    )
    rng = np.random.default_rng(seed)
    start = time.process_time()
    obs, _ = env.reset(seed=seed, options={"random_start": True})
    state = int(index(obs)[0])
    prob = 1.0 / num_actions
    for _ in range(steps):
        action = int(rng.integers(num_actions))
        obs, _, terminated, truncated, info = env.step(action)
        nxt = int(index(obs)[0])
        horde.update(state, action, labeler(obs, info), nxt, prob)
        state = nxt
        if terminated or truncated:
            obs, _ = env.reset(options={"random_start": True})
            state = int(index(obs)[0])
            horde.start()
    learn_seconds = time.process_time() - start
    obs, info = env.reset()
    learned = horde.answers(int(index(obs)[0]), labeler(obs, info))
    times = [_first_satisfaction(questions, env, rng, horizon) for _ in range(rollouts)]
    table = {}
    for i, q in enumerate(questions):
        hit = np.array([t[i] is not None for t in times], dtype=float)
        disc = np.array([gamma ** t[i] if t[i] is not None else 0.0 for t in times])
        table[q.name] = {
            kind: {
                "monte_carlo": float(x.mean()),
                "ci95": float(1.96 * x.std(ddof=1) / np.sqrt(len(x))),
                "learned": learned[q.name][k],
            }
            for k, (kind, x) in enumerate(zip(QUESTIONS, (hit, disc), strict=True))
        }
    return {
        "gamma": gamma,
        "steps": steps,
        "rollouts": rollouts,
        "horizon": horizon,
        "learn_cpu_seconds": learn_seconds,
        "answers": table,
    }


def plot(result: dict, path: Path) -> None:
    """Mean error over start cells of every four-rooms question against the steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curve = result["curve"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    x = [p["steps"] for p in curve]
    names = [k.split("/")[0] for k in curve[0] if k.endswith("/probability")]
    for ax, kind in zip(axes, QUESTIONS, strict=True):
        for name in names:
            ax.plot(x, [p[f"{name}/{kind}"][0] for p in curve], label=name)
        ax.set_title(kind)
        ax.set_xlabel("behaviour steps (uniform random walk)")
        ax.set_yscale("log")
    axes[0].set_ylabel("mean |learned - exact| over start cells")
    axes[0].legend()
    fig.suptitle("Four rooms: formulas as GVF questions, one Horde learning off-policy")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Runs both parts, prints and saves the results."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", type=Path, default=HERE / "four_rooms_questions.ltlf")
    parser.add_argument("--sapientino-spec", type=Path, default=HERE / "sapientino_questions.ltlf")
    parser.add_argument("--steps", type=int, default=400_000)
    parser.add_argument("--every", type=int, default=20_000)
    parser.add_argument("--sapientino-steps", type=int, default=400_000)
    parser.add_argument("--rollouts", type=int, default=2000)
    parser.add_argument("--horizon", type=int, default=1500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--trace-decay", type=float, default=0.8, help="lambda of the Horde")
    parser.add_argument("--out", type=Path, default=Path("out") / "options")
    args = parser.parse_args()
    for flag in ("steps", "every", "sapientino_steps", "rollouts", "horizon"):
        if getattr(args, flag) < 1:
            parser.error(f"--{flag.replace('_', '-')} must be at least 1")
    try:
        rooms_questions = spec_questions(args.spec)
        sapientino_questions = spec_questions(args.sapientino_spec)
    except (LdlfError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(1)
    args.out.mkdir(parents=True, exist_ok=True)
    if not 0.0 <= args.trace_decay <= 1.0:
        parser.error("--trace-decay must be in [0, 1]")
    rooms = four_rooms(rooms_questions, args.steps, args.every, args.seed, args.trace_decay)
    final = rooms["curve"][-1]
    for name, row in rooms["answers"].items():
        for kind, cell in row.items():
            mean, worst = final[f"{name}/{kind}"]
            print(
                f"four rooms {name:<13} {kind:<16} from (1,1): exact {cell['exact']:.3f} "
                f"learned {cell['learned']:.3f}; over start cells mean err {mean:.3f} "
                f"max {worst:.3f}"
            )
    sapi = sapientino(
        sapientino_questions,
        args.sapientino_steps,
        args.rollouts,
        args.horizon,
        args.seed,
        args.trace_decay,
    )
    for name, row in sapi["answers"].items():
        for kind, cell in row.items():
            print(
                f"sapientino {name:<15} {kind:<16} Monte Carlo {cell['monte_carlo']:.3f} "
                f"± {cell['ci95']:.3f}  learned {cell['learned']:.3f}"
            )
    out = {"args": recorded_args(args), "four_rooms": rooms}
    out["sapientino"] = sapi
    (args.out / "formula_questions.json").write_text(json.dumps(out, indent=1))
    path = args.out / "formula_questions.png"
    plot(rooms, path)
    print("saved", path)


if __name__ == "__main__":
    main()
