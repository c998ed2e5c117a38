"""Count-based exploration bonuses over (automaton state, coarse position) for DQN.

Each environment transition counts one visit of the pair (joint automaton state reached,
cell of the position reached); the bonus of a Q-learning sample that reaches joint state
``q'`` at observation ``s'`` is ``beta / sqrt(max(1, N(q', cell(s'))))``, computed when the
sample is drawn (so the bonus of a stored transition decays as the pair is visited again), and
zero on terminating samples (so ending an episode never pays for novelty).  Under
counterfactual experience every relabelled sample reads the count of *its own* next automaton
state: a position visited often in one automaton state is still novel in another, which is
what draws the agent on to the next colour once it has reached the previous one.

The position is the observation's first ``dims`` coordinates, cut into cells of side
``cell`` from the observation space's lower bound (the Sapientino maps: ``(x, y)``, one cell
per grid square).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from ldlf.errors import ConfigError

__all__ = ["CountBonus"]


class CountBonus:
    """Visit counts of (joint state, position cell) and the bonus they give.

    Args:
        num_states: the number of joint automaton states (global ids ``0..num_states-1``).
        low, high: the bounds of the observation's first ``dims`` coordinates.
        beta: the bonus scale.
        cell: the side of a position cell.
        dims: how many leading observation coordinates are the position.

    Example:
        >>> b = CountBonus(2, [0.0, 0.0], [2.0, 2.0], beta=1.0)
        >>> obs = np.array([[0.2, 0.3], [0.2, 0.4]], np.float32)
        >>> b.update(np.array([0, 0]), obs)
        >>> bonus = b.bonus(np.array([[0, 1]]), obs[:1], np.array([[False, False]]))
        >>> bonus.astype(float).round(3).tolist()
        [[0.707, 1.0]]
    """

    def __init__(
        self,
        num_states: int,
        low: np.ndarray | list[float],
        high: np.ndarray | list[float],
        *,
        beta: float,
        cell: float = 1.0,
        dims: int = 2,
    ) -> None:
        """Zero counts over a grid covering ``[low, high]`` (see the class docstring)."""
        lo = np.asarray(low, float).ravel()[:dims]
        hi = np.asarray(high, float).ravel()[:dims]
        if len(lo) != dims or len(hi) != dims or not np.all(np.isfinite(lo) & np.isfinite(hi)):
            raise ConfigError(
                f"expected finite bounds for the {dims} position coordinates, actually: "
                f"low {lo.tolist()}, high {hi.tolist()}"
            )
        if not cell > 0 or not beta >= 0:
            raise ConfigError(f"expected cell > 0 and beta >= 0, actually: {cell}, {beta}")
        self.beta, self.cell, self.dims, self.low = float(beta), float(cell), dims, lo
        self.shape = tuple(int(s) for s in np.floor((hi - lo) / cell).astype(int) + 1)
        self.counts = np.zeros((num_states, int(np.prod(self.shape))), dtype=np.int64)

    @classmethod
    def for_space(
        cls,
        space: spaces.Space[Any],
        num_states: int,
        *,
        beta: float,
        cell: float = 1.0,
        dims: int = 2,
    ) -> CountBonus:
        """The counts over the first ``dims`` coordinates of a ``Box`` observation space.

        Raises:
            ConfigError: not a ``Box``, or unbounded position coordinates.
        """
        if not isinstance(space, spaces.Box):
            raise ConfigError(
                "expected a Box observation space for the count bonus (its first "
                f"{dims} coordinates are the position), actually: {space}"
            )
        low, high = np.asarray(space.low, float).ravel(), np.asarray(space.high, float).ravel()
        return cls(num_states, low, high, beta=beta, cell=cell, dims=dims)

    def cells(self, obs: np.ndarray) -> np.ndarray:
        """The flat cell index of each observation row ``[N, d]`` (clipped to the grid)."""
        pos = np.asarray(obs, float).reshape(len(obs), -1)[:, : self.dims]
        idx = np.floor((pos - self.low) / self.cell).astype(np.int64)
        idx = np.clip(idx, 0, np.array(self.shape) - 1)
        return np.ravel_multi_index(tuple(idx.T), self.shape)

    def update(self, states: np.ndarray, obs: np.ndarray) -> None:
        """Count one visit of each (joint state, cell of the observation) row."""
        np.add.at(self.counts, (np.asarray(states, np.int64), self.cells(obs)), 1)

    def bonus(self, states: np.ndarray, obs: np.ndarray, terminated: np.ndarray) -> np.ndarray:
        """The bonus ``[B, K]`` of reaching joint states ``[B, K]`` at observations ``[B, d]``.

        Zero where ``terminated`` ``[B, K]``.
        """
        n = self.counts[np.asarray(states, np.int64), self.cells(obs)[:, None]]
        value = self.beta / np.sqrt(np.maximum(n, 1))
        return np.where(np.asarray(terminated, bool), 0.0, value).astype(np.float32)
