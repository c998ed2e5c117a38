"""Product observations as integer states: where the options framework meets the product MDP.

The options framework (:mod:`ldlf.rl.options`) works on finite state spaces numbered
``0..num_states-1``.  The product MDP of :class:`~ldlf.rl.wrapper.TemporalGoalWrapper`
observes ``{"obs": x, "automata": q}``.  This module numbers product states:

* :class:`GridHeadingStates` numbers the observations of the *discrete* SapientinoCase
  (cell and heading; ``(y * width + x) * num_headings + k``);
* :class:`ProductStates` numbers the pairs (environment state, joint automaton state) as
  ``env_state * num_joint + joint``, with the joint ids of the product (those of
  :class:`~ldlf.rl.counterfactual.Counterfactual`);
* :class:`TabularProductEnv` is the product MDP with those integers as observations, so
  that every option learner and :func:`~ldlf.rl.options.execution.execute_option` runs on
  it unchanged.
"""

from __future__ import annotations

from typing import Any, Protocol

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ldlf.rl.counterfactual import Counterfactual
from ldlf.rl.envs.dynamics import DiscreteDynamics

__all__ = [
    "StateIndex",
    "GridCellStates",
    "GridHeadingStates",
    "ProductStates",
    "TabularProductEnv",
]


class StateIndex(Protocol):
    """Numbers environment observations: ``index(obs [B, ...]) -> int array [B]``."""

    num_states: int

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """State numbers ``[B]`` of observations ``[B, ...]``."""
        ...


class GridCellStates:
    """A grid position observation ``(x, y, ...)`` as one integer ``y * width + x``.

    For grid worlds whose state is the cell, e.g. the office world.

    Args:
        width, height: the grid size in cells.

    Example:
        >>> GridCellStates(12, 9)(np.array([[2.0, 1.0], [11.0, 8.0]])).tolist()
        [14, 107]
    """

    def __init__(self, width: int, height: int) -> None:
        """Sizes (see the class docstring)."""
        if min(width, height) < 1:
            raise ValueError(f"expected positive width and height, actually: {width}, {height}")
        self.width, self.height = int(width), int(height)
        self.num_states = self.width * self.height

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """State numbers ``[B]`` of observations ``[B, >=2]`` (or one observation)."""
        o = np.asarray(obs, dtype=np.float64).reshape(-1, np.shape(obs)[-1])
        return np.rint(o[:, 1]).astype(np.int64) * self.width + np.rint(o[:, 0]).astype(np.int64)


class GridHeadingStates:
    """The discrete SapientinoCase observation ``(x, y, cos θ, sin θ)`` as one integer.

    Args:
        width, height: the map size in cells.
        num_headings: headings of the dynamics (4 for 90° turns).

    Example:
        >>> idx = GridHeadingStates(3, 2)
        >>> idx(np.array([[2.0, 1.0, 0.0, -1.0]])).tolist(), idx.num_states
        ([23], 24)
    """

    def __init__(self, width: int, height: int, num_headings: int = 4) -> None:
        """Sizes (see the class docstring)."""
        if min(width, height, num_headings) < 1:
            raise ValueError(
                f"expected positive width, height and num_headings, actually: "
                f"{width}, {height}, {num_headings}"
            )
        self.width, self.height, self.num_headings = int(width), int(height), int(num_headings)
        self.num_states = self.width * self.height * self.num_headings

    @classmethod
    def from_env(cls, env: Any) -> GridHeadingStates:
        """For a ``SapientinoCase`` or ``SapientinoVectorEnv`` (possibly wrapped).

        Raises:
            ValueError: the dynamics are not discrete (positions are not cells).
        """
        base = getattr(env, "unwrapped", env)
        dynamics = getattr(base, "dynamics", None)
        if not isinstance(dynamics, DiscreteDynamics) or dynamics.step != 1:
            raise ValueError(
                "expected a SapientinoCase with discrete dynamics of step 1, actually: "
                f"{type(dynamics).__name__}"
            )
        return cls(base.map.width, base.map.height, dynamics.num_headings)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        """State numbers ``[B]`` of observations ``[B, >=4]`` (or one observation)."""
        o = np.asarray(obs, dtype=np.float64).reshape(-1, np.shape(obs)[-1])
        x = np.rint(o[:, 0]).astype(np.int64)
        y = np.rint(o[:, 1]).astype(np.int64)
        turn = 2.0 * np.pi / self.num_headings
        k = np.rint(np.arctan2(o[:, 3], o[:, 2]) / turn).astype(np.int64) % self.num_headings
        return (y * self.width + x) * self.num_headings + k

    def decode(self, state: int) -> tuple[int, int, int]:
        """``(x, y, k)`` of a state number."""
        cell, k = divmod(int(state), self.num_headings)
        y, x = divmod(cell, self.width)
        return x, y, k


class ProductStates:
    """Numbers product states ``(env_state, joint)`` as ``env_state * num_joint + joint``.

    Args:
        env_states: numbers the environment observations.
        automaton: the joint automaton (its joint ids).
    """

    def __init__(self, env_states: StateIndex, automaton: Counterfactual) -> None:
        """See the class docstring."""
        self.env_states = env_states
        self.automaton = automaton
        self.num_joint = automaton.num_states
        self.num_states = int(env_states.num_states) * self.num_joint

    def index(self, env_state: np.ndarray | int, joint: np.ndarray | int) -> np.ndarray:
        """The product state number(s)."""
        return np.asarray(env_state, dtype=np.int64) * self.num_joint + np.asarray(joint)

    def split(self, state: np.ndarray | int) -> tuple[np.ndarray, np.ndarray]:
        """``(env_state, joint)`` of product state number(s)."""
        return np.divmod(np.asarray(state, dtype=np.int64), self.num_joint)

    def __call__(self, obs: dict[str, Any]) -> np.ndarray:
        """Product state numbers ``[B]`` of (batched) product observations."""
        env = self.env_states(np.asarray(obs["obs"]))
        joint = self.automaton.joint_ids(np.asarray(obs["automata"]))
        return self.index(env, joint)


class TabularProductEnv(gym.ObservationWrapper):
    """A product MDP (``TemporalGoalWrapper``) with integer product states as observations.

    Args:
        env: a :class:`~ldlf.rl.wrapper.TemporalGoalWrapper` (or anything observing
            ``{"obs", "automata"}``).
        env_states: numbers the base observations (e.g. :class:`GridHeadingStates`).
        automaton: the joint automaton (joint ids); the wrapper's own product when omitted.

    Example:
        >>> from ldlf.rl import TemporalGoalWrapper
        >>> from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
        >>> base = SapientinoCase()
        >>> env = TabularProductEnv(
        ...     TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler()),
        ...     GridHeadingStates.from_env(base))
        >>> s, _ = env.reset(seed=0)
        >>> env.product.split(s), env.observation_space
        ((np.int64(44), np.int64(0)), Discrete(1120))
    """

    def __init__(
        self, env: gym.Env, env_states: StateIndex, automaton: Counterfactual | None = None
    ) -> None:
        """See the class docstring."""
        super().__init__(env)
        if automaton is None:
            automaton = Counterfactual.for_wrapper(env)
        self.automaton = automaton
        self.product = ProductStates(env_states, automaton)
        self.observation_space = spaces.Discrete(self.product.num_states)

    def observation(self, observation: dict[str, Any]) -> int:
        """The product state number of one observation."""
        return int(self.product(observation)[0])
