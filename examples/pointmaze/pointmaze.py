"""Gymnasium-robotics' ``PointMaze_UMaze-v3`` with a two-stage temporal goal over maze regions.

The U-shaped maze (MuJoCo; ``pip install "ldlf[robotics]"``) has a bottom corridor, a right
column and a top corridor, cells of size 1: the bottom corridor is ``y = -1``, the top one
``y = 1``, ``x`` from -1 to 1.  :class:`UMazeTask` makes it a plain task for a temporal goal:

* every episode starts in the middle of the bottom corridor (cell ``(3, 2)``, centre
  ``(0, -1)``, with the environment's own reset noise);
* the observation is the ball's ``(x, y, vx, vy)`` (the maze's goal position is dropped);
* the environment's own reward is 0 and it never terminates: the temporal goal decides.

The regions (:data:`REGIONS`, axis-aligned boxes over the ball's position, read from the
observation by :class:`RegionLabeler`): ``a`` the bottom-right end, ``b`` the top-left end,
``c`` the bottom-left end, next to the start.  The goal ``reach_a_then_b.ltlf``: reach a,
then b, never c -- right along the bottom, up the right column, left along the top.

Example:
    >>> env = UMazeTask()                                   # doctest: +SKIP
    >>> obs, _ = env.reset(seed=0)                          # doctest: +SKIP
    >>> obs.shape, labeler(obs, {})                         # doctest: +SKIP
    ((4,), set())
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

__all__ = ["REGIONS", "SPEC", "UMazeTask", "RegionLabeler", "labeler", "make_task"]

#: the goal file
SPEC = Path(__file__).resolve().parent / "reach_a_then_b.ltlf"
#: region name -> (x min, x max, y min, y max) over the ball's position
REGIONS: dict[str, tuple[float, float, float, float]] = {
    "a": (0.5, 1.5, -1.5, -0.5),
    "b": (-1.5, -0.5, 0.5, 1.5),
    "c": (-1.5, -0.5, -1.5, -0.5),
}
#: the start cell (row, column) of the maze map
START_CELL = (3, 2)


class UMazeTask(gym.Wrapper[np.ndarray, np.ndarray, dict[str, Any], np.ndarray]):
    """``PointMaze_UMaze-v3`` as a task for a temporal goal (see the module docstring).

    Args:
        max_episode_steps: the time limit (the maze's own is 300).
    """

    def __init__(self, max_episode_steps: int = 300) -> None:
        """Make the maze (gymnasium-robotics and MuJoCo must be installed)."""
        import gymnasium_robotics

        gym.register_envs(gymnasium_robotics)
        env = gym.make("PointMaze_UMaze-v3", max_episode_steps=max_episode_steps)
        super().__init__(env)
        space = env.observation_space["observation"]  # type: ignore[index]
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, space.shape, np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """A start in the middle of the bottom corridor."""
        obs, info = self.env.reset(seed=seed, options={"reset_cell": np.array(START_CELL)})
        return np.asarray(obs["observation"], np.float32), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The maze's step, without its goal reward and termination (the time limit stays)."""
        obs, _, _, truncated, info = self.env.step(action)
        return np.asarray(obs["observation"], np.float32), 0.0, False, bool(truncated), info


def _inside(xy: np.ndarray) -> np.ndarray:
    """``[N, len(REGIONS)]``: which region boxes contain each position row."""
    box = np.array(list(REGIONS.values()), dtype=np.float64)
    x, y = xy[:, :1], xy[:, 1:2]
    return (x >= box[:, 0]) & (x <= box[:, 1]) & (y >= box[:, 2]) & (y <= box[:, 3])


def labeler(obs: Any, info: dict[str, Any]) -> set[str]:
    """The regions the ball is in, read from one observation ``(x, y, vx, vy)``."""
    row = _inside(np.asarray(obs, dtype=np.float64).reshape(1, -1)[:, :2])[0]
    return {n for n, hit in zip(REGIONS, row, strict=True) if hit}


class RegionLabeler:
    """The batched :func:`labeler`: one row of regions per sub-environment's observation."""

    atoms: tuple[str, ...] = tuple(REGIONS)

    def __call__(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        """``[num_envs, len(atoms)]`` from the observations' positions."""
        return _inside(np.asarray(obs, dtype=np.float64).reshape(len(obs), -1)[:, :2])


def make_task(num_envs: int, max_episode_steps: int = 300) -> Any:
    """The batched product of ``num_envs`` maze tasks with ``reach_a_then_b.ltlf``."""
    from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

    base = gym.vector.SyncVectorEnv([lambda: UMazeTask(max_episode_steps)] * num_envs)
    return VectorTemporalGoalWrapper(base, str(SPEC), RegionLabeler())
