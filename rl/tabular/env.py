"""A gymnasium environment that samples from a :class:`~ldlf.rl.tabular.mdp.TabularMDP`."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ldlf.rl.actions import discrete_action
from ldlf.rl.tabular.mdp import TabularMDP
from ldlf.rl.tabular.sampling import sample_from_cdf

__all__ = ["TabularEnv"]


class TabularEnv(gym.Env[int, int]):
    """Simulator of a finite MDP with Discrete observations and actions.

    The episode terminates on entering a terminal state of the model and is truncated
    after ``max_episode_steps`` steps (if given).  ``reset`` accepts
    ``options={"state": s}`` to start from a chosen state.

    Args:
        mdp: The model to sample from (its ``transition_rewards`` are the rewards).
        start_distribution: Probabilities of the initial state; uniform over the
            non-terminal states when omitted.
        max_episode_steps: Truncation horizon, or ``None`` for no limit.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        mdp: TabularMDP,
        start_distribution: np.ndarray | None = None,
        *,
        max_episode_steps: int | None = None,
    ) -> None:
        super().__init__()
        if max_episode_steps is not None and max_episode_steps <= 0:
            raise ValueError(
                f"expected a positive max_episode_steps or None, actually: {max_episode_steps}"
            )
        self.max_episode_steps = max_episode_steps
        # gymnasium types Discrete as a space of np.int64; the states and actions here are
        # Python ints, which Discrete accepts (Env[int, int] is what reset/step return)
        self.observation_space = spaces.Discrete(mdp.num_states)  # type: ignore[assignment]
        self.action_space = spaces.Discrete(mdp.num_actions)  # type: ignore[assignment]
        self._shape = (mdp.num_states, mdp.num_actions)
        self._state = -1
        self._elapsed = 0
        self._done = True
        self._set_model(mdp, start_distribution)

    def _set_model(self, mdp: TabularMDP, start_distribution: np.ndarray | None) -> None:
        if (mdp.num_states, mdp.num_actions) != self._shape:
            raise ValueError(
                "expected a model with "
                f"{self._shape} states/actions, actually: "
                f"{(mdp.num_states, mdp.num_actions)}"
            )
        if start_distribution is None:
            start = mdp.continuation.copy()
            if start.sum() == 0:
                raise ValueError("expected at least one non-terminal state, actually: none")
        else:
            start = np.asarray(start_distribution, dtype=float)
            if start.shape != (mdp.num_states,) or np.any(start < 0) or start.sum() <= 0:
                raise ValueError(
                    f"expected a non-negative start distribution over {mdp.num_states} states, "
                    f"actually: shape {start.shape}"
                )
        self.mdp = mdp
        self._start_cdf = np.cumsum(start / start.sum())
        self._cdf = np.cumsum(mdp.transitions, axis=2)
        self._rewards = mdp.transition_rewards
        self._terminal = mdp.terminal

    @property
    def state(self) -> int:
        """The current state index (``-1`` before the first reset)."""
        return self._state

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        """Starts an episode.

        Args:
            seed: Seeds the environment's generator.
            options: ``{"state": s}`` starts from state ``s``.

        Returns:
            The initial observation and an info dict.
        """
        super().reset(seed=seed)
        if options and "state" in options:
            state = int(options["state"])
            if not 0 <= state < self.mdp.num_states:
                raise ValueError(
                    f"expected a start state in [0, {self.mdp.num_states}), actually: {state}"
                )
        else:
            state = sample_from_cdf(self._start_cdf, self.np_random)
        self._state = state
        self._elapsed = 0
        self._done = bool(self._terminal[state])
        return state, {}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        """Takes one primitive action.

        Args:
            action: An action index.

        Returns:
            ``(observation, reward, terminated, truncated, info)``.
        """
        a = discrete_action(action, self.mdp.num_actions)
        if self._done:
            raise RuntimeError("the episode is over; call reset() before step()")
        s = self._state
        nxt = sample_from_cdf(self._cdf[s, a], self.np_random)
        reward = float(self._rewards[s, a, nxt])
        self._state = nxt
        self._elapsed += 1
        terminated = bool(self._terminal[nxt])
        truncated = (
            not terminated
            and self.max_episode_steps is not None
            and self._elapsed >= self.max_episode_steps
        )
        self._done = terminated or truncated
        return nxt, reward, terminated, bool(truncated), {}
