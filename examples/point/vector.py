"""The point task as a batched product MDP: ``PointRegions`` in a vector, a batched labeler.

The off-policy learners (``rl.agents.dqn.DQN``, ``rl.agents.sac.SAC``) read the letters of a
:class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper`; it needs a vector environment and
a *batched* labeler (one row of atoms per sub-environment).  :class:`RegionLabeler` is the
batched form of ``point.labeler`` (the same disks, in array operations) and
:func:`make_point_task` the product over gymnasium's ``SyncVectorEnv`` of time-limited
``PointRegions``.

Example:
    >>> env = make_point_task(2, continuous=True, max_episode_steps=10)
    >>> obs, _ = env.reset(seed=0)
    >>> obs["obs"].shape, env.single_action_space.shape
    ((2, 2), (2,))
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from point import REGIONS, PointRegions  # noqa: E402

from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper  # noqa: E402

__all__ = ["RegionLabeler", "make_point_task", "SPEC"]

#: the goal: a, then b, then c, never the hazard
SPEC = Path(__file__).resolve().parent / "abc.ltlf"


class RegionLabeler:
    """Batched labels of the point task: which region disks contain each row's ``(x, y)``."""

    def __init__(self) -> None:
        """The regions of ``point.REGIONS``, one column each."""
        self.atoms: tuple[str, ...] = tuple(REGIONS)
        r = np.array([REGIONS[a] for a in self.atoms], dtype=np.float64)
        self._centres, self._radii2 = r[:, :2], r[:, 2] ** 2

    def __call__(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        """``[num_envs, len(atoms)]``: row ``i`` holds the regions the point ``i`` is in."""
        xy = np.asarray(obs, dtype=np.float64).reshape(-1, 2)
        d2 = ((xy[:, None, :] - self._centres[None, :, :]) ** 2).sum(axis=2)
        return d2 <= self._radii2[None, :]


def make_point_task(
    num_envs: int,
    spec: str | Path = SPEC,
    *,
    continuous: bool = True,
    max_episode_steps: int = 200,
    speed: float = 0.05,
) -> VectorTemporalGoalWrapper:
    """The product of ``num_envs`` point environments with the goals of ``spec``."""

    def make() -> gym.Env[Any, Any]:
        env = PointRegions(speed=speed, continuous=continuous)
        return gym.wrappers.TimeLimit(env, max_episode_steps)

    base = gym.vector.SyncVectorEnv([make] * num_envs)
    return VectorTemporalGoalWrapper(base, str(spec), RegionLabeler())


def greedy_success(
    act: Any, global_ids: Any, env: VectorTemporalGoalWrapper, seed: int, max_steps: int = 10_000
) -> float:
    """The success rate of one greedy episode per sub-environment of a separate ``env``.

    Args:
        act: ``act(obs [N, d], heads [N]) -> actions`` (the learner's deterministic policy).
        global_ids: ``global_ids(automata [N, m]) -> heads [N]``: the learner's joint ids of
            the automaton states (``lambda a: agent.product.global_ids(0, a)``).
        env: the evaluation product (its own environments, never trained on).
        seed: seeds its reset.
        max_steps: a safety bound on the vector steps.
    """
    obs, _ = env.reset(seed=seed)
    n = env.num_envs
    done = np.zeros(n, dtype=bool)
    ok = np.zeros(n, dtype=bool)
    for _ in range(max_steps):
        x = np.asarray(obs["obs"], np.float32).reshape(n, -1)
        obs, _, term, trunc, info = env.step(act(x, global_ids(obs["automata"])))
        end = (np.asarray(term) | np.asarray(trunc)) & ~done
        ok |= end & np.asarray(info["satisfied"]).all(axis=1)
        done |= end
        if done.all():
            break
    return float(ok.mean())
