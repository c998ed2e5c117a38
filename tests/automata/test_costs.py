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
from pathlib import Path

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


# The peak resident size of this process image, in kB: /proc's VmHWM belongs to the memory
# of the program after exec (getrusage's ru_maxrss keeps the forking parent's peak, which is
# the whole test session's)
MAXRSS = """
import sys
from ldlf import automata
d = automata.compile(" & ".join(f"x{i}" for i in range(int(sys.argv[1]))))
assert d.witness() is not None
with open("/proc/self/status") as fh:
    print(next(line.split()[1] for line in fh if line.startswith("VmHWM:")))
"""


@pytest.mark.skipif(not Path("/proc/self/status").is_file(), reason="needs Linux's /proc")
def test_a_conjunction_of_3000_atoms_is_small() -> None:
    # quadratic before (one atom index per operand, one table per variable per product):
    # 5.6 GB at 10,000 atoms, about 500 MB at 3,000; now about 120 MB
    out = subprocess.run(
        [sys.executable, "-c", MAXRSS, "3000"], capture_output=True, check=True, timeout=300
    )
    assert int(out.stdout) < 300_000, out.stdout  # kilobytes


def _guards_peak(n: int) -> int:
    dfa = automata.compile(" | ".join(f"x{i}" for i in range(n)))
    tracemalloc.start()
    try:
        for q in dfa.states:
            dfa.transitions(q)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_the_guards_of_a_long_disjunction_are_linear() -> None:
    # the paths of x0 | ... | x(n-1) were listed as n cubes of up to n literals, and each
    # literal was tried by a walk from the root: n^3 work (800 atoms: over 100 s)
    small, large = _guards_peak(400), _guards_peak(800)
    assert large < 3 * small, (small, large)
    dfa = automata.compile(" | ".join(f"x{i}" for i in range(800)))
    atoms = sorted(f"x{i}" for i in range(800))
    assert {g for g, _ in dfa.transitions(0)} == {
        " | ".join(atoms),
        " & ".join("!" + a for a in atoms),
    }


def _nested_stars(n: int) -> str:
    r = "a"
    for _ in range(n):
        r = f"(({r};a)*)"
    return f"<{r}>tt"


def _implication_checks(n: int, monkeypatch: pytest.MonkeyPatch) -> int:
    from ldlf.implication import Implication

    count = 0
    check = Implication.conj_implies

    def counted(self: Implication, c: frozenset, e: frozenset) -> bool:  # type: ignore[type-arg]
        nonlocal count
        count += 1
        return check(self, c, e)

    with monkeypatch.context() as m:
        m.setattr(Implication, "conj_implies", counted)
        assert automata.compile(_nested_stars(n)).num_states == 1
    return count


def test_nested_stars_compare_each_pair_once(monkeypatch: pytest.MonkeyPatch) -> None:
    # every union compared its new disjuncts with each other again: n^3 checks (1.1 M at
    # 150 levels, 8 s at 400); now the pairs across the operands only, about n^2
    small, large = _implication_checks(100, monkeypatch), _implication_checks(200, monkeypatch)
    assert large < 5 * small, (small, large)  # 4x for n^2, 8x for n^3
    assert large < 60_000, large
