"""Write the golden lists: benchmark-family formulas with the size of their minimal DFA.

Usage::

    python examples/golden/generate.py [BENCHMARKS_DIR [OUT_DIR]]

``BENCHMARKS_DIR`` holds one ``<family>.txt`` per family (the shared benchmark families,
by default ``../shared/benchmarks`` beside the repository).  For every family listed in
:data:`FAMILIES` this writes ``<family>.txt`` into ``OUT_DIR`` (default: this folder,
``examples/golden/``) with one line per size::

    <formula>  # <expected number of states>

The expected numbers are *not* taken from our compiler: they are the known minimal sizes
of the families (closed forms below, argued in each family's note), confirmed for small
sizes by ``tests/automata/test_golden.py``, which builds the residual automaton of each
small formula from the reference semantics alone and counts its states.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_SOURCE = HERE.parents[2] / "shared" / "benchmarks"


@dataclass(frozen=True)
class Family:
    """A benchmark family: sizes to keep, the minimal-DFA size, and why."""

    max_n: int
    states: Callable[[int], int]
    why: str


FAMILIES: dict[str, Family] = {
    "e_pattern": Family(8, lambda n: 2**n, "one state per subset of the F p_i still pending"),
    "s_pattern": Family(
        8, lambda n: 2**n, "one state per subset of the G p_i still alive (empty: the sink)"
    ),
    "gf_and": Family(
        9,
        lambda n: 2 ** (n - 1) + 1,
        "G p1 alive and a subset of the n-1 pending F p_i, plus the sink",
    ),
    "c1_pattern": Family(
        20,
        lambda n: 2,
        "GF p holds iff the trace is empty or p holds at the last letter: "
        "'last letter good (or none)' and 'last letter bad'",
    ),
    "c2_pattern": Family(20, lambda n: 2, "as c1_pattern, with all p_i at the last letter"),
    "f_chain": Family(20, lambda n: n + 1, "how many events of the sequence are done"),
    "ldlf_seq": Family(12, lambda n: n + 1, "how many events of the sequence are done"),
    "x_chain": Family(20, lambda n: n + 2, "the length 0..n of the current run of p, and 'done'"),
    "nth_last": Family(8, lambda n: 2**n, "the values of p in the last n letters"),
    "ldlf_nth_last": Family(8, lambda n: 2**n, "the values of p in the last n letters"),
    "u_right": Family(
        20,
        lambda n: n + 1,
        "which p_k U (...) of the right-nested chain is the obligation "
        "(n-1 of them), the accepting trap and the sink",
    ),
    "u_left": Family(
        9,
        lambda n: 2 ** (n - 1) + 1,
        "residuals of the left-nested chain (confirmed by brute force for n <= 5: 3, 5, 9, 17)",
    ),
}


def read_family(path: Path) -> tuple[int, list[str]]:
    """The first size ``n0`` (from the ``# n0=K`` header) and the formulas of a family file."""
    n0 = None
    formulas = []
    for line in path.read_text().splitlines():
        if line.startswith("#"):
            if "n0=" in line and n0 is None:
                n0 = int(line.split("n0=")[1].split()[0])
            continue
        if line.strip():
            formulas.append(line.strip())
    if n0 is None:
        raise ValueError(f"{path}: expected a '# n0=K' header, found none")
    return n0, formulas


def golden_text(name: str, family: Family, n0: int, formulas: list[str]) -> str:
    lines = [
        f"# {name}: {family.why}",
        f"# n0={n0}: line i after this header is size n0+i; 'formula  # minimal DFA states'",
    ]
    for i, text in enumerate(formulas):
        n = n0 + i
        if n > family.max_n:
            break
        lines.append(f"{text}  # {family.states(n)}")
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    source = Path(argv[0]) if argv else DEFAULT_SOURCE
    out = Path(argv[1]) if len(argv) > 1 else HERE
    out.mkdir(parents=True, exist_ok=True)
    for name, family in FAMILIES.items():
        n0, formulas = read_family(source / f"{name}.txt")
        (out / f"{name}.txt").write_text(golden_text(name, family, n0, formulas))
        print(f"{name}: {min(len(formulas), family.max_n - n0 + 1)} formulas")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
