"""``ldlf train``: train an agent on an environment with a temporal goal.

Plugged into the ``ldlf`` command line by one line in :mod:`ldlf.cli`'s parser builder::

    from ldlf.cli.train_command import register; register(sub)

The flags are *generated* from the config dataclasses of :mod:`ldlf.rl.training.config` (no table
here): one flag per field of :class:`~ldlf.rl.training.config.Args` and one per field of every
registered trainer's config (``--algo`` picks the trainer), named ``--`` plus the field
name with ``-`` for ``_``; help, choices and defaults come from the fields.  A setting that
several trainers share is one flag whose default depends on ``--algo``; a flag of another
trainer than the chosen one is a usage error.  Two flags are the command's own:
``--log-every`` and ``--threads``.

Progress goes to standard error every ``--log-every`` updates (with the last greedy
evaluation's success rate and step, ``greedy 0.85@120000``, once there is one); the final
summary (success rate and mean return over the last ``--window`` training episodes, the
final greedy evaluation, files written) goes to standard output.  With ``--algo auto`` (the
default) the first line of standard output says which trainer the spaces chose
(:mod:`ldlf.rl.training.auto`).  The environment is ``--env`` (a named one, a gymnasium id
or ``module:attribute``, :mod:`ldlf.rl.training.environments`).  Exit status: 0 on success,
1 on bad input (unreadable map or spec, unknown colours or environment entries, a bad
labeler, bad values) with a one-line message and no traceback, 2 on bad usage (argparse).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
import types
import typing
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TextIO

from ldlf.cli.reporting import error_message, flag_of
from ldlf.errors import ConfigError, LdlfError
from ldlf.rl.training.config import ALGORITHMS, AUTO, Args, algorithm, shown_value

if TYPE_CHECKING:  # torch is imported when the command runs, not when the parser is built
    from ldlf.rl.agents import UpdateStats

__all__ = ["register", "cmd_train", "args_from_namespace", "flag_of", "run_fields", "agent_fields"]


def run_fields() -> list[dataclasses.Field[Any]]:
    """The fields of :class:`~ldlf.rl.training.config.Args` that are flags (all but ``agent``)."""
    return [f for f in dataclasses.fields(Args) if not f.metadata.get("agent")]


def agent_fields() -> dict[str, dict[str, dataclasses.Field[Any]]]:
    """Every trainer-config field name -> ``{key: field}`` of the trainers that have it.

    ``key`` is the trainer's :attr:`~ldlf.rl.training.config.Algorithm.key` (``q+automaton`` for
    ``--algo q --options automaton``).
    """
    out: dict[str, dict[str, dataclasses.Field[Any]]] = {}
    for name, algo in ALGORITHMS.items():
        for f in dataclasses.fields(algo.config):
            out.setdefault(f.name, {})[name] = f
    return out


def _split_optional(tp: Any) -> tuple[Any, bool]:
    """``X | None`` -> ``(X, True)``; other types -> ``(type, False)``."""
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(tp)) == 2:
            return args[0], True
    return tp, False


def _comma_list(item: type, what: str) -> Callable[[str], tuple[Any, ...]]:
    def parse(text: str) -> tuple[Any, ...]:
        try:
            values = tuple(item(x.strip()) for x in text.split(",") if x.strip())
        except ValueError:
            values = ()
        if not values or (item is int and min(values) < 1):
            raise argparse.ArgumentTypeError(f"expected comma-separated {what}, actually: {text!r}")
        return values

    return parse


def _kwargs(tp: Any, f: dataclasses.Field[Any]) -> dict[str, Any]:
    """Argparse keyword arguments (type/action, choices, metavar) for a field of type ``tp``."""
    base, _ = _split_optional(tp)
    kw: dict[str, Any] = {}
    if base is bool:
        kw["action"] = argparse.BooleanOptionalAction
    elif typing.get_origin(base) is tuple:
        item = typing.get_args(base)[0]
        kw["type"] = _comma_list(item, "positive sizes" if item is int else "names")
    elif base in (int, float, str):
        kw["type"] = base
    else:
        raise TypeError(f"expected a config field of a flag type, actually: {f.name}: {tp}")
    if f.metadata.get("bare") is not None:
        kw["nargs"], kw["const"] = "?", f.metadata["bare"]
    if f.metadata.get("choices") is not None:
        kw["choices"] = f.metadata["choices"]
    if f.metadata.get("metavar") is not None:
        kw["metavar"] = f.metadata["metavar"]
    return kw


def _default_of(f: dataclasses.Field[Any]) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    factory: Callable[[], Any] = f.default_factory  # type: ignore[assignment]
    return factory()


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``train`` subcommand (``run=cmd_train``) to ``subparsers``."""
    algos = ", ".join(f"{a.key} ({a.summary})" for a in ALGORITHMS.values())
    names = tuple(dict.fromkeys(a.name for a in ALGORITHMS.values()))
    p = subparsers.add_parser(
        "train",
        help="train an agent on an environment with a temporal goal",
        description="Train an agent on the product of an environment and its temporal goal "
        "(the formulas of a spec file over the labeler's atoms; on a SapientinoCase map, the "
        "colour order by default). The environment: --env ENTRY, a registered gymnasium id, "
        "module:attribute or a named one (sapientino, office, four-rooms), with --labeler "
        "ENTRY, a function labeler(obs, info) -> set of atom names for one environment; it "
        "may read the observation and info of the step, or take a third argument, the "
        "environment (labeler(obs, info, env); env.unwrapped is the raw one). "
        f"Trainers: {algos}.",
        epilog="Examples: ldlf train --map examples/maps/three_colors.txt; "
        "ldlf train --env examples.point.point:PointRegions --labeler "
        "examples.point.point:labeler --spec examples/point/abc.ltlf; "
        "ldlf train --env MiniGrid-DoorKey-5x5-v0 --env-wrapper "
        "minigrid.wrappers:ImgObsWrapper --labeler examples/minigrid/labelers.py:labeler "
        "--spec examples/minigrid/doorkey.ltlf",
    )
    hints = typing.get_type_hints(Args)
    run = p.add_argument_group("run")
    run.add_argument(
        "--algo",
        choices=(AUTO, *names),
        default=None,
        help="the trainer (default: auto: from the spaces, said on the first output line: "
        "HRM (q --options automaton) where the observation is a small discrete grid, DQN + "
        "CRM for other observations with discrete actions, sac for Box actions if registered)",
    )
    # defaults None: a flag not given is told apart from one given (--resume keeps the run's)
    for f in run_fields():
        d = _default_of(f)
        text = f.metadata["help"] + (
            "" if d is None or d is False else f" (default: {shown_value(d)})"
        )
        run.add_argument(
            flag_of(f.name), dest=f.name, default=None, help=text, **_kwargs(hints[f.name], f)
        )
    group = p.add_argument_group("trainer settings (defaults per --algo)")
    for name, by_algo in agent_fields().items():
        first = next(iter(by_algo.values()))
        hint = typing.get_type_hints(ALGORITHMS[next(iter(by_algo))].config)[name]
        defaults = {a: _default_of(f) for a, f in by_algo.items()}
        if len(set(map(repr, defaults.values()))) == 1 and len(by_algo) == len(ALGORITHMS):
            shown = f"default: {shown_value(next(iter(defaults.values())))}"
        else:
            shown = "default " + ", ".join(f"{a}: {shown_value(v)}" for a, v in defaults.items())
        group.add_argument(
            flag_of(name),
            dest=name,
            default=None,
            help=f"{first.metadata['help']} ({shown})",
            **_kwargs(hint, first),
        )
    own = p.add_argument_group("this command")
    own.add_argument(
        "--log-every",
        type=int,
        default=50,
        metavar="K",
        help="progress line on stderr every K updates, 0: none (default: 50)",
    )
    own.add_argument("--threads", type=int, default=1, help="torch threads (default: 1)")
    own.add_argument(
        "--overwrite",
        action="store_true",
        help="replace the run already in --out (without it such a folder is refused, unless "
        "resumed)",
    )
    p.set_defaults(run=cmd_train, _parser=p)


def args_from_namespace(ns: argparse.Namespace) -> Args:
    """The :class:`~ldlf.rl.training.config.Args` of parsed ``train`` arguments (validated).

    Raises:
        ldlf.errors.ConfigError: a value out of range.
        argparse.ArgumentError: a flag of another trainer than ``--algo``'s (a usage error).
    """
    name = ns.algo or AUTO
    if name == AUTO:
        given = [flag_of(k) for k in agent_fields() if getattr(ns, k, None) is not None]
        if given or (getattr(ns, "options", None) or "none") != "none":
            shown = ", ".join(given) or f"--options {ns.options}"
            raise argparse.ArgumentError(
                None,
                f"{shown}: a trainer setting needs --algo NAME (--algo auto chooses the trainer "
                "from the environment's spaces)",
            )
        run = {f.name: getattr(ns, f.name, None) for f in run_fields()}
        return Args(**{k: v for k, v in run.items() if v is not None})
    try:
        algo = algorithm(name, getattr(ns, "options", None) or "none")
    except ConfigError as e:  # e.g. --options automaton with a trainer that has none
        raise argparse.ArgumentError(None, str(e)) from None
    names = {f.name for f in dataclasses.fields(algo.config)}
    others = [
        flag_of(k) for k in agent_fields() if k not in names and getattr(ns, k, None) is not None
    ]
    if others:
        which = name if algo.options == "none" else f"{name} --options {algo.options}"
        raise argparse.ArgumentError(None, f"{', '.join(others)}: not a setting of --algo {which}")
    agent = algo.config(**{k: getattr(ns, k) for k in names if getattr(ns, k) is not None})
    run = {f.name: getattr(ns, f.name, None) for f in run_fields()}
    return Args(**{k: v for k, v in run.items() if v is not None}, agent=agent)


def _resumed(ns: argparse.Namespace) -> argparse.Namespace:
    """``ns`` with the flags not given taken from the checkpoint of ``--resume``'s run.

    The flags given are kept as they are: :func:`ldlf.rl.training.resume.check_resumable` then
    rejects those that differ from the run's.
    """
    from ldlf.rl.training.resume import read_checkpoint

    where = ns.resume or ns.out
    if not where:
        raise ConfigError("expected --resume RUN, or --resume with --out RUN")
    saved = read_checkpoint(where).args
    filled = argparse.Namespace(**vars(ns))
    if filled.algo is None:
        filled.algo = saved.algo
    for f in run_fields():
        if f.name not in ("out", "resume") and getattr(ns, f.name) is None:
            setattr(filled, f.name, getattr(saved, f.name))
    if filled.algo == saved.algo and filled.options == saved.options:
        for k, v in dataclasses.asdict(saved.agent).items():
            if getattr(ns, k, None) is None:
                setattr(filled, k, v)
    return filled


def cmd_train(ns: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """``ldlf train``: 0 after training, 1 on bad input (message on ``err``, no traceback)."""
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    if ns.threads < 1:
        print(f"ldlf train: expected --threads >= 1, actually: {ns.threads}", file=err)
        return 1
    try:
        args = args_from_namespace(ns if ns.resume is None else _resumed(ns))
    except argparse.ArgumentError as e:
        parser = getattr(ns, "_parser", None)
        if parser is not None:
            parser.error(str(e))  # exits 2 with the usage line
        print(f"ldlf train: {e}", file=err)
        return 2
    except LdlfError as e:
        print(f"ldlf train: {error_message(e)}", file=err)
        return 1

    import torch

    from ldlf.rl.agents.checkpoint import load_state
    from ldlf.rl.training.train import train

    torch.set_num_threads(ns.threads)
    start = time.perf_counter()
    window = max(1, args.window)

    shown = [0]  # the update count of the last progress line
    greedy: list[Any] = []  # the last greedy evaluation (an EvalRow)

    def progress(agent: Any, stats: UpdateStats) -> None:
        # a line once the update count reaches the next multiple of --log-every (the
        # off-policy learners report every few thousand steps, not every update)
        if ns.log_every > 0 and stats.update >= shown[0] + ns.log_every:
            shown[0] = stats.update - stats.update % ns.log_every
            eps = agent.episodes[-window:]
            rate = sum(bool(e.success) for e in eps) / len(eps) if eps else float("nan")
            last = f"  greedy {greedy[-1].success_rate:4.2f}@{greedy[-1].step}" if greedy else ""
            print(
                f"step {stats.step:>9}  episodes {len(agent.episodes):>6}  "
                f"success@{window} {rate:5.2f}{last}  {stats.progress()}  "
                f"{time.perf_counter() - start:6.1f}s",
                file=err,
                flush=True,
            )

    try:
        if args.init_from is not None:  # fail early, before building environments
            load_state(args.init_from)  # one sentence for a bad file, never torch's advice
        if args.agent is None:  # --algo auto: say first which trainer the spaces chose
            from ldlf.rl.training.auto import choose_learner

            args, why = choose_learner(args)
            print(f"--algo auto: {args.learner} ({why})", file=out, flush=True)
        result = train(
            args, progress, on_eval=greedy.append, overwrite=getattr(ns, "overwrite", False)
        )
    except (LdlfError, OSError) as e:
        print(f"ldlf train: {error_message(e)}", file=err)
        return 1
    n = min(window, len(result.episodes))
    if result.resumed_at is not None:
        print(f"resumed {args.resume} at step {result.resumed_at}", file=out)
    print(
        f"trained {args.learner} for {result.steps} steps ({result.updates} "
        f"updates, {len(result.episodes)} episodes) in {result.wall_time:.1f}s; goals "
        f"{', '.join(result.goal_names)}",
        file=out,
    )
    print(
        f"success rate over the last {n} episodes: {result.success_rate():.3f}; mean return "
        f"{result.mean_return():.3f}",
        file=out,
    )
    if result.final_eval is not None:
        f = result.final_eval
        print(
            f"greedy evaluation at step {f.step} ({f.episodes} episodes on evaluation "
            f"environments): success rate {f.success_rate:.3f}; mean return "
            f"{f.mean_return:.3f}; mean length {f.mean_length:.1f}",
            file=out,
        )
    for kind, path in result.files.items():
        print(f"wrote {kind}: {path}", file=out)
    for note in (result.plot_skipped, result.checkpoint_skipped):
        if note:
            print(f"note: {note}", file=out)
    return 0
