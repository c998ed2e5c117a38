"""Random choices of the tabular learners, written once: categorical draws and epsilon-greedy.

Every draw takes the caller's :class:`numpy.random.Generator` (seeded by the caller), so
runs are reproducible.
"""

from __future__ import annotations

import numpy as np

__all__ = ["sample_index", "sample_from_cdf", "epsilon_greedy", "greedy_with_ties"]


def sample_from_cdf(cdf: np.ndarray, rng: np.random.Generator) -> int:
    """Draws an index from a cumulative distribution (unnormalised: scaled by its last entry).

    Example:
        >>> sample_from_cdf(np.array([0.0, 0.0, 2.0]), np.random.default_rng(0))
        2
    """
    index = int(np.searchsorted(cdf, rng.random() * cdf[-1], side="right"))
    return min(index, cdf.shape[0] - 1)


def sample_index(probabilities: np.ndarray, rng: np.random.Generator) -> int:
    """Draws an index from a probability vector with one uniform number.

    Example:
        >>> sample_index(np.array([0.0, 1.0, 0.0]), np.random.default_rng(0))
        1
    """
    return sample_from_cdf(np.cumsum(probabilities), rng)


def epsilon_greedy(
    values: np.ndarray, available: np.ndarray, epsilon: float, rng: np.random.Generator
) -> int:
    """Epsilon-greedy choice among available entries, breaking ties uniformly.

    Args:
        values: Values of the choices.
        available: Boolean mask of allowed choices (at least one).
        epsilon: Exploration probability.
        rng: Random generator.

    Returns:
        The chosen index.

    Example:
        >>> epsilon_greedy(np.array([1.0, 3.0, 2.0]), np.array([True, False, True]), 0.0,
        ...                np.random.default_rng(0))
        2
    """
    allowed = np.flatnonzero(available)
    if allowed.size == 0:
        raise ValueError("expected at least one available choice, actually: none")
    if rng.random() < epsilon:
        return int(allowed[rng.integers(allowed.size)])
    vals = values[allowed]
    best = allowed[vals >= vals.max() - 1e-12]
    return int(best[rng.integers(best.size)]) if best.size > 1 else int(best[0])


def greedy_with_ties(
    values: np.ndarray, available: np.ndarray | None, epsilon: float, rng: np.random.Generator
) -> np.ndarray:
    """Epsilon-greedy choices ``[B]`` for rows ``values [B, K]``, ties broken at random.

    The batched form of :func:`epsilon_greedy` (one call for all sub-environments).

    Args:
        values: the values of each choice.
        available: boolean mask ``[B, K]`` of allowed choices (None: all); a row with none
            allowed picks among all.
        epsilon: probability of a uniformly random allowed choice.
        rng: the generator.

    Example:
        >>> rng = np.random.default_rng(0)
        >>> greedy_with_ties(np.array([[0.0, 1.0, 1.0]] * 4), None, 0.0, rng).tolist()
        [1, 2, 2, 1]
    """
    b, k = values.shape
    if available is None:
        allowed = np.ones((b, k), dtype=bool)
    else:
        allowed = np.asarray(available, dtype=bool)
        allowed = np.where(allowed.any(axis=1, keepdims=True), allowed, True)
    masked = np.where(allowed, values, -np.inf)
    best = masked >= masked.max(axis=1, keepdims=True)
    explore = np.asarray(rng.random(b) < epsilon)
    pool = np.where(explore[:, None], allowed, best)
    # a uniformly random member of each row's pool: the argmax of random keys on it
    keys = np.where(pool, rng.random((b, k)), -1.0)
    return keys.argmax(axis=1)
