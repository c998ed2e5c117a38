"""The cost families of issue 22, each in a fresh process: CPU seconds and peak memory.

Usage: ``python benchmarks/costs.py [--out benchmarks/results/costs.csv] [--timeout S]``.
Each row runs one ``ldlf`` command line in a fresh subprocess, which reports its own CPU
time and maximum resident set (``resource.getrusage``) on its last line of stderr.
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
import time
from pathlib import Path


def _nest(n: int) -> str:
    r = "a"
    for _ in range(n):
        r = f"(({r};a)*)"
    return f"<{r}>tt"


CASES: list[tuple[str, list[str]]] = [
    ("compile O^10000 a", ["compile", "-e", "O " * 10000 + "a", "--format", "json"]),
    ("compile p S (...) x1000", ["compile", "-e", "p S (" * 1000 + "a" + ")" * 1000]),
    ("sat x0 & ... & x9999", ["sat", " & ".join(f"x{i}" for i in range(10000))]),
    ("compile x0 | ... | x199 (dot)", ["compile", "-e", " | ".join(f"x{i}" for i in range(200))]),
    (
        "compile x0 | ... | x199 (mona)",
        ["compile", "-e", " | ".join(f"x{i}" for i in range(200)), "--format", "mona"],
    ),
    ("compile <((a;a)*;a)*...>tt x200", ["compile", "-e", _nest(200)]),
    ("compile x0 | ... | x799 (dot)", ["compile", "-e", " | ".join(f"x{i}" for i in range(800))]),
    (
        "compile x0 | ... | x799 (json)",
        ["compile", "-e", " | ".join(f"x{i}" for i in range(800)), "--format", "json"],
    ),
    ("compile <((a;a)*;a)*...>tt x400", ["compile", "-e", _nest(400)]),
]


WRAP = """
import resource, sys
from ldlf.cli import main
try:
    status = main(sys.argv[1:])
finally:
    u = resource.getrusage(resource.RUSAGE_SELF)
    print(f"RUSAGE {u.ru_utime + u.ru_stime} {u.ru_maxrss}", file=sys.stderr)
sys.exit(status)
"""


def run(argv: list[str], timeout: float) -> tuple[int | str, float, int]:
    """(exit status or 'timeout', CPU seconds, max RSS in MB) of ``ldlf argv``."""
    try:
        proc = subprocess.run(
            [sys.executable, "-c", WRAP, *argv], capture_output=True, timeout=timeout
        )
    except subprocess.TimeoutExpired:
        return "timeout", timeout, -1
    last = proc.stderr.decode(errors="replace").strip().splitlines()[-1].split()
    return proc.returncode, float(last[1]), int(last[2]) // 1024


def main() -> None:
    """Run every case and write the CSV."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--out", type=Path, default=Path("benchmarks/results/costs.csv"))
    p.add_argument("--timeout", type=float, default=300.0)
    args = p.parse_args()
    rows = []
    for name, argv in CASES:
        start = time.perf_counter()
        status, cpu, rss = run(argv, args.timeout)
        wall = time.perf_counter() - start
        rows.append(
            {
                "case": name,
                "status": status,
                "cpu_s": f"{cpu:.2f}",
                "wall_s": f"{wall:.2f}",
                "max_rss_mb": rss,
            }
        )
        print(rows[-1], flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
