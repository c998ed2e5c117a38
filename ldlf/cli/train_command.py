"""``ldlf train``: train an A2C agent on a SapientinoCase map with a temporal goal.

Plugged into the ``ldlf`` command line by one line in :mod:`ldlf.cli`'s parser builder::

    from ldlf.cli.train_command import register; register(sub)

``register`` adds the ``train`` subparser with ``run=cmd_train``.  Progress goes to standard
error every ``--log-every`` updates; the final summary (success rate and mean return over
the last ``--window`` episodes, files written) goes to standard output.  Exit status: 0 on
success, 1 on bad input (unreadable map or spec, unknown colours, bad values) with a one-line
message and no traceback, 2 on bad usage (argparse).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import TYPE_CHECKING, TextIO

from ldlf.errors import LdlfError

if TYPE_CHECKING:  # torch is imported when the command runs, not when the parser is built
    from ldlf.rl.agents import A2C, UpdateStats
    from ldlf.rl.train import Args

__all__ = ["register", "cmd_train", "args_from_namespace", "DEFAULTS", "NETWORKS", "VECTORS"]

#: the defaults shown by ``--help``: those of :class:`rl.train.Args` (a test keeps them equal;
#: they are repeated here so that building the ``ldlf`` parser does not import torch)
DEFAULTS: dict[str, object] = {
    "map": None,
    "network": "shared",
    "hidden": (64, 64),
    "total_steps": 1_500_000,
    "num_envs": 128,
    "n_steps": 8,
    "learning_rate": 1e-2,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "ent_coef": 0.01,
    "optimizer": "rmsprop",
    "max_episode_steps": 400,
    "vector": "batched",
    "seed": 0,
    "window": 100,
    "shaping": 0.0,
}
#: ``rl.agents.NETWORK_KINDS`` and ``rl.train.VECTOR_KINDS`` (kept equal by a test)
NETWORKS = ("separate", "shared", "flat")
VECTORS = ("sync", "batched")


def _colors(text: str) -> tuple[str, ...]:
    cols = tuple(c.strip() for c in text.split(",") if c.strip())
    if not cols:
        raise argparse.ArgumentTypeError(f"expected comma-separated colours, actually: {text!r}")
    return cols


def _hidden(text: str) -> tuple[int, ...]:
    try:
        sizes = tuple(int(h) for h in text.split(","))
    except ValueError:
        sizes = ()
    if not sizes or min(sizes) < 1:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated positive sizes, actually: {text!r}"
        )
    return sizes


class _Defaults(argparse.HelpFormatter):
    """Append "(default: ...)" to help texts, except for None and flag defaults."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if action.default in (None, False, argparse.SUPPRESS) or "%(default)" in text:
            return text
        d = action.default
        shown = ",".join(map(str, d)) if isinstance(d, tuple) else "%(default)s"
        return f"{text} (default: {shown})"


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``train`` subcommand (``run=cmd_train``) to ``subparsers``."""
    d = DEFAULTS
    p = subparsers.add_parser(
        "train",
        help="train an A2C agent on a SapientinoCase map with a temporal goal",
        formatter_class=_Defaults,
        description="Train a multi-head A2C agent on the product of a SapientinoCase map and "
        "its temporal goal (the colour order, or the formulas of a spec file).",
    )
    p.add_argument(
        "--map",
        default=d["map"],
        help="map file (default: the built-in two-colour map, the same as "
        "examples/maps/two_colors.txt)",
    )
    p.add_argument(
        "--colors",
        type=_colors,
        default=None,
        help="goal colour order, comma-separated (default: the map legend order)",
    )
    p.add_argument(
        "--spec",
        default=None,
        metavar="FILE",
        help="reward-spec file over the map's colour atoms (replaces --colors)",
    )
    p.add_argument(
        "--network", choices=NETWORKS, default=d["network"], help="actor-critic architecture"
    )
    p.add_argument(
        "--hidden", type=_hidden, default=d["hidden"], help="hidden sizes, comma-separated"
    )
    p.add_argument("--steps", type=int, default=d["total_steps"], help="environment steps")
    p.add_argument("--num-envs", type=int, default=d["num_envs"], help="sub-environments")
    p.add_argument("--n-steps", type=int, default=d["n_steps"], help="rollout length")
    p.add_argument("--lr", type=float, default=d["learning_rate"], help="learning rate")
    p.add_argument("--gamma", type=float, default=d["gamma"], help="discount")
    p.add_argument(
        "--gae-lambda", type=float, default=d["gae_lambda"], help="GAE lambda (1: n-step returns)"
    )
    p.add_argument("--ent-coef", type=float, default=d["ent_coef"], help="entropy bonus")
    p.add_argument(
        "--optimizer", choices=("rmsprop", "adam"), default=d["optimizer"], help="optimiser"
    )
    p.add_argument(
        "--anneal-lr",
        action="store_true",
        help="decay the learning rate linearly to 0 over the run",
    )
    p.add_argument(
        "--max-episode-steps",
        type=int,
        default=d["max_episode_steps"],
        help="truncate episodes after this many steps",
    )
    p.add_argument(
        "--vector",
        choices=VECTORS,
        default=d["vector"],
        help="sync: SyncVectorEnv of wrapped envs; batched: numpy batch",
    )
    p.add_argument(
        "--init-from",
        default=None,
        metavar="MODEL",
        help="start from the weights of an earlier run's model.pt",
    )
    p.add_argument(
        "--shaping",
        type=float,
        default=d["shaping"],
        metavar="SCALE",
        help="automaton-distance potential shaping scale (0: off)",
    )
    p.add_argument("--seed", type=int, default=d["seed"], help="seed of everything random")
    p.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="write episodes.csv, model.pt, args.json, learning_curve.png here",
    )
    p.add_argument(
        "--window", type=int, default=d["window"], help="episodes in the success-rate summary"
    )
    p.add_argument(
        "--log-every",
        type=int,
        default=50,
        metavar="K",
        help="progress line on stderr every K updates (0: none)",
    )
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.set_defaults(run=cmd_train)


def args_from_namespace(ns: argparse.Namespace) -> Args:
    """The :class:`~rl.train.Args` of parsed ``train`` arguments (validated)."""
    from ldlf.rl.train import Args

    return Args(
        map=ns.map,
        colors=ns.colors,
        spec=ns.spec,
        network=ns.network,
        hidden=ns.hidden,
        total_steps=ns.steps,
        num_envs=ns.num_envs,
        n_steps=ns.n_steps,
        learning_rate=ns.lr,
        gamma=ns.gamma,
        gae_lambda=ns.gae_lambda,
        ent_coef=ns.ent_coef,
        optimizer=ns.optimizer,
        anneal_lr=ns.anneal_lr,
        max_episode_steps=ns.max_episode_steps,
        vector=ns.vector,
        seed=ns.seed,
        out_dir=ns.out,
        window=ns.window,
        init_from=ns.init_from,
        shaping=ns.shaping,
    )


def cmd_train(ns: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """``ldlf train``: 0 after training, 1 on bad input (message on ``err``, no traceback)."""
    import torch

    from ldlf.rl.agents.checkpoint import load_state
    from ldlf.rl.train import train

    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    if ns.threads < 1:
        print(f"ldlf train: expected --threads >= 1, actually: {ns.threads}", file=err)
        return 1
    torch.set_num_threads(ns.threads)
    start = time.perf_counter()
    window = max(1, ns.window)

    def progress(agent: A2C, stats: UpdateStats) -> None:
        if ns.log_every > 0 and stats.update % ns.log_every == 0:
            eps = agent.episodes[-window:]
            rate = sum(bool(e.success) for e in eps) / len(eps) if eps else float("nan")
            print(
                f"step {stats.step:>9}  episodes {len(agent.episodes):>6}  "
                f"success@{window} {rate:5.2f}  entropy {stats.entropy:.3f}  "
                f"value_loss {stats.value_loss:.4f}  {time.perf_counter() - start:6.1f}s",
                file=err,
                flush=True,
            )

    try:
        args = args_from_namespace(ns)
        if args.init_from is not None:  # fail early, before building environments
            load_state(args.init_from)  # one sentence for a bad file, never torch's advice
        result = train(args, progress)
    except (LdlfError, OSError, ValueError, TypeError, RuntimeError) as e:
        msg = e.strerror if isinstance(e, OSError) and e.strerror else str(e)
        name = getattr(e, "filename", None)
        if isinstance(e, OSError) and name:
            msg = f"{name}: {msg}"
        print(f"ldlf train: {msg}", file=err)
        return 1
    n = min(window, len(result.episodes))
    print(
        f"trained {result.args.network} for {result.steps} steps ({result.updates} updates, "
        f"{len(result.episodes)} episodes) in {result.wall_time:.1f}s; goals "
        f"{', '.join(result.goal_names)}",
        file=out,
    )
    print(
        f"success rate over the last {n} episodes: {result.success_rate():.3f}; mean return "
        f"{result.mean_return():.3f}",
        file=out,
    )
    for kind, path in result.files.items():
        print(f"wrote {kind}: {path}", file=out)
    if result.plot_skipped:
        print(f"note: {result.plot_skipped}", file=out)
    return 0
