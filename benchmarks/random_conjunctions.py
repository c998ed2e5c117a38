"""Random conjunctions of LTLf clauses: the shape of real specifications, seeded.

An instance of size m is the conjunction of m clauses drawn from common specification
patterns (existence, absence, response, precedence, until, next-step response, mutual
exclusion, ...; Dwyer et al.'s patterns and Declare's templates) over a pool of 2m atoms,
each atom negated with probability 0.2.  Instance i of size m draws from
``random.Random(f"{seed}:{m}:{i}")``, so a (seed, m, i) triple is the same formula on
every machine.

For m = 1, 2, ... (or ``--sizes``) every instance is compiled by ldlf (a fresh worker
process per compile, CPU-time limit, as in ``benchmarks/compile.py``) and, when
``--lydia PATH`` is given, by Lydia's binary (its process CPU time from ``wait4``, which
includes its start-up of a few ms; a CPU-time rlimit stops it).  Sizes grow until at least
half of a size's instances time out for every tool (or ``--max-size``).

Printed (and written to ``benchmarks/results/random_conjunctions.md``/``.csv``): per size,
instances solved, median CPU ms and median minimal-DFA states of the solved ones, per tool;
then the median ldlf/Lydia ratio of CPU time (equivalently of per-state cost: both tools
produce the same minimal DFA) on the instances both solve, and any state-count disagreement.

Usage::

    PYTHONPATH=. python benchmarks/random_conjunctions.py --instances 10
    PYTHONPATH=. python benchmarks/random_conjunctions.py --lydia /path/to/lydia --seed 1
    PYTHONPATH=. python benchmarks/random_conjunctions.py --show 5 --sizes 3   # formulas only
"""

from __future__ import annotations

import argparse
import csv
import os
import random
import re
import resource
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import compile as bench  # noqa: E402  (benchmarks/compile.py: this script's folder is on sys.path)

OUT = Path(__file__).resolve().parent / "results"

# (pattern, number of atoms); {0}, {1}, {2} are literals.  "X" is the strong next, written
# "X[!]" for Lydia (whose "X" is the weak next).
PATTERNS: list[tuple[str, int]] = [
    ("F {0}", 1),  # existence
    ("G(!({0} & {1}))", 2),  # mutual exclusion
    ("G({0} -> F {1})", 2),  # response
    ("G({0} -> X {1})", 2),  # next-step response
    ("(!{1} U {0}) | G(!{1})", 2),  # precedence
    ("({0} U {1})", 2),  # until
    ("({0} R {1})", 2),  # release
    ("F({0} & X {1})", 2),  # sequence
    ("(F {0}) -> (F {1})", 2),  # responded existence
    ("G({0} -> X(G(!{1})))", 2),  # no more after
    ("G({0} -> ({1} | X {2}))", 3),  # bounded response
    ("F({0} & X(F {1}))", 2),  # ordered events
]


def literal(rng: random.Random, atom: str) -> str:
    return f"(!{atom})" if rng.random() < 0.2 else atom


def instance(seed: int, size: int, index: int) -> str:
    """The formula of instance ``index`` of size ``size`` (our syntax, X strong)."""
    rng = random.Random(f"{seed}:{size}:{index}")
    pool = [f"p{i}" for i in range(2 * size)]
    clauses = []
    for _ in range(size):
        pattern, arity = rng.choice(PATTERNS)
        atoms = rng.sample(pool, arity)
        clauses.append("(" + pattern.format(*(literal(rng, a) for a in atoms)) + ")")
    return " & ".join(clauses)


def to_lydia(text: str) -> str:
    """Our syntax to Lydia's: strong next ``X`` is ``X[!]`` there."""
    return re.sub(r"\bX\b(?!\[)", "X[!]", text)


_STATES = re.compile(r"Number of states\s+(\d+)")


def run_lydia(binary: str, text: str, timeout: float) -> tuple[str, int | None, float | None]:
    """Compile with Lydia: (status, states, CPU ms of its process)."""

    def limit() -> None:
        cap = int(timeout) + 1
        resource.setrlimit(resource.RLIMIT_CPU, (cap, cap + 1))

    proc = subprocess.Popen(
        [binary, "-l", "ltlf", "-s", "-i", to_lydia(text)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        preexec_fn=limit,
    )
    deadline = time.monotonic() + 10 * timeout + 30
    assert proc.stdout is not None
    out = b""
    while True:  # read while it runs (its log can be long), then reap it with its rusage
        chunk = proc.stdout.read1(65536) if time.monotonic() < deadline else b""
        if not chunk:
            break
        out += chunk
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = status
    cpu = 1000.0 * (usage.ru_utime + usage.ru_stime)
    m = _STATES.search(out.decode("utf-8", errors="replace"))
    if cpu > 1000.0 * timeout or (os.WIFSIGNALED(status) and m is None):
        return "timeout", None, cpu
    if m is None:
        return "fail", None, cpu
    return "ok", int(m.group(1)), cpu


@dataclass
class Row:
    size: int
    index: int
    tool: str
    status: str
    states: int | None
    ms: float | None
    formula: str


def run_size(
    seed: int, size: int, count: int, tools: dict[str, str | None], timeout: float, mem_mb: int
) -> list[Row]:
    rows = []
    for i in range(count):
        text = instance(seed, size, i)
        for tool, binary in tools.items():
            if tool == "ldlf":
                status, payload = bench.run_instance("ldlf", text, timeout, mem_mb)
                states = payload.get("states") if status == "ok" else None
                ms = 1000.0 * payload["cpu_seconds"] if status == "ok" else None
            else:
                assert binary is not None
                status, states, ms = run_lydia(binary, text, timeout)
            rows.append(Row(size, i, tool, status, states, ms, text))
            shown = f"{ms:.1f} ms, {states} states" if status == "ok" else status
            print(f"[m={size} #{i}] {tool}: {shown}", file=sys.stderr, flush=True)
    return rows


def report(rows: list[Row], tools: list[str], seed: int, timeout: float, count: int) -> str:
    sizes = sorted({r.size for r in rows})
    lines = [
        "# Random conjunctions of LTLf clauses",
        "",
        f"Generated {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}: seed {seed}, "
        f"{count} instances per size, {timeout:g} s CPU per instance, versions: "
        f"ldlf {bench.tool_version('ldlf')}.",
        "",
        "| m | "
        + " | ".join(f"{t} solved | {t} median ms | {t} median states" for t in tools)
        + (" | ldlf/Lydia median |" if "lydia" in tools else " |"),
        "|---:|" + "---:|---:|---:|" * len(tools) + ("---:|" if "lydia" in tools else ""),
    ]
    all_ratios: list[float] = []
    for m in sizes:
        cells = []
        for t in tools:
            ok = [r for r in rows if r.size == m and r.tool == t and r.status == "ok"]
            total = sum(1 for r in rows if r.size == m and r.tool == t)
            med = statistics.median(r.ms for r in ok) if ok else None
            st = statistics.median(r.states for r in ok) if ok else None
            cells.append(
                f"{len(ok)}/{total} | {'' if med is None else f'{med:.1f}'} | "
                f"{'' if st is None else f'{st:g}'}"
            )
        line = f"| {m} | " + " | ".join(cells)
        if "lydia" in tools:
            ratios = _ratios(rows, m)
            all_ratios += ratios
            line += f" | {statistics.median(ratios):.2f} ({len(ratios)})" if ratios else " | –"
        lines.append(line + " |")
    lines.append("")
    for t in tools:
        solved = sum(1 for r in rows if r.tool == t and r.status == "ok")
        lines.append(f"- {t}: {solved} of {sum(1 for r in rows if r.tool == t)} solved.")
    if all_ratios:
        big = _ratios(rows, None, min_ms=100.0)
        lines.append(
            f"- median ldlf/Lydia CPU-time ratio over the {len(all_ratios)} instances both "
            f"solve: {statistics.median(all_ratios):.2f}"
            + (
                f"; over the {len(big)} where Lydia needs ≥ 100 ms: {statistics.median(big):.2f}"
                if big
                else ""
            )
            + "."
        )
    bad = [
        (a, b)
        for a in rows
        for b in rows
        if a.tool == "ldlf"
        and b.tool == "lydia"
        and (a.size, a.index) == (b.size, b.index)
        and a.status == b.status == "ok"
        and a.states != b.states
    ]
    lines.append(
        "- state-count disagreements: "
        + (", ".join(f"m={a.size} #{a.index} ({a.states} vs {b.states})" for a, b in bad) or "none")
        + "."
    )
    return "\n".join(lines) + "\n"


def _ratios(rows: list[Row], size: int | None, min_ms: float = 0.0) -> list[float]:
    by = {(r.size, r.index, r.tool): r for r in rows}
    out = []
    for (m, i, t), a in by.items():
        if t != "ldlf" or (size is not None and m != size):
            continue
        b = by.get((m, i, "lydia"))
        ok = a.status == "ok" and b is not None and b.status == "ok"
        if ok and a.ms and b.ms and b.ms >= min_ms:
            out.append(a.ms / b.ms)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--instances", type=int, default=10, help="instances per size")
    ap.add_argument("--sizes", type=str, default=None, help="comma-separated sizes")
    ap.add_argument("--max-size", type=int, default=40)
    ap.add_argument("--timeout", type=float, default=10.0, help="CPU seconds per compile")
    ap.add_argument("--mem-mb", type=int, default=6144)
    ap.add_argument("--lydia", type=str, default=None, help="path of a Lydia binary")
    ap.add_argument("--show", type=int, default=0, help="print N formulas per size and stop")
    ap.add_argument("--out", type=Path, default=OUT, help="folder for the report ('-': none)")
    args = ap.parse_args(argv)
    sizes = [int(x) for x in args.sizes.split(",")] if args.sizes else range(1, args.max_size + 1)
    if args.show:
        for m in sizes:
            for i in range(args.show):
                print(f"m={m} #{i}: {instance(args.seed, m, i)}")
        return 0
    tools: dict[str, str | None] = {"ldlf": None}
    if args.lydia:
        tools["lydia"] = args.lydia
    rows: list[Row] = []
    live = dict(tools)
    for m in sizes:
        got = run_size(args.seed, m, args.instances, live, args.timeout, args.mem_mb)
        rows += got
        for t in list(live):
            solved = sum(1 for r in got if r.tool == t and r.status == "ok")
            if 2 * solved <= args.instances:  # at least half timed out: stop this tool
                del live[t]
        if not live:
            break
    text = report(rows, list(tools), args.seed, args.timeout, args.instances)
    print(text)
    if str(args.out) != "-":
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "random_conjunctions.md").write_text(text, encoding="utf-8")
        with (args.out / "random_conjunctions.csv").open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["size", "index", "tool", "status", "states", "cpu_ms", "formula"])
            for r in rows:
                w.writerow(
                    [r.size, r.index, r.tool, r.status, r.states or "", r.ms or "", r.formula]
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
