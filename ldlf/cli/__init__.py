"""The ``ldlf`` command line: a thin layer over the library (docs/design.md, "Command line").

One function per subcommand (``cmd_<name>(args) -> exit status``), registered by one
``_add_<name>`` function in :func:`_build_parser`; the subcommands on top of
:mod:`ldlf.automata` (``compile``, ``sat``, ``equiv``) live in
:mod:`ldlf.cli.automata_commands` and ``train`` in :mod:`ldlf.cli.train_command`; they plug
in the same way, as do ``evaluate`` and ``plot`` (:mod:`ldlf.cli.lifecycle_commands`).
This package is the composition root: the only place that imports every
layer.
Exit status: 0 success, 1 bad input, 2 bad usage (argparse), 70 a bug.  Errors in the
user's input never show a traceback: every :class:`~ldlf.errors.LdlfError` and
:class:`OSError` is reported as a message (:mod:`ldlf.cli.reporting`); any other exception
is a bug in ldlf and shows its traceback with a request to report it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TextIO

from ldlf.cli.automata_commands import register as register_automata_commands
from ldlf.cli.outputs import Interrupted
from ldlf.cli.reporting import (
    EXIT_BAD_INPUT,
    EXIT_BUG,
    EXIT_OK,
    EXIT_USAGE,
    error_message,
    format_error,
    printable,
    report_bug,
)
from ldlf.errors import LdlfError, SourceError, SpecError
from ldlf.past import reading
from ldlf.reader import parse
from ldlf.source import check_unicode, decode_source
from ldlf.spec import read_spec_text, scan_spec

__all__ = [
    "main",
    "cmd_check",
    "format_error",
    "EXIT_OK",
    "EXIT_BAD_INPUT",
    "EXIT_USAGE",
    "EXIT_BUG",
]

Command = Callable[[argparse.Namespace], int]


# --- ldlf check --------------------------------------------------------------------------
_READINGS = {"past": "PPLTL", "future": "LTLf/LDLf", "propositional": "propositional"}


def _add_check(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "check",
        help="parse spec files and report every error",
        description="Parse reward-specification files (one '[name:] formula [@ reward]' "
        "per line) and report every error as FILE:LINE:COL: message.",
    )
    p.add_argument(
        "files", nargs="*", metavar="FILE", help="spec files to check ('-' for the standard input)"
    )
    p.add_argument(
        "-e",
        "--expr",
        metavar="FORMULA",
        action="append",
        default=[],
        help="check a formula given on the command line (may be repeated)",
    )
    p.add_argument(
        "-q",
        "--quiet",
        action="store_true",
        help="print errors only (no per-file summary, no source excerpts)",
    )
    p.set_defaults(run=cmd_check, usage=p.format_usage())


def cmd_check(
    args: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None
) -> int:
    r"""``ldlf check [FILE...] [-e FORMULA...]``: 0 when everything parses, 1 if not.

    Every error of every file is printed on ``err`` as ``FILE:LINE:COL: message`` (with the
    offending line and a caret below unless ``--quiet``); a file without errors gets the
    summary line ``FILE: N formulas OK`` on ``out``.  A formula given with ``-e`` is
    reported as ``<formula>:1:COL: message``, or ``<formula>: OK (PPLTL)`` with its reading
    (LTLf/LDLf, PPLTL, or propositional).

    Example:
        >>> import argparse, io, pathlib, tempfile
        >>> p = pathlib.Path(tempfile.mkdtemp()) / "g.ltlf"
        >>> _ = p.write_text("a: F x\nb: G y @ -1\n")
        >>> cmd_check(argparse.Namespace(files=[str(p)], quiet=False), out=io.StringIO())
        0
    """
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    exprs = getattr(args, "expr", [])
    if not args.files and not exprs:
        usage = getattr(args, "usage", "")
        print(f"{usage}ldlf check: error: give FILE... or -e FORMULA", file=err)
        return EXIT_USAGE
    status = EXIT_OK
    for text in exprs:
        try:
            f = parse(text, filename="<formula>")
        except SourceError as e:
            status = EXIT_BAD_INPUT
            print(format_error(e, excerpt=not args.quiet), file=err)
            continue
        if not args.quiet:
            print(f"<formula>: OK ({_READINGS[reading(f)]})", file=out)
    for path in args.files:
        shown = "<stdin>" if path == "-" else path
        try:
            text = _read_stdin() if path == "-" else read_spec_text(path)
            specs, errors = scan_spec(text, filename=shown)
        except SourceError as e:  # unreadable file
            specs, errors = [], [e]
        if errors:
            status = EXIT_BAD_INPUT
            for error in errors:
                print(format_error(error, excerpt=not args.quiet), file=err)
            continue
        if not args.quiet:
            count = len(specs)
            print(f"{shown}: {count} formula{'' if count == 1 else 's'} OK", file=out)
    return status


def _read_stdin() -> str:
    """The standard input as a spec file's text: UTF-8, its errors located like a file's."""
    raw = getattr(sys.stdin, "buffer", None)
    if raw is not None:
        return decode_source(raw.read(), "<stdin>", SpecError)
    text = sys.stdin.read()  # a text stream without bytes (a test's StringIO)
    check_unicode(text, "<stdin>", SpecError)
    return text


# --- the parser and the entry point --------------------------------------------------------
def _version() -> str:
    try:
        from importlib.metadata import PackageNotFoundError, version
    except ImportError:  # pragma: no cover - Python without importlib.metadata
        return "unknown"
    try:
        return version("ldlf")
    except PackageNotFoundError:
        return "unknown (not installed)"


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ldlf",
        description="LTLf/LDLf on finite traces: check formula files, compile them to "
        "minimal DFAs, train agents on temporal goals.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    _add_check(sub)
    register_automata_commands(sub)  # compile, sat, equiv (ldlf/cli/automata_commands.py)
    # train: its parser does not import torch (ldlf/cli/train_command.py)
    from ldlf.cli.train_command import register as register_train_command

    register_train_command(sub)
    from ldlf.cli.lifecycle_commands import register as register_lifecycle_commands

    register_lifecycle_commands(sub)  # evaluate, plot (ldlf/cli/lifecycle_commands.py)
    return parser


#: the packages of the ``rl`` extra: without them ``train``, ``evaluate`` and ``plot`` say so
RL_EXTRA_MODULES = frozenset({"torch", "gymnasium", "matplotlib", "PIL", "networkx"})


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``ldlf`` command line.

    Args:
        argv: the arguments without the program name (``sys.argv[1:]`` when None).

    Returns:
        The exit status: 0 success, 1 bad input, 2 bad usage, 70 a bug (the traceback and
        a request to report it are printed).

    Example:
        >>> main(["check", "no/such/file.ltlf"])
        1
    """
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse has printed the usage error (or --help/--version)
        return e.code if isinstance(e.code, int) else EXIT_USAGE
    run: Command = args.run
    try:
        return run(args)
    except (LdlfError, OSError) as e:
        print(f"ldlf {args.command}: {error_message(e)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ModuleNotFoundError as e:
        if e.name is None or e.name.split(".")[0] not in RL_EXTRA_MODULES:
            return report_bug(args.command, sys.stderr)
        print(
            f"ldlf {args.command}: needs the rl extra (pip install 'ldlf[rl]'); "
            f"{e.name.split('.')[0]} is not installed",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    except MemoryError as e:
        # the frames that held the memory are gone by now, so printing works again
        done = "" if args.command == "train" else "; nothing written"
        detail = f": {e}" if str(e) else ""
        print(
            f"ldlf {args.command}: out of memory (the input needs more memory than this "
            f"process may use{detail}){done}",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    except Interrupted as e:  # SIGINT/SIGTERM while compile wrote its folder: all or nothing
        print(printable(f"ldlf {args.command}: {e}"), file=sys.stderr)
        return 128 + e.signum
    except KeyboardInterrupt:
        # compile has written nothing yet (write_all reports its own); train writes as it goes
        done = "interrupted, nothing written"
        if args.command == "train":
            out = getattr(args, "resume", None) or getattr(args, "out", None)
            done = "interrupted" + (
                f"; continue from the last checkpoint with: ldlf train --resume {out}"
                if out and (Path(out) / "checkpoint.pt").is_file()
                else ""
            )
        print(printable(f"ldlf {args.command}: {done}"), file=sys.stderr)
        return 130
    except Exception:  # not the user's input: a bug, shown as one
        return report_bug(args.command, sys.stderr)
