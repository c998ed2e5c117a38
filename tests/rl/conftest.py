"""Options tests: run the dense linear algebra single-threaded.

The four-rooms tests solve dense linear systems with up to ~1,300 unknowns.  On the shared
2-core machine a multi-threaded OpenBLAS spins against the other jobs and made this module
about five times slower, so while these tests run the BLAS pool bundled with numpy is set
to one thread (and restored afterwards).  This is best effort: if the library or its
entry point cannot be found, nothing changes.
"""

from __future__ import annotations

import ctypes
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
