"""RL tests: the dense linear algebra single-threaded; ``seed_sweep`` for learning tests.

The four-rooms tests solve dense linear systems with up to ~1,300 unknowns.  On the shared
2-core machine a multi-threaded OpenBLAS spins against the other jobs and made this module
about five times slower, so while these tests run the BLAS pool bundled with numpy is set
to one thread (and restored afterwards).  This is best effort: if the library or its
entry point cannot be found, nothing changes.

``seed_sweep`` asserts a seeded learning claim over several seeds with a margin, as a test
that must pass on any CPU does (another CPU's float kernels give the same seed another
trajectory): at least ``need`` of ``seeds`` runs reach the target within the budget.  Each run
stops as soon as it reaches the target, and the sweep stops as soon as the claim is decided,
so a passing test costs about ``need`` runs to the target.  The per-seed figures are printed
(``pytest -s``); ``LDLF_ALL_SEEDS=1`` runs every seed (to measure, not to decide).
"""

from __future__ import annotations

import ctypes
import os
from collections.abc import Callable, Iterator

import numpy as np  # noqa: F401  (loads the BLAS library whose pool is resized)
import pytest

_SETTERS = (
    "scipy_openblas_set_num_threads64_",
    "scipy_openblas_set_num_threads",
    "openblas_set_num_threads64_",
    "openblas_set_num_threads",
)
_GETTERS = (
    "scipy_openblas_get_num_threads64_",
    "scipy_openblas_get_num_threads",
    "openblas_get_num_threads64_",
    "openblas_get_num_threads",
)


def _blas_thread_controls() -> tuple[Callable[[], int], Callable[[int], object]] | None:
    try:
        with open("/proc/self/maps") as handle:
            paths = {line.split()[-1] for line in handle if "openblas" in line.lower()}
    except OSError:
        return None
    for path in sorted(p for p in paths if p.startswith("/")):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        getter = next((getattr(lib, n) for n in _GETTERS if hasattr(lib, n)), None)
        setter = next((getattr(lib, n) for n in _SETTERS if hasattr(lib, n)), None)
        if getter is not None and setter is not None:
            return getter, setter
    return None


@pytest.fixture(autouse=True, scope="module")
def _single_threaded_blas() -> Iterator[None]:
    controls = _blas_thread_controls()
    if controls is None:
        yield
        return
    get, set_ = controls
    previous = int(get())
    set_(1)
    try:
        yield
    finally:
        set_(previous)


#: ``run(seed)`` -> the step at which that seed's run reached the target, or None
SeedRun = Callable[[int], "int | None"]


def _sweep(run: SeedRun, *, seeds: int, need: int, budget: int, what: str) -> list[int | None]:
    every = os.environ.get("LDLF_ALL_SEEDS") == "1"
    reached: list[int | None] = []
    for seed in range(seeds):
        step = run(seed)
        reached.append(step if step is not None and step <= budget else None)
        ok = sum(r is not None for r in reached)
        if not every and (ok >= need or len(reached) - ok > seeds - need):
            break
    figures = ", ".join(
        f"seed {i}: {'never' if r is None else f'{r:,}'}" for i, r in enumerate(reached)
    )
    print(f"\n{what} within {budget:,} steps: {figures}")
    ok = sum(r is not None for r in reached)
    assert ok >= need, f"{what}: {ok} of {len(reached)} seeds within {budget:,} ({figures})"
    return reached


@pytest.fixture
def seed_sweep() -> Callable[..., list[int | None]]:
    """``seed_sweep(run, seeds=, need=, budget=, what=)``: see the module docstring."""
    return _sweep
