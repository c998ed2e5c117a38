"""Stop a construction while memory is left to stop it cleanly.

Under an address-space limit (``ulimit -v``, ``RLIMIT_AS``) a construction that keeps
growing ends in a failed allocation.  When that happens in a small allocation at the very
edge, CPython (3.11 to 3.13) may lose the ``MemoryError`` while it unwinds -- it needs memory
for the frame objects of the traceback, fails, and clears the error (CPython issue 131173)
-- and the program then dies with ``SystemError: error return without exception set``.  So
the constructions call :func:`check_memory` every :data:`EVERY` new states, and it raises
``MemoryError`` itself once the process uses :data:`HEADROOM` of its limit: the remaining
tenth is enough to unwind, free the construction and report.

Without a limit (or off Linux, where ``/proc/self/statm`` is missing) nothing is checked.
"""

from __future__ import annotations

import os

__all__ = ["EVERY", "HEADROOM", "check_memory", "address_space"]

#: new states between two checks (a power of two: the test is a bit mask)
EVERY = 4096
#: the share of the limit at which a construction stops
HEADROOM = 0.9


def address_space() -> tuple[int, int] | None:
    """``(bytes in use, soft limit)`` of the process's address space, or None if unlimited.

    Example:
        >>> used = address_space()
        >>> used is None or 0 < used[0]
        True
    """
    try:
        import resource  # once imported, a dictionary look-up
    except ImportError:  # pragma: no cover - not on Windows
        return None
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY or soft <= 0:
        return None
    try:
        with open("/proc/self/statm", "rb") as fh:
            pages = int(fh.read().split()[0])
    except (OSError, ValueError, IndexError):  # pragma: no cover - not Linux
        return None
    return pages * os.sysconf("SC_PAGE_SIZE"), soft


def check_memory(states: int) -> None:
    """Raise ``MemoryError`` if ``states`` is a multiple of :data:`EVERY` and memory is short.

    Raises:
        MemoryError: the process uses more than :data:`HEADROOM` of its address-space limit.
    """
    if states & (EVERY - 1):
        return
    use = address_space()
    if use is not None and use[0] > HEADROOM * use[1]:
        mb = 1 << 20
        raise MemoryError(
            f"{states} states built with {use[0] // mb} MB of the {use[1] // mb} MB of address "
            "space this process may use (ulimit -v)"
        )
