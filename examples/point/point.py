"""A point in the unit square with regions a, b, c and a hazard: a small continuous task.

Nothing of ldlf is used here: this is a plain gymnasium environment, written as a user of
ldlf would write their own, plus the labeler ``(obs, info) -> set of atoms`` that names the
regions the point is in.  ``examples/point/abc.ltlf`` is the goal: visit a, then b, then c,
never touching the hazard.

* observation: ``Box([0, 0], [1, 1])``, the point's ``(x, y)``;
* actions: ``Discrete(5)`` (stay, right, up, left, down, each a step of ``speed``), or with
  ``continuous=True`` a ``Box([-1, -1], [1, 1])`` velocity scaled by ``speed``;
* every episode starts at a uniformly random point outside every region (seeded by
  ``reset(seed=...)``); the regions are disks at fixed centres;
* the environment's own reward is 0 and it never terminates: the temporal goal decides.

Example:
    >>> env = PointRegions()
    >>> obs, _ = env.reset(seed=0)
    >>> env.observation_space.contains(obs), labeler(obs, {})
    (True, set())
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["PointRegions", "REGIONS", "labeler"]

#: region name -> (centre x, centre y, radius)
REGIONS: dict[str, tuple[float, float, float]] = {
    "a": (0.15, 0.85, 0.12),
    "b": (0.85, 0.85, 0.12),
    "c": (0.85, 0.15, 0.12),
    "hazard": (0.5, 0.55, 0.12),
}

_MOVES = np.array([[0, 0], [1, 0], [0, 1], [-1, 0], [0, -1]], dtype=np.float32)


def regions_at(x: float, y: float) -> set[str]:
    """The names of the regions that contain the point ``(x, y)``."""
    return {n for n, (cx, cy, r) in REGIONS.items() if (x - cx) ** 2 + (y - cy) ** 2 <= r * r}


def labeler(obs: Any, info: dict[str, Any]) -> set[str]:
    """The atoms true after a step: the regions the point is in (read from the observation)."""
    return regions_at(float(obs[0]), float(obs[1]))


class PointRegions(gym.Env[np.ndarray, Any]):
    """The point task (see the module docstring).

    Args:
        speed: the length of one step.
        continuous: Box velocity actions instead of the five discrete moves.
        render_mode: unused (no rendering).
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self, speed: float = 0.05, continuous: bool = False, render_mode: str | None = None
    ) -> None:
        self.speed = float(speed)
        self.continuous = bool(continuous)
        self.render_mode = render_mode
        self.observation_space = gym.spaces.Box(0.0, 1.0, shape=(2,), dtype=np.float32)
        self.action_space: gym.spaces.Space[Any] = (
            gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
            if continuous
            else gym.spaces.Discrete(5)
        )
        self._pos = np.zeros(2, dtype=np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """A random start outside every region."""
        super().reset(seed=seed)
        while True:
            p = self.np_random.uniform(0.0, 1.0, size=2).astype(np.float32)
            if not regions_at(float(p[0]), float(p[1])):
                break
        self._pos = p
        return self._pos.copy(), {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Move by one step (clipped to the square)."""
        if self.continuous:
            v = np.clip(np.asarray(action, dtype=np.float32).reshape(2), -1.0, 1.0)
        else:
            v = _MOVES[int(action)]
        self._pos = np.clip(self._pos + self.speed * v, 0.0, 1.0).astype(np.float32)
        return self._pos.copy(), 0.0, False, False, {}
