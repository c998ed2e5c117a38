"""The state limit stops every construction as soon as it is exceeded.

``max_states`` (``--max-states`` on the command line) bounds the monolithic determinisation,
every product of the compositional route, and the products behind ``intersection``,
``union`` and ``counterexample``/``equivalent``.  Before, products were only checked once
built: the formulas below ran for minutes and died of memory.  The command-line runs happen
in a subprocess under an address-space cap, so a construction that ignored the limit would
fail with a ``MemoryError`` (or hit the time-out) instead of exiting cleanly.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from ldlf import automata
from ldlf.errors import AutomatonError

ROOT = Path(__file__).resolve().parents[2]
MEMORY_CAP = 1 << 30  # 1 GiB of address space for the command-line runs


def _xs(k: int, body: str) -> str:
    return "X(" * k + body + ")" * k


# the cases: each operand is a few thousand states, their product millions
WINDOW_AND = f"F(p0 & {_xs(10, 'p1')}) & F(q0 & {_xs(10, 'q1')})"
CHAIN_AND = " & ".join(f"F(a{i} & X a{i + 1})" for i in range(10))
WINDOW_P = f"F(p0 & {_xs(8, 'p1')})"
WINDOW_Q = f"F(q0 & {_xs(8, 'q1')})"


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_CAP, MEMORY_CAP))


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
    return subprocess.run(
        [sys.executable, "-m", "ldlf", *args],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=ROOT,
        preexec_fn=_limit_memory,
        check=False,
    )


@pytest.mark.parametrize(
    ("formula", "limit"), [(WINDOW_AND, 1100), (WINDOW_AND, 300), (CHAIN_AND, 1000)]
)
def test_compile_stops_a_product_at_the_limit(formula: str, limit: int) -> None:
    proc = _run("compile", "-e", formula, "--max-states", str(limit))
    assert proc.returncode == 1, proc.stderr
    assert f"expected at most {limit} states" in proc.stderr
    assert "Traceback" not in proc.stderr and "MemoryError" not in proc.stderr
    assert proc.stdout == ""


def test_equiv_stops_the_difference_product_at_the_limit() -> None:
    proc = _run("equiv", WINDOW_P, WINDOW_Q, "--max-states", "300")
    assert proc.returncode == 2, proc.stderr  # ldlf equiv: 2 = could not decide
    assert "expected at most 300 states" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_library_compile_honours_the_limit_in_products() -> None:
    # the operands fit (1,025 states each), their product does not
    with pytest.raises(AutomatonError, match="at most 1100 states, but a product"):
        automata.compile(WINDOW_AND, max_states=1100)
    with pytest.raises(AutomatonError, match="at most 1100 states, but the construction"):
        automata.compile(WINDOW_AND, max_states=1100, strategy="monolithic")


def test_language_operations_honour_the_limit() -> None:
    p, q = automata.compile(WINDOW_P), automata.compile(WINDOW_Q)
    assert p.num_states == q.num_states == 257
    for op in (p.intersection, p.union, p.counterexample, p.equivalent):
        with pytest.raises(AutomatonError, match="at most 1000 states"):
            op(q, max_states=1000)
    # within the limit the same operations succeed
    assert p.equivalent(p, max_states=257)
    assert p.intersection(p, max_states=257) == p


def test_the_limit_counts_states_as_they_are_found() -> None:
    # 2^6 states exactly: allowed at 64, refused at 63 -- by the monolithic route and by
    # the products alike
    text = " & ".join(f"F p{i}" for i in range(6))
    for strategy in ("monolithic", "compositional"):
        assert automata.compile(text, max_states=64, strategy=strategy).num_states == 64
        with pytest.raises(AutomatonError, match="at most 63 states"):
            automata.compile(text, max_states=63, strategy=strategy)
