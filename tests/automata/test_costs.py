"""Costs that no limit bounded (issue 22), pinned by measured size, not by time.

Each family's peak of traced allocations is measured at n and 2n: a linear construction
doubles it, the quadratic ones of before quadrupled it (``O^10000 a``: 843 MB; a 1,000-level
``p S (…)`` chain: out of memory at 3 GB; a 10,000-atom conjunction: 5.6 GB).
"""

from __future__ import annotations

import subprocess
import sys
import tracemalloc
from collections.abc import Callable

import pytest

from ldlf import automata


def _peak(text: str) -> int:
    tracemalloc.start()
    try:
        automata.compile(text)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


FAMILIES: dict[str, Callable[[int], str]] = {
    "once chain O^n a": lambda n: "O " * n + "a",
    "since chain p S (p S (...))": lambda n: "p S (" * n + "a" + ")" * n,
}


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_memory_grows_linearly(family: str) -> None:
    make = FAMILIES[family]
    small, large = _peak(make(400)), _peak(make(800))
    assert large < 3 * small, (family, small, large)  # 2x for linear, 4x for quadratic


def test_the_once_chain_is_small() -> None:
    assert _peak("O " * 2000 + "a") < 20_000_000  # was about 35 MB at 2,000 and growing n^2
    assert automata.compile("O " * 2000 + "a").num_states == 2


MAXRSS = """
import resource, sys
from ldlf import automata
d = automata.compile(" & ".join(f"x{i}" for i in range(int(sys.argv[1]))))
assert d.witness() is not None
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def test_a_conjunction_of_3000_atoms_is_small() -> None:
    # quadratic before (one atom index per operand, one table per variable per product):
    # 5.6 GB at 10,000 atoms, about 500 MB at 3,000; now about 120 MB
    out = subprocess.run(
        [sys.executable, "-c", MAXRSS, "3000"], capture_output=True, check=True, timeout=300
    )
    assert int(out.stdout) < 300_000, out.stdout  # kilobytes
