"""The automata subcommands of ``ldlf``: ``compile``, ``sat`` and ``equiv``.

Wired into :mod:`ldlf.cli` by one call, ``register(sub)``, on its subparsers.  Each
subcommand is one ``cmd_<name>(args, out, err) -> exit status`` function over the library
(:func:`ldlf.automata.compile`, :meth:`ldlf.automata.DFA.witness`,
:meth:`ldlf.automata.DFA.counterexample`).

Exit statuses: 0 success, 1 bad input (a formula or spec file that does not parse, a state
limit exceeded, Graphviz missing -- nothing is written then), 2 bad usage.  ``equiv``
follows ``cmp``: 0 equivalent, 1 not equivalent, 2 trouble (bad input or usage).

Formula text given on the command line is reported as ``<formula>:1:COL: message``, spec
files as ``FILE:LINE:COL: message``, each with the offending line and a caret.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO, TypeAlias

from ldlf import automata
from ldlf.automata import DFA
from ldlf.automata.export import graphviz_dot, render
from ldlf.cli.outputs import OutputError, write_all
from ldlf.cli.reporting import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_USAGE,
    error_message,
    format_error,
    printable,
)
from ldlf.errors import AutomatonError, ParseError, SourceError
from ldlf.formula import Formula
from ldlf.printer import atom_text
from ldlf.reader import parse
from ldlf.spec import RewardSpec, read_spec_text, scan_spec

__all__ = ["register", "cmd_compile", "cmd_sat", "cmd_equiv", "format_trace", "FORMATS"]

#: output formats of ``compile``; files are named ``<name>.<EXTENSIONS.get(fmt, fmt)>``
FORMATS = ("dot", "json", "svg", "png", "mona", "rm")
#: MONA's external format is a ``.dfa`` file; reward machines are text files
EXTENSIONS = {"mona": "dfa", "rm": "txt"}
#: a spec file with at least this many entries gets a progress indicator on stderr
PROGRESS_MIN = 10
FORMULA_SOURCE = "<formula>"

SubParsers: TypeAlias = "argparse._SubParsersAction[argparse.ArgumentParser]"


def register(sub: SubParsers) -> None:
    """Add ``compile``, ``sat`` and ``equiv`` to the ``ldlf`` subparsers.

    Example:
        >>> import argparse
        >>> parser = argparse.ArgumentParser(prog="ldlf")
        >>> register(parser.add_subparsers(dest="command"))
        >>> args = parser.parse_args(["sat", "a & !a"])
        >>> args.run(args, out=sys.stdout)
        unsatisfiable
        0
    """
    _add_compile(sub)
    _add_sat(sub)
    _add_equiv(sub)


# --- helpers -------------------------------------------------------------------------------
def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, found {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, found {text!r}")
    return value


def _report(e: SourceError, err: TextIO, filename: str | None = None) -> None:
    if filename is not None and e.filename is None:
        e = e.with_file(filename)
    print(format_error(e), file=err)


def _parse_formula(text: str, err: TextIO) -> Formula | None:
    """The formula of a command-line argument, or None after reporting its error."""
    try:
        return parse(text)
    except ParseError as e:
        _report(e, err, FORMULA_SOURCE)
        return None


def format_trace(trace: Sequence[frozenset[str]]) -> str:
    """One letter per line as ``{a, b}`` (atoms sorted), or ``(empty trace)``.

    Example:
        >>> print(format_trace([frozenset({"b", "a"}), frozenset(), frozenset({"red cell"})]))
        {a, b}
        {}
        {"red cell"}
    """
    if not trace:
        return "(empty trace)"
    return "\n".join("{" + ", ".join(atom_text(a) for a in sorted(x)) + "}" for x in trace)


def _export(dfa: DFA, fmt: str, hide_sink: bool, name: str, reward: float = 1.0) -> bytes:
    if fmt == "json":
        return dfa.to_json().encode()
    if fmt == "mona":
        return dfa.to_mona().encode()
    if fmt == "rm":  # the goal's reward on every step where it holds (reward_on="accepting")
        return dfa.to_rm(reward).encode()
    dot = dfa.to_dot(hide_sink=hide_sink, name=name)
    if fmt == "dot":
        return dot.encode()
    return render(dot, fmt)


# --- ldlf compile ----------------------------------------------------------------------------
def _add_compile(sub: SubParsers) -> None:
    p = sub.add_parser(
        "compile",
        help="compile formulas to minimal DFAs",
        description="Compile every entry of a spec file to DIR/<name>.<format> (all or "
        "nothing: if any entry fails, no file is written), or one formula (-e) "
        "to standard output.",
        epilog="The files are staged in DIR/.ldlf-staging-<pid>-*/ and moved in once all are "
        "ready; a failed move undoes the others.  SIGINT or SIGTERM while staging writes "
        "nothing; while moving, they wait for the last move (all files new).  Killed with "
        "SIGKILL while moving, DIR holds some new and some old files (each complete) and "
        "the staging folder, which the next compile into DIR removes.",
    )
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("file", nargs="?", metavar="FILE", help="a spec file")
    src.add_argument("-e", "--expr", metavar="FORMULA", help="compile one formula to stdout")
    p.add_argument("-o", "--output", metavar="DIR", help="the output folder (with FILE)")
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="dot",
        help="output format (default: dot; svg and png need Graphviz; mona: MONA's external "
        "DFA format, as mona -xw writes it; rm: reward-machine text with the entry's reward)",
    )
    p.add_argument(
        "--hide-sink",
        action="store_true",
        help="leave the rejecting sink out of DOT/SVG/PNG drawings",
    )
    p.add_argument(
        "--max-states",
        type=_positive_int,
        metavar="N",
        help="give up on a formula whose construction exceeds N states",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no summary table, no progress")
    p.set_defaults(run=cmd_compile, usage=p.format_usage())


@dataclass(frozen=True)
class _Compiled:
    spec: RewardSpec
    dfa: DFA
    data: bytes
    millis: float


def cmd_compile(
    args: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None
) -> int:
    """``ldlf compile``: FILE -o DIR (every entry, all or nothing), or -e FORMULA to stdout.

    Example:
        >>> import argparse, io
        >>> ns = argparse.Namespace(file=None, expr="F a", output=None, format="json",
        ...                         hide_sink=False, max_states=None, quiet=False)
        >>> buf = io.StringIO()
        >>> cmd_compile(ns, out=buf), '"num_states": 2' in buf.getvalue()
        (0, True)
    """
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    if args.expr is not None:
        if args.output is not None:
            return _usage(args, err, "-o/--output goes with FILE; -e writes to standard output")
        return _compile_expr(args, out, err)
    if args.output is None:
        return _usage(args, err, "FILE needs -o DIR (the folder for the automata)")
    if not args.output:
        return _usage(args, err, "-o needs a folder name (-o . for the current folder)")
    return _compile_file(args, out, err)


def _usage(args: argparse.Namespace, err: TextIO, message: str) -> int:
    print(f"{getattr(args, 'usage', '')}ldlf {args.command}: error: {message}".lstrip(), file=err)
    return EXIT_USAGE


def _graphviz_missing(args: argparse.Namespace, err: TextIO) -> bool:
    """Report up front (not as the first entry's failure) that SVG/PNG needs Graphviz."""
    if args.format not in ("svg", "png"):
        return False
    try:
        graphviz_dot(args.format)
    except AutomatonError as e:
        print(printable(f"ldlf compile: --format {args.format}: {e}"), file=err)
        return True
    return False


def _compile_expr(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    if _graphviz_missing(args, err):
        return EXIT_BAD_INPUT
    f = _parse_formula(args.expr, err)
    if f is None:
        return EXIT_BAD_INPUT
    try:
        dfa = automata.compile(f, max_states=args.max_states)
        data = _export(dfa, args.format, args.hide_sink, "dfa")
    except AutomatonError as e:
        print(f"ldlf compile: {error_message(e)}", file=err)
        return EXIT_BAD_INPUT
    if args.format == "png":
        buffer = getattr(out, "buffer", None)
        if buffer is None:
            return _usage(args, err, "PNG output needs a binary standard output")
        out.flush()
        buffer.write(data)
        buffer.flush()
    else:
        out.write(data.decode())
    return EXIT_OK


class _Progress:
    """``[i/n] name`` on stderr: one line each, or one rewritten line on a terminal."""

    def __init__(self, err: TextIO, total: int, enabled: bool) -> None:
        self.err = err
        self.total = total
        self.tty = enabled and err.isatty()
        self.enabled = enabled and (self.tty or total >= PROGRESS_MIN)
        self.width = 0

    def show(self, i: int, name: str) -> None:
        if not self.enabled:
            return
        text = f"[{i}/{self.total}] {name}"
        if self.tty:
            self.err.write("\r" + text.ljust(self.width))
            self.width = max(self.width, len(text))
        else:
            self.err.write(text + "\n")
        self.err.flush()

    def done(self) -> None:
        if self.enabled and self.tty:
            self.err.write("\r" + " " * self.width + "\r")
            self.err.flush()


def _compile_file(args: argparse.Namespace, out: TextIO, err: TextIO) -> int:
    path = args.file
    try:
        specs, errors = scan_spec(read_spec_text(path), filename=path)
    except SourceError as e:
        specs, errors = [], [e]
    if errors:
        for error in errors:
            _report(error, err)
        return EXIT_BAD_INPUT
    if _graphviz_missing(args, err):
        print(printable(f"ldlf compile: nothing written to {args.output}"), file=err)
        return EXIT_BAD_INPUT
    if not specs:
        print(
            printable(f"ldlf compile: warning: {path} has no formulas; no automata written"),
            file=err,
        )
    ext = EXTENSIONS.get(args.format, args.format)
    progress = _Progress(err, len(specs), enabled=not args.quiet)
    results: list[_Compiled] = []
    for i, spec in enumerate(specs, start=1):
        progress.show(i, spec.name)
        try:
            start = time.perf_counter()
            dfa = automata.compile(spec.formula, max_states=args.max_states)
            millis = (time.perf_counter() - start) * 1000  # the compiler's time, no export
            data = _export(dfa, args.format, args.hide_sink, spec.name, spec.reward)
        except AutomatonError as e:
            progress.done()
            print(
                printable(f"{path}:{spec.line}: entry '{spec.name}': {error_message(e)}"), file=err
            )
            print(printable(f"ldlf compile: nothing written to {args.output}"), file=err)
            return EXIT_BAD_INPUT
        results.append(_Compiled(spec, dfa, data, millis))
    progress.done()
    try:
        write_all(Path(args.output), [(f"{r.spec.name}.{ext}", r.data) for r in results])
    except OSError as e:
        reason = str(e) if isinstance(e, OutputError) else e.strerror or str(e)
        print(printable(f"ldlf compile: cannot write to {args.output}: {reason}"), file=err)
        print(printable(f"ldlf compile: nothing written to {args.output}"), file=err)
        return EXIT_BAD_INPUT
    if not args.quiet:
        _summary(results, out)
    return EXIT_OK


def _summary(results: list[_Compiled], out: TextIO) -> None:
    rows = [("name", "states", "transitions", "atoms", "time ms")]
    rows += [
        (
            r.spec.name,
            str(r.dfa.num_states),
            str(r.dfa.num_transitions),
            str(len(r.dfa.atoms)),
            f"{r.millis:.1f}",
        )
        for r in results
    ]
    widths = [max(len(row[i]) for row in rows) for i in range(5)]
    for row in rows:
        cells = [row[0].ljust(widths[0])] + [
            c.rjust(w) for c, w in zip(row[1:], widths[1:], strict=True)
        ]
        print("  ".join(cells).rstrip(), file=out)


# --- ldlf sat --------------------------------------------------------------------------------
def _add_sat(sub: SubParsers) -> None:
    p = sub.add_parser(
        "sat",
        help="a shortest trace satisfying a formula",
        description="Print a shortest trace that satisfies FORMULA, one letter per line as "
        "{a, b} ('(empty trace)' for the empty one), or 'unsatisfiable'. "
        "Exit status 0 either way.",
    )
    p.add_argument("formula", metavar="FORMULA")
    p.add_argument(
        "--max-states",
        type=_positive_int,
        metavar="N",
        help="give up when the construction exceeds N states",
    )
    p.set_defaults(run=cmd_sat)


def cmd_sat(args: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """``ldlf sat FORMULA``: a shortest witness, or ``unsatisfiable``.

    Example:
        >>> import argparse
        >>> cmd_sat(argparse.Namespace(formula="a & X b", max_states=None), out=sys.stdout)
        {a}
        {b}
        0
    """
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    f = _parse_formula(args.formula, err)
    if f is None:
        return EXIT_BAD_INPUT
    try:
        trace = automata.compile(f, max_states=args.max_states).witness()
    except AutomatonError as e:
        print(f"ldlf sat: {error_message(e)}", file=err)
        return EXIT_BAD_INPUT
    print("unsatisfiable" if trace is None else format_trace(trace), file=out)
    return EXIT_OK


# --- ldlf equiv ------------------------------------------------------------------------------
def _add_equiv(sub: SubParsers) -> None:
    p = sub.add_parser(
        "equiv",
        help="are two formulas equivalent?",
        description="Print 'equivalent', or a shortest trace that satisfies exactly one of "
        "the two formulas and which one.  Exit status like cmp: 0 equivalent, "
        "1 not equivalent, 2 trouble (a formula that does not parse, bad usage).",
    )
    # not F and G: those are operators (ldlf equiv "G F p" "F G p")
    p.add_argument("left", metavar="LEFT", help="the first formula")
    p.add_argument("right", metavar="RIGHT", help="the second formula")
    p.add_argument(
        "--max-states",
        type=_positive_int,
        metavar="N",
        help="give up when a construction exceeds N states",
    )
    p.set_defaults(run=cmd_equiv)


EQUIV_SAME, EQUIV_DIFFERENT, EQUIV_TROUBLE = 0, 1, 2


def cmd_equiv(
    args: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None
) -> int:
    """``ldlf equiv LEFT RIGHT``: 0 and ``equivalent``, or 1 and a distinguishing trace.

    Example:
        >>> import argparse
        >>> cmd_equiv(argparse.Namespace(left="F F a", right="F a", max_states=None),
        ...           out=sys.stdout)
        equivalent
        0
    """
    out = sys.stdout if out is None else out
    err = sys.stderr if err is None else err
    left = _parse_formula(args.left, err)
    right = _parse_formula(args.right, err)
    if left is None or right is None:
        return EQUIV_TROUBLE
    try:
        a = automata.compile(left, max_states=args.max_states)
        b = automata.compile(right, max_states=args.max_states)
        trace = a.counterexample(b, max_states=args.max_states)
    except AutomatonError as e:
        print(f"ldlf equiv: {error_message(e)}", file=err)
        return EQUIV_TROUBLE
    if trace is None:
        print("equivalent", file=out)
        return EQUIV_SAME
    which, other = ("first", "second") if a.accepts(trace) else ("second", "first")
    print(f"not equivalent: this trace satisfies the {which} formula, not the {other}", file=out)
    print(format_trace(trace), file=out)
    return EQUIV_DIFFERENT
