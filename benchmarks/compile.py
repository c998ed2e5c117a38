"""Compile-time benchmark: ldlf against the peer tools LTLf2DFA and FLLOAT, in one run.

For every formula family in the benchmark folder (``# n0=K`` header, then one formula per
line, line i after the header having size n0+i) and every tool, the formulas are compiled
for n = n0, n0+1, … until the tool's first timeout or failure on that family (or the
family's last line, or ``--max-n``).  Each compile runs in a fresh Python process with its
own temporary working directory; the process first imports the tool and builds its parser
objects, says "ready", and only then receives the formula, so the timeout (``--timeout``,
default 10 s) and the reported time cover the tool's own parse + construction only, not
interpreter start-up or imports.  By default both are CPU time (worker + children, i.e.
MONA), which other load on a shared machine hardly changes; ``--clock wall`` uses elapsed
time instead.  ``--jobs J`` runs J (family, tool) pairs at once (CPU clock only).

Outputs (stdout, and ``benchmarks/results/compile.md`` + ``compile.csv`` + ``compile.json``
(run header and parameters) + ``compile.png`` if matplotlib is installed; progress lines go
to stderr):

1. the largest n compiled within the timeout per family and tool;
2. per-instance times at a few n (states, ms per tool);
3. the median ldlf/peer time ratio over the instances both solve, per family;
4. every state-count disagreement between tools (a correctness bug somewhere).

State counts compared: the number of states of the complete minimal DFA, sink included.
ldlf: ``dfa.num_states``; FLLOAT: ``len(to_automaton().states)`` (determinised and
minimised by pythomata, complete); LTLf2DFA: numeric nodes of its DOT output, which are
MONA's states 1…N-1 (state 0, MONA's extra initial state, is dropped by LTLf2DFA itself;
the plaintext ``init`` node only marks the initial state and is not counted).

Usage::

    PYTHONPATH=. python benchmarks/compile.py                  # everything
    PYTHONPATH=. python benchmarks/compile.py --families e_pattern,u_left --tools ldlf \\
        --timeout 5 --max-n 8
    PYTHONPATH=. python benchmarks/compile.py --jobs 3 --from-csv benchmarks/results/compile.csv
                                                                # re-render, no compiling

The peers are optional (``pip install ".[bench]"``; LTLf2DFA also needs the ``mona``
binary): a missing one shows "not installed" in its column.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import importlib.metadata
import importlib.util
import json
import os
import platform
import re
import select
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import peers  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
DEFAULT_BENCH_DIR = Path(os.environ.get("LDLF_BENCH_DIR", REPO / "benchmarks" / "families"))
DEFAULT_OUT = REPO / "benchmarks" / "results"
TOOL_TITLE = {"ldlf": "ldlf", "ltlf2dfa": "LTLf2DFA", "flloat": "FLLOAT", "lydia": "Lydia"}
TOOL_COLOR = {
    "ldlf": "tab:blue",
    "ltlf2dfa": "tab:orange",
    "flloat": "tab:green",
    "lydia": "tab:red",
}
SETUP_TIMEOUT = 120.0  # seconds allowed for a worker's imports, on a loaded machine
TABLE_N = (1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20)


@dataclass
class Family:
    """A formula family: name and its instances ``(n, formula)`` in increasing n."""

    name: str
    instances: list[tuple[int, str]]


@dataclass
class Result:
    """The outcome of one compile.

    ``status`` is ``ok``, ``timeout``, ``fail`` (crash, error or garbage output),
    ``unsupported`` (the peer cannot express the formula) or ``missing`` (not installed).
    ``ms`` is the time on the run's clock (CPU or wall), also kept as ``cpu_ms``/``wall_ms``.
    """

    family: str
    n: int
    tool: str
    status: str
    states: int | None = None
    ms: float | None = None
    wall_ms: float | None = None
    cpu_ms: float | None = None
    error: str = ""
    formula: str = ""


@dataclass
class Run:
    """All results of a benchmark run, with what is needed to report it."""

    families: list[Family]
    tools: list[str]
    timeout: float
    clock: str = "cpu"
    jobs: int = 1
    started: str = ""  # ldlf version and load average when the run started
    header: str = ""  # the report's opening paragraphs (kept when re-rendering from CSV)
    results: dict[tuple[str, str, int], Result] = field(default_factory=dict)
    stop: dict[tuple[str, str], Result | None] = field(default_factory=dict)
    cap: dict[str, int] = field(default_factory=dict)


def load_family(path: Path) -> Family:
    """Read a family file: ``#`` comments, a ``# n0=K`` header, one formula per line."""
    n0: int | None = None
    formulas: list[str] = []
    for line in path.read_text(encoding="utf-8").splitlines():
        stripped = line.strip()
        if stripped.startswith("#"):
            m = re.search(r"\bn0\s*=\s*(\d+)", stripped)
            if m and n0 is None:
                n0 = int(m.group(1))
            continue
        if stripped:
            formulas.append(stripped)
    if n0 is None:
        raise ValueError(f"{path}: no '# n0=K' header")
    return Family(path.stem, [(n0 + i, f) for i, f in enumerate(formulas)])


def tool_missing(tool: str) -> str | None:
    """Why ``tool`` cannot run here (``None`` if it can), without importing it."""
    if tool == "ldlf":
        return None
    if tool == "lydia":
        binary = os.environ.get(peers.LYDIA_ENV, "")
        return None if binary and os.access(binary, os.X_OK) else "not installed (--lydia PATH)"
    if importlib.util.find_spec(tool) is None:
        return "not installed"
    if tool == "ltlf2dfa" and shutil.which("mona") is None:
        return "not installed (mona)"
    return None


def tool_version(tool: str) -> str:
    """Installed version of a tool (ldlf: the git commit of the checkout)."""
    if tool == "ldlf":
        try:
            rev = subprocess.run(
                ["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                capture_output=True,
                text=True,
                check=True,
            ).stdout.strip()
            dirty = subprocess.run(
                ["git", "-C", str(REPO), "status", "--porcelain", "automata", "ldlf", "grammar"],
                capture_output=True,
                text=True,
                check=True,
            ).stdout.strip()
            return f"git {rev}{' + uncommitted changes' if dirty else ''}"
        except (OSError, subprocess.CalledProcessError):
            return "unknown"
    if tool == "lydia":
        binary = os.environ.get(peers.LYDIA_ENV, "")
        if not binary:
            return "not installed"
        try:
            out = subprocess.run(
                [binary, "-V", "-l", "ltlf", "-i", "true"],
                capture_output=True,
                text=True,
                check=False,
            )
        except OSError:
            return "not installed"
        return out.stdout.strip().split()[-1] if out.stdout.strip() else "unknown"
    try:
        return importlib.metadata.version(tool)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def _process_table() -> dict[int, tuple[int, float]]:
    """``pid -> (ppid, cpu seconds)`` for every process, from /proc.

    The CPU time is utime+stime+cutime+cstime: a process's own time, plus that of its
    children it has already reaped, so summing over a live process tree counts every
    process of the tree exactly once.
    """
    tick = os.sysconf("SC_CLK_TCK")
    table: dict[int, tuple[int, float]] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="utf-8") as fh:
                stat = fh.read()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        # after the command: state ppid pgrp session tty tpgid flags minflt cminflt majflt
        # cmajflt utime stime cutime cstime ...
        cpu = sum(int(x) for x in fields[11:15]) / tick
        table[int(entry)] = (int(fields[1]), cpu)
    return table


def _tree(pid: int, table: dict[int, tuple[int, float]]) -> list[int]:
    """``pid`` and all its live descendants, parents before children."""
    children: dict[int, list[int]] = {}
    for child, (ppid, _) in table.items():
        children.setdefault(ppid, []).append(child)
    out = [pid]
    todo = [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def _tree_cpu(pid: int) -> float:
    """CPU seconds used so far by ``pid`` and everything it started (e.g. MONA)."""
    table = _process_table()
    return sum(table[p][1] for p in _tree(pid, table) if p in table)


def _kill_tree(proc: subprocess.Popen[bytes]) -> None:
    """Kill a worker and everything it started (MONA runs in its own session)."""
    for pid in reversed(_tree(proc.pid, _process_table())):
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


class _LineReader:
    """Reads lines from a worker's stdout without blocking past a deadline."""

    def __init__(self, proc: subprocess.Popen[bytes]) -> None:
        assert proc.stdout is not None
        self.fd = proc.stdout.fileno()
        self.buf = b""
        self.eof = False

    def poll(self, wait: float) -> str | None:
        """A complete line if one arrives within ``wait`` seconds (or the rest at EOF)."""
        if b"\n" not in self.buf and not self.eof:
            ready, _, _ = select.select([self.fd], [], [], max(wait, 0.0))
            if ready:
                chunk = os.read(self.fd, 65536)
                self.buf += chunk
                self.eof = not chunk
        if b"\n" in self.buf:
            line, self.buf = self.buf.split(b"\n", 1)
            return line.decode("utf-8", errors="replace")
        if self.eof:
            rest, self.buf = self.buf, b""
            return rest.decode("utf-8", errors="replace")
        return None


def run_instance(
    tool: str, text: str, timeout: float, mem_mb: int, clock: str = "cpu"
) -> tuple[str, dict]:
    """Compile ``text`` (already in the tool's syntax) in a fresh worker process.

    ``clock="cpu"``: the timeout is on the CPU time of the worker and its children (MONA)
    since it received the formula, so that other load on the machine does not cause
    timeouts (a wall-clock safety limit of ``10 * timeout + 30`` s still applies);
    ``clock="wall"``: on elapsed time.

    Returns ``(status, payload)`` with status ``ok`` (payload has ``states``, ``seconds``
    and ``cpu_seconds``), ``timeout`` or ``fail`` (payload has ``error``) or ``missing``.
    """
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH")) if p)

    def limit_memory() -> None:
        import resource  # noqa: PLC0415

        limit = mem_mb * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    with tempfile.TemporaryDirectory(prefix=f"ldlf-bench-{tool}-") as workdir:
        proc = subprocess.Popen(
            [sys.executable, str(Path(peers.__file__).resolve()), "--worker", tool],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            cwd=workdir,
            env=env,
            start_new_session=True,
            preexec_fn=limit_memory,
        )
        reader = _LineReader(proc)
        line: str | None = None
        try:
            setup_deadline = time.monotonic() + SETUP_TIMEOUT
            while line is None and time.monotonic() < setup_deadline:
                line = reader.poll(setup_deadline - time.monotonic())
            if line is None or line.strip() != "ready":
                return _finish_failure(proc, line, "worker did not get ready")
            assert proc.stdin is not None
            cpu0 = _tree_cpu(proc.pid)
            start = time.monotonic()
            proc.stdin.write(text.encode("utf-8") + b"\n")
            proc.stdin.close()
            wall_limit = timeout if clock == "wall" else 10 * timeout + 30
            line = None
            while line is None:
                line = reader.poll(0.05)
                if line is not None:
                    break
                over_cpu = clock == "cpu" and _tree_cpu(proc.pid) - cpu0 > timeout
                if over_cpu or time.monotonic() - start > wall_limit:
                    _kill_tree(proc)
                    what = "CPU" if over_cpu else "wall-clock"
                    return "timeout", {
                        "error": f"> {timeout:g} s {what}"
                        if over_cpu
                        else f"> {wall_limit:g} s {what}"
                    }
            try:
                payload = json.loads(line)
            except json.JSONDecodeError:
                return _finish_failure(proc, line, "garbage output")
            proc.wait(timeout=30)
        except (OSError, subprocess.SubprocessError) as exc:
            _kill_tree(proc)
            return "fail", {"error": f"{type(exc).__name__}: {exc}"}
        finally:
            if proc.poll() is None:
                _kill_tree(proc)
            for stream in (proc.stdout, proc.stderr):
                if stream is not None:
                    stream.close()
    if not isinstance(payload, dict):
        return "fail", {"error": f"garbage output: {line[:200]!r}"}
    if payload.get("missing"):
        return "missing", payload
    if payload.get("ok") is not True:
        return "fail", {"error": str(payload.get("error", "unknown error"))}
    states, seconds = payload.get("states"), payload.get("seconds")
    cpu = payload.get("cpu_seconds")
    if (
        not isinstance(states, int)
        or states < 1
        or not isinstance(seconds, float | int)
        or not isinstance(cpu, float | int)
    ):
        return "fail", {"error": f"garbage output: {line[:200]!r}"}
    used = cpu if clock == "cpu" else seconds
    if used > timeout:  # finished, but beyond the limit by its own clock
        return "timeout", {"error": f"{used:.1f} s > {timeout:g} s"}
    return "ok", payload


def _finish_failure(proc: subprocess.Popen[bytes], line: str | None, what: str) -> tuple[str, dict]:
    """Kill a misbehaving worker and describe its failure (with the end of its stderr)."""
    _kill_tree(proc)
    err = ""
    if proc.stderr is not None:
        try:
            err = proc.stderr.read().decode("utf-8", errors="replace").strip()
        except (OSError, ValueError):
            err = ""
    tail = err.splitlines()[-1] if err else ""
    detail = f"{what}: {line.strip()[:200]!r}" if line else what
    return "fail", {"error": f"{detail} {tail[:300]}".strip()}


def _run_pair(
    fam: Family,
    tool: str,
    instances: list[tuple[int, str]],
    timeout: float,
    mem_mb: int,
    clock: str,
    missing: str | None,
) -> tuple[list[Result], Result | None]:
    """One tool on one family: increasing n until the first timeout or failure.

    Returns the results in order of n and the result that stopped the tool (``None`` if
    every instance compiled).
    """
    if missing:
        print(f"[{fam.name}] {tool}: {missing}", file=sys.stderr, flush=True)
        first = instances[0][0] if instances else 0
        res = Result(fam.name, first, tool, "missing", error=missing)
        return [res], res
    results: list[Result] = []
    for n, formula in instances:
        res = Result(fam.name, n, tool, "fail", formula=formula)
        try:
            text = peers.translate(formula, tool)
        except peers.Unsupported as exc:
            res.status, res.error = "unsupported", str(exc)
        except peers.SyntaxProblem as exc:
            res.error = f"translation: {exc}"
        else:
            status, payload = run_instance(tool, text, timeout, mem_mb, clock)
            res.status = status
            res.error = " ".join(str(payload.get("error", "")).split())
            if status == "ok":
                res.states = int(payload["states"])
                res.wall_ms = 1000.0 * float(payload["seconds"])
                res.cpu_ms = 1000.0 * float(payload["cpu_seconds"])
                res.ms = res.cpu_ms if clock == "cpu" else res.wall_ms
        results.append(res)
        shown = (
            f"{res.cpu_ms:.1f} ms CPU, {res.wall_ms:.1f} ms wall, {res.states} states"
            if res.status == "ok"
            else f"{res.status} {res.error}".strip()
        )
        print(f"[{fam.name}] {tool} n={n}: {shown}", file=sys.stderr, flush=True)
        if res.status != "ok":
            return results, res
    return results, None


def benchmark(
    families: list[Family],
    tools: list[str],
    timeout: float,
    max_n: int | None,
    mem_mb: int,
    clock: str = "cpu",
    jobs: int = 1,
) -> Run:
    """Run every tool on every family, increasing n until the first timeout or failure.

    With ``jobs > 1`` that many (family, tool) pairs run at the same time (each still one
    compile at a time, in increasing n); use it only with the CPU clock.
    """
    run = Run(
        families,
        tools,
        timeout,
        clock,
        jobs,
        started=f"ldlf {tool_version('ldlf')}, load average {os.getloadavg()[0]:.2f}",
    )
    missing = {tool: tool_missing(tool) for tool in tools}
    pairs = []
    for fam in families:
        instances = [(n, f) for n, f in fam.instances if max_n is None or n <= max_n]
        run.cap[fam.name] = instances[-1][0] if instances else 0
        pairs += [(fam, tool, instances) for tool in tools]
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = [
            pool.submit(_run_pair, fam, tool, inst, timeout, mem_mb, clock, missing[tool])
            for fam, tool, inst in pairs
        ]
        outcomes = [fut.result() for fut in futures]
    for (fam, tool, _), (results, stop) in zip(pairs, outcomes, strict=True):
        run.stop[(fam.name, tool)] = stop
        for res in results:
            run.results[(fam.name, tool, res.n)] = res
    return run


def load_csv(
    path: Path,
    families: list[Family],
    tools: list[str],
    timeout: float,
    max_n: int | None,
    clock: str,
    jobs: int,
) -> Run:
    """Rebuild a :class:`Run` from a results CSV (to re-render the report without rerunning).

    A tool stopped on a family at its last row there if that row is not ``ok``.  The run's
    header and parameters (timeout, clock, jobs) come from ``compile.json`` next to the CSV
    when present, else from the arguments (pass the original ones).
    """
    run = Run(families, tools, timeout, clock, jobs, started=f"re-rendered from {path}")
    meta_path = path.with_suffix(".json")
    if meta_path.exists():  # the original run's header and parameters
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
        run.timeout = float(meta.get("timeout", timeout))
        run.clock = str(meta.get("clock", clock))
        run.jobs = int(meta.get("jobs", jobs))
        run.header = (
            str(meta.get("header", "")) + "\n\n(Re-rendered from the CSV at "
            f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}.)"
        )
    by_name = {fam.name: fam for fam in families}
    for fam in families:
        ns = [n for n, _ in fam.instances if max_n is None or n <= max_n]
        run.cap[fam.name] = ns[-1] if ns else 0
        for tool in tools:
            run.stop[(fam.name, tool)] = None
    with path.open(encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            if row["family"] not in by_name or row["tool"] not in tools:
                continue
            res = Result(
                row["family"],
                int(row["n"]),
                row["tool"],
                row["status"],
                states=int(row["states"]) if row["states"] else None,
                cpu_ms=float(row["cpu_ms"]) if row["cpu_ms"] else None,
                wall_ms=float(row["wall_ms"]) if row["wall_ms"] else None,
                error=row["error"],
                formula=row["formula"],
            )
            res.ms = res.cpu_ms if clock == "cpu" else res.wall_ms
            run.results[(res.family, res.tool, res.n)] = res
            run.stop[(res.family, res.tool)] = None if res.status == "ok" else res
    return run


# --------------------------------------------------------------------------------------
# Reporting
# --------------------------------------------------------------------------------------
def largest_n_cell(run: Run, fam: Family, tool: str) -> str:
    """The "largest n within the timeout" cell for one family and tool."""
    stop = run.stop.get((fam.name, tool))
    if stop is not None and stop.status == "missing":
        return stop.error or "not installed"
    if stop is not None and stop.status == "unsupported":
        return "–"
    solved = [
        n
        for (f, t, n), r in run.results.items()
        if f == fam.name and t == tool and r.status == "ok"
    ]
    best = max(solved) if solved else None
    if stop is None:
        return f"≥ {best}" if best is not None else "–"
    why = "t/o" if stop.status == "timeout" else "fail"
    return f"{best if best is not None else 'none'} ({why} at {stop.n})"


def _time_cell(res: Result | None) -> str:
    if res is None:
        return ""
    if res.status == "ok" and res.ms is not None:
        return f"{res.ms:.1f}" if res.ms < 100 else f"{res.ms:.0f}"
    return {"timeout": "t/o", "fail": "fail", "unsupported": "–", "missing": "n/i"}.get(
        res.status, res.status
    )


def disagreements(run: Run) -> list[tuple[Family, int, str, dict[str, int]]]:
    """Instances where two tools that both finished report different state counts."""
    out = []
    for fam in run.families:
        for n, formula in fam.instances:
            counts = {
                t: r.states
                for t in run.tools
                if (r := run.results.get((fam.name, t, n))) is not None
                and r.status == "ok"
                and r.states is not None
            }
            if len(set(counts.values())) > 1:
                out.append((fam, n, formula, counts))
    return out


def median_ratios(run: Run, fam: Family, peer: str) -> tuple[float | None, int]:
    """Median of ldlf ms / peer ms over the family's instances both solved, and how many."""
    ratios = []
    for n, _ in fam.instances:
        a = run.results.get((fam.name, "ldlf", n))
        b = run.results.get((fam.name, peer, n))
        if (
            a
            and b
            and a.status == b.status == "ok"
            and a.ms is not None
            and b.ms is not None
            and b.ms > 0
        ):
            ratios.append(a.ms / b.ms)
    return (statistics.median(ratios) if ratios else None), len(ratios)


def run_header(run: Run, command: str) -> str:
    """The report's opening paragraphs: command, timeout, machine, versions."""
    return (
        f"Generated {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} by `{command}`; "
        f"timeout {run.timeout:g} s of {'CPU' if run.clock == 'cpu' else 'wall-clock'} "
        f"time per instance (tool-internal parse + construction), "
        f"one process and temporary working directory per compile, "
        f"{'one compile at a time' if run.jobs == 1 else f'{run.jobs} compiles at a time'}."
        "\n\n"
        f"Machine: {platform.machine()}, {os.cpu_count()} CPUs, Linux {platform.release()}, "
        f"Python {platform.python_version()}, load average at the end "
        f"{os.getloadavg()[0]:.2f} (other work may share the machine).  Versions at the end: "
        + ", ".join(f"{TOOL_TITLE[t]} {tool_version(t)}" for t in peers.TOOLS)
        + f"; at the start: {run.started}."
    )


def report(run: Run, table_n: tuple[int, ...], command: str) -> str:
    """The Markdown report (all four tables and the notes)."""
    tools = run.tools
    lines: list[str] = [
        "# Compile benchmark: " + " vs ".join(TOOL_TITLE[t] for t in tools),
        "",
        run.header or run_header(run, command),
        "",
        "## 1. Largest n compiled within the timeout",
        "",
        "`≥ N`: every instance up to the family's last line (or `--max-n`) compiled; "
        "`K (t/o at K+1)`: first timeout; `fail`: crash or error; `–`: the tool cannot "
        "express the family.",
        "",
        "| family | " + " | ".join(TOOL_TITLE[t] for t in tools) + " |",
        "|---|" + "---|" * len(tools),
    ]
    for fam in run.families:
        cells = [largest_n_cell(run, fam, t) for t in tools]
        lines.append(f"| {fam.name} | " + " | ".join(cells) + " |")
    close = [
        r
        for r in run.results.values()
        if r.status == "ok" and r.ms is not None and r.ms > 800 * run.timeout
    ]
    if close:
        lines += [
            "",
            "Close to the limit (over 80 % of the timeout, so these cells can move "
            "by one between runs): "
            + "; ".join(
                f"{r.family} {TOOL_TITLE[r.tool]} n={r.n} {r.ms / 1000:.1f} s" for r in close
            )
            + ".",
        ]

    clock = "CPU" if run.clock == "cpu" else "wall-clock"

    lines += [
        "",
        f"## 2. Per-instance compile times ({clock} ms)",
        "",
        "`states`: ldlf's minimal DFA size (complete, sink included); a `≠` marks a "
        "disagreement (section 4).  Empty: not run because the tool already stopped on "
        "a smaller n.",
        "",
        "| family | n | states | " + " | ".join(f"{TOOL_TITLE[t]} ms" for t in tools) + " |",
        "|---|---:|---:|" + "---:|" * len(tools),
    ]
    bad = {(fam.name, n) for fam, n, _, _ in disagreements(run)}
    for fam in run.families:
        ns = [n for n, _ in fam.instances if n <= run.cap.get(fam.name, 0)]
        picked = [n for n in ns if n in table_n or n == ns[0]]
        for n in picked:
            rs = {t: run.results.get((fam.name, t, n)) for t in tools}
            if all(r is None for r in rs.values()):
                continue
            states = next(
                (str(r.states) for r in rs.values() if r is not None and r.status == "ok"), ""
            )
            if (fam.name, n) in bad:
                states = "≠ " + "/".join(
                    f"{r.states}" for r in rs.values() if r is not None and r.status == "ok"
                )
            lines.append(
                f"| {fam.name} | {n} | {states} | "
                + " | ".join(_time_cell(rs[t]) for t in tools)
                + " |"
            )

    peer_tools = [t for t in tools if t != "ldlf"]
    lines += [
        "",
        "## 3. Median time ratio ldlf / peer (instances both solve)",
        "",
        "Below 1: ldlf is faster.  `(k)`: number of instances in the median.",
        "",
    ]
    if "ldlf" in tools and peer_tools:
        lines += [
            "| family | " + " | ".join(f"ldlf / {TOOL_TITLE[t]}" for t in peer_tools) + " |",
            "|---|" + "---:|" * len(peer_tools),
        ]
        for fam in run.families:
            cells = []
            for peer in peer_tools:
                med, k = median_ratios(run, fam, peer)
                cells.append(f"{med:.3g} ({k})" if med is not None else "–")
            lines.append(f"| {fam.name} | " + " | ".join(cells) + " |")
    else:
        lines.append("(needs ldlf and at least one peer in `--tools`)")

    lines += ["", "## 4. State-count disagreements", ""]
    dis = disagreements(run)
    if not dis:
        lines.append(
            "None: wherever two or more tools finished, they report the same number of states."
        )
    else:
        lines.append(f"**!!! {len(dis)} DISAGREEMENT(S): a correctness bug in some tool !!!**")
        lines.append("")
        lines += ["| family | n | counts | formula |", "|---|---:|---|---|"]
        for fam, n, formula, counts in dis:
            shown = ", ".join(f"{TOOL_TITLE[t]} {c}" for t, c in counts.items())
            lines.append(f"| {fam.name} | {n} | {shown} | `{formula}` |")

    failures = [r for r in run.results.values() if r.status == "fail"]
    if failures:
        lines += ["", "## Failures (crash, error or garbage output)", ""]
        for r in failures:
            lines.append(f"- {r.family} n={r.n} {TOOL_TITLE[r.tool]}: {r.error[:300]}")

    lines += [
        "",
        "## What is compared",
        "",
        "- States: complete minimal DFA, sink included, initial state included. "
        "ldlf `dfa.num_states`; FLLOAT `len(formula.to_automaton().states)` "
        "(pythomata's determinised, minimised, complete DFA); LTLf2DFA: the numeric "
        "nodes of the DOT from `formula.to_dfa()`, i.e. MONA's states 1…N-1 — MONA's "
        "extra initial state 0 is already dropped by LTLf2DFA and the plaintext `init` "
        "node is only the initial-state arrow.",
        "- Time: measured inside the worker around parse + construction, both as CPU "
        "time (`time.process_time()` plus finished children's CPU time, i.e. MONA's) and "
        f"as wall-clock time (`time.perf_counter()`); the tables show {clock} time, the "
        "CSV both (`automata.compile(text)`; `parser(text).to_dfa()` incl. the MONA run; "
        "`parser(text).to_automaton()`), after imports and after building each "
        'tool\'s parser object (ldlf: one `ldlf.parse("true")`).',
        f"- Timeout: {clock} time of the worker and all its children (MONA), from "
        "handing the formula to the ready worker (CPU mode also has a wall-clock safety "
        "limit of 10 × timeout + 30 s); then the worker and everything it started is "
        "killed.  LTLf2DFA's working file "
        "`automa.mona` is redirected from its package folder to the worker's "
        "temporary directory (its module constant `PACKAGE_DIR`).",
        "- Empty trace: the tools do not agree on it (e.g. LTLf2DFA accepts ε for "
        "`true`, giving 1 state where ldlf and FLLOAT have 2; FLLOAT rejects ε for `!a`, "
        "ldlf and LTLf2DFA accept it), so a one-state difference can come from that "
        "convention alone; the initial state's acceptance is not compared.",
        "- Translation: `benchmarks/peers.py` reads our syntax and prints each peer's "
        "(fully parenthesised; FLLOAT LDLf tests `?φ` before the formula). LTLf2DFA "
        "has no LDLf: `–`.",
        "- Lydia (`--lydia PATH`, a binary built from source): `lydia -l ltlf|ldlf -s -i "
        "FORMULA`, strong next written `X[!]`, `last` as `X(false)`, LDLf text as it is; "
        "its time is the CPU time of its whole process as a finished child of the worker "
        "(start-up, a few ms, included); states from its summary line.",
        "",
    ]
    return "\n".join(lines)


def write_csv(run: Run, path: Path) -> None:
    """One row per compile attempted."""
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(
            ["family", "n", "tool", "status", "states", "cpu_ms", "wall_ms", "error", "formula"]
        )
        for r in run.results.values():
            w.writerow(
                [
                    r.family,
                    r.n,
                    r.tool,
                    r.status,
                    "" if r.states is None else r.states,
                    "" if r.cpu_ms is None else f"{r.cpu_ms:.3f}",
                    "" if r.wall_ms is None else f"{r.wall_ms:.3f}",
                    r.error,
                    r.formula,
                ]
            )


def plot_csv(csv_path: Path, png_path: Path) -> bool:
    """Plot time against n per family (one line per tool, log scale) from a results CSV.

    Returns ``False`` (and writes nothing) when matplotlib is not installed.
    """
    try:
        import matplotlib  # noqa: PLC0415

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt  # noqa: PLC0415
    except ImportError:
        return False
    series: dict[str, dict[str, list[tuple[int, float]]]] = {}
    with csv_path.open(encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            if row["status"] == "ok" and row["cpu_ms"]:
                fam = series.setdefault(row["family"], {})
                fam.setdefault(row["tool"], []).append((int(row["n"]), float(row["cpu_ms"])))
    if not series:
        return False
    names = sorted(series)
    cols = 4
    rows = (len(names) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3 * rows), squeeze=False)
    for ax, name in zip(axes.flat, names, strict=False):
        for tool in peers.TOOLS:
            pts = sorted(series[name].get(tool, []))
            if pts:
                ax.plot(
                    [n for n, _ in pts],
                    [ms for _, ms in pts],
                    marker="o",
                    ms=3,
                    label=TOOL_TITLE[tool],
                    color=TOOL_COLOR[tool],
                )
        ax.set_yscale("log")
        ax.set_title(name)
        ax.set_xlabel("n")
        ax.set_ylabel("CPU ms")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(names) :]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    plt.close(fig)
    return True


def _split(values: list[str] | None) -> list[str] | None:
    if not values:
        return None
    return [v for item in values for v in item.split(",") if v]


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--families", nargs="*", help="family names (default: all files)")
    ap.add_argument("--tools", nargs="*", help=f"subset of {','.join(peers.TOOLS)}")
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds per compile")
    ap.add_argument("--max-n", type=int, default=None, help="cap on n (default: last line)")
    ap.add_argument(
        "--bench-dir",
        type=Path,
        default=DEFAULT_BENCH_DIR,
        help=f"folder of family files (default {DEFAULT_BENCH_DIR})",
    )
    ap.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_OUT,
        help="folder for compile.md and compile.csv ('-' for none)",
    )
    ap.add_argument("--mem-mb", type=int, default=6144, help="address-space limit per worker")
    ap.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="(family, tool) pairs run in parallel (default 1; CPU clock only)",
    )
    ap.add_argument(
        "--from-csv",
        type=Path,
        default=None,
        help="do not run: re-render the report from this CSV (and the .json "
        "next to it; give the run's original --max-n)",
    )
    ap.add_argument(
        "--clock",
        choices=("cpu", "wall"),
        default="cpu",
        help="what the timeout and the tables measure (default: CPU time of the "
        "worker and its children, robust to other load on the machine)",
    )
    ap.add_argument(
        "--lydia",
        type=Path,
        default=None,
        help="Lydia's binary (not on PyPI; ../tools/build_lydia.sh builds it); "
        "without it the Lydia column says 'not installed'",
    )
    args = ap.parse_args(argv)
    if args.lydia is not None:
        if not os.access(args.lydia, os.X_OK):
            ap.error(f"--lydia: expected an executable file, actually: {args.lydia}")
        os.environ[peers.LYDIA_ENV] = str(args.lydia.resolve())

    tools = _split(args.tools) or list(peers.TOOLS)
    unknown = [t for t in tools if t not in peers.TOOLS]
    if unknown:
        ap.error(f"unknown tools: {unknown}")
    paths = sorted(args.bench_dir.glob("*.txt"))
    wanted = _split(args.families)
    if wanted:
        names = {p.stem: p for p in paths}
        missing = [w for w in wanted if w not in names]
        if missing:
            ap.error(f"unknown families: {missing} (have {sorted(names)})")
        paths = [names[w] for w in wanted]
    if not paths:
        ap.error(f"no family files in {args.bench_dir}")
    families = [load_family(p) for p in paths]

    if args.from_csv is not None:
        run = load_csv(
            args.from_csv, families, tools, args.timeout, args.max_n, args.clock, args.jobs
        )
    else:
        run = benchmark(
            families, tools, args.timeout, args.max_n, args.mem_mb, args.clock, args.jobs
        )
    command = "python benchmarks/compile.py " + " ".join(sys.argv[1:] if argv is None else argv)
    if not run.header:
        run.header = run_header(run, command.strip())
    text = report(run, TABLE_N, command.strip())
    print(text)
    if str(args.out) != "-":
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "compile.md").write_text(text + "\n", encoding="utf-8")
        write_csv(run, args.out / "compile.csv")
        meta = {"header": run.header, "timeout": run.timeout, "clock": run.clock, "jobs": run.jobs}
        (args.out / "compile.json").write_text(json.dumps(meta, indent=1) + "\n", encoding="utf-8")
        print(f"wrote {args.out / 'compile.md'} and {args.out / 'compile.csv'}", file=sys.stderr)
        if plot_csv(args.out / "compile.csv", args.out / "compile.png"):
            print(f"wrote {args.out / 'compile.png'}", file=sys.stderr)
    dis = disagreements(run)
    if dis:
        print(f"!!! {len(dis)} STATE-COUNT DISAGREEMENT(S) — see section 4 !!!", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
