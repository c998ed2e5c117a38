"""Step-size schedules for tabular learners."""

from __future__ import annotations

import numpy as np

__all__ = ["VisitStepSize"]


class VisitStepSize:
    """Either a constant step size or ``1 / n^exponent`` with per-entry visit counts ``n``.

    Args:
        shape: Shape of the table whose entries are counted.
        constant: Constant step size in (0, 1]; ``None`` selects the visit-count schedule.
        exponent: Exponent of the visit-count schedule, in (0.5, 1] for convergence.
    """

    def __init__(
        self, shape: tuple[int, ...], constant: float | None = None, exponent: float = 1.0
    ) -> None:
        if constant is not None and not 0.0 < constant <= 1.0:
            raise ValueError(f"expected a step size in (0, 1], actually: {constant}")
        if not 0.5 < exponent <= 1.0:
            raise ValueError(f"expected an exponent in (0.5, 1], actually: {exponent}")
        self.constant = constant
        self.exponent = float(exponent)
        self.counts = np.zeros(shape, dtype=np.int64)

    def __call__(self, index: tuple[int, ...] | tuple[np.ndarray, ...]) -> np.ndarray | float:
        """Counts a visit to ``index`` (may be fancy) and returns the step size(s) to use."""
        self.counts[index] += 1
        if self.constant is not None:
            return self.constant
        return 1.0 / self.counts[index] ** self.exponent
