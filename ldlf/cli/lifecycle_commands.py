"""``ldlf evaluate`` and ``ldlf plot``: what comes after ``ldlf train --out RUN``.

Plugged into the ``ldlf`` command line by :func:`register` (one line in :mod:`ldlf.cli`'s
parser builder).  Building the parsers imports no torch; the commands import the library
when they run.

* ``ldlf evaluate RUN|MODEL`` -- greedy episodes of the trained policy of any trainer
  (:func:`ldlf.rl.training.evaluate.evaluate`): success rate, mean return and mean length on
  standard output (``--json``: one JSON object with ``success_rate``, ``mean_return``,
  ``mean_length``, ``episodes``); ``--render FILE.png|FILE.gif`` draws the first episode of
  a SapientinoCase run.
* ``ldlf plot RUN... --out FILE`` -- the learning curves of the runs on one figure
  (:func:`ldlf.rl.training.runs.plot_runs`), legend = run names: the moving training
  success and the greedy evaluations of ``eval.csv`` (``--curves``).

Bad input (no such run, a file that is not a model, a run without a policy) is one
sentence and exit status 1 (reported by :func:`ldlf.cli.main`).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import TextIO

__all__ = ["register", "cmd_evaluate", "cmd_plot"]


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``evaluate`` and ``plot`` subcommands to ``sub``."""
    p = sub.add_parser(
        "evaluate",
        help="greedy episodes of a trained policy: success rate, return, length",
        description="Run greedy episodes of a run of ldlf train --out (any trainer: the most "
        "probable action of the automaton state's policy head for a2c/ppo, the largest Q of "
        "the acting head for dqn and q, the greedy option and its greedy action for HRM), "
        "rebuilt from its args.json and model.pt. Episode i is reset with seed SEED+i; from "
        "the map's start cell the episodes are all alike unless --random-start.",
    )
    p.add_argument("target", metavar="RUN_OR_MODEL", help="a run folder, or its model.pt")
    p.add_argument("--episodes", type=int, default=20, help="episodes (default: 20)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default: 0)")
    p.add_argument(
        "--random-start",
        action="store_true",
        help="start each episode on a random empty cell with a random heading",
    )
    p.add_argument(
        "--sample",
        action="store_true",
        help="act as in training (seeded by --seed): sample the policy (a2c, ppo), or "
        "epsilon-greedily (dqn, q, HRM), instead of greedily",
    )
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON object (success_rate, mean_return, mean_length, episodes, ...) "
        "instead of the text",
    )
    p.add_argument(
        "--max-episode-steps",
        type=int,
        default=None,
        metavar="N",
        help="truncate episodes after N steps (default: the run's)",
    )
    p.add_argument(
        "--render",
        metavar="FILE",
        default=None,
        help="draw the first episode: FILE.png (the path on the map) or FILE.gif (animated)",
    )
    p.add_argument("--threads", type=int, default=1, help="torch threads (default: 1)")
    p.set_defaults(run=cmd_evaluate)

    q = sub.add_parser(
        "plot",
        help="overlay the learning curves of runs",
        description="Draw the success rate (moving window over the training episodes) and "
        "the greedy evaluations (eval.csv) against environment steps of runs of ldlf train "
        "--out, one line per run, labelled with the folder name.",
    )
    q.add_argument("runs", nargs="+", metavar="RUN", help="run folders (with episodes.csv)")
    q.add_argument("--out", required=True, metavar="FILE", help="the figure (.png, .svg, .pdf)")
    q.add_argument(
        "--window",
        type=int,
        default=None,
        help="episodes in the moving success rate (default: each run's --window)",
    )
    q.add_argument(
        "--curves",
        choices=("both", "training", "greedy"),
        default="both",
        help="training: the moving success of the training episodes; greedy: the greedy "
        "evaluations of each run's eval.csv; both (default): the two, where a run has an "
        "eval.csv",
    )
    q.set_defaults(run=cmd_plot)


def cmd_evaluate(
    ns: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None
) -> int:
    """``ldlf evaluate``: 0 after the episodes; bad input raises (``main`` reports it)."""
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    for flag, value in (("--episodes", ns.episodes), ("--threads", ns.threads)):
        if value < 1:
            print(f"ldlf evaluate: expected {flag} >= 1, actually: {value}", file=err)
            return 1
    from ldlf.rl.training.config import SEED_MAX

    if not 0 <= ns.seed <= SEED_MAX:
        print(f"ldlf evaluate: expected --seed in [0, {SEED_MAX}], actually: {ns.seed}", file=err)
        return 1
    if ns.max_episode_steps is not None and ns.max_episode_steps < 1:
        print(
            f"ldlf evaluate: expected --max-episode-steps >= 1, actually: {ns.max_episode_steps}",
            file=err,
        )
        return 1
    if ns.render is not None and not ns.render.lower().endswith((".png", ".gif")):
        print(
            f"ldlf evaluate: expected --render FILE.png or FILE.gif, actually: {ns.render}",
            file=err,
        )
        return 1

    import torch

    from ldlf.rl.training.evaluate import draw_trajectory, evaluate, load_run

    torch.set_num_threads(ns.threads)
    args, network = load_run(ns.target)
    ev = evaluate(
        args,
        network,
        episodes=ns.episodes,
        seed=ns.seed,
        random_start=ns.random_start,
        max_episode_steps=ns.max_episode_steps,
        sample=ns.sample,
    )
    how = "sampled" if ns.sample else "greedy"
    start = "random starts" if ns.random_start else "the map's start"
    last = ns.seed + ns.episodes - 1
    if ns.json:
        record = {
            **ev.summary(),
            "run": str(ns.target),
            "learner": args.learner,
            "greedy": not ns.sample,
            "seeds": [ns.seed, last],
            "random_start": bool(ns.random_start),
        }
        if ns.render is not None:
            draw_trajectory(args, ev.trajectory, ns.render)
            record["render"] = ns.render
        print(json.dumps(record), file=out)
        return 0
    print(
        f"evaluated {ns.target} ({args.learner}): {ns.episodes} {how} episodes, "
        f"seeds {ns.seed}..{last}, {start}",
        file=out,
    )
    print(
        f"success rate {ev.success_rate:.3f}; mean return {ev.mean_return:.3f}; mean length "
        f"{ev.mean_length:.1f}",
        file=out,
    )
    if ns.render is not None:
        draw_trajectory(args, ev.trajectory, ns.render)
        print(f"wrote render: {ns.render} (episode 1, {len(ev.trajectory) - 1} steps)", file=out)
    return 0


def cmd_plot(ns: argparse.Namespace, out: TextIO | None = None) -> int:
    """``ldlf plot``: 0 once the figure is written; bad input raises (``main`` reports it)."""
    out = sys.stdout if out is None else out
    from ldlf.rl.training.runs import plot_runs

    for note in plot_runs(ns.runs, ns.out, window=ns.window, curves=ns.curves):
        print(f"ldlf plot: warning: {note}", file=sys.stderr)
    print(f"wrote plot: {ns.out} ({len(ns.runs)} run{'' if len(ns.runs) == 1 else 's'})", file=out)
    return 0
