"""Primitive-action actor-critic baseline for the option-critic experiments.

It is the single-option special case of :class:`~ldlf.rl.option_critic.tabular.TabularOptionCritic`
(where ``Q_Omega`` reduces to ``V`` and ``Q_U`` to ``Q``), with the same step sizes::

    target = r + gamma V(s')
    V(s) += alpha_c (target - V(s)),  Q(s, a) += alpha_c (target - Q(s, a))
    theta[s] += alpha_theta (Q(s, a) - V(s)) (e_a - pi(.|s))
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from ldlf.rl.option_critic.episode import play_episode
from ldlf.rl.option_critic.tabular import softmax
from ldlf.rl.tabular.records import TabularEpisode
from ldlf.rl.tabular.sampling import sample_index

__all__ = ["TabularActorCritic"]


class TabularActorCritic:
    """Tabular softmax actor-critic over primitive actions.

    Args:
        num_states: Number of states.
        num_actions: Number of actions.
        gamma: Discount factor.
        critic_lr: Step size of ``V`` and ``Q``.
        policy_lr: Step size of the policy logits.
        temperature: Softmax temperature.
        baseline: Whether to subtract ``V(s)`` from ``Q(s, a)`` in the policy gradient.
        seed: Seed of the agent's generator.
    """

    def __init__(
        self,
        num_states: int,
        num_actions: int,
        *,
        gamma: float = 0.99,
        critic_lr: float = 0.5,
        policy_lr: float = 0.25,
        temperature: float = 0.01,
        baseline: bool = True,
        seed: int | None = None,
    ) -> None:
        if not 0.0 <= gamma <= 1.0:
            raise ValueError(f"expected gamma in [0, 1], actually: {gamma}")
        for name, value in (
            ("critic_lr", critic_lr),
            ("policy_lr", policy_lr),
            ("temperature", temperature),
        ):
            if not value > 0:
                raise ValueError(f"expected a positive {name}, actually: {value}")
        self.gamma, self.critic_lr, self.policy_lr = float(gamma), critic_lr, policy_lr
        self.temperature = float(temperature)
        self.baseline = bool(baseline)
        self.rng = np.random.default_rng(seed)
        self.theta = np.zeros((num_states, num_actions))
        self.v = np.zeros(num_states)
        self.q = np.zeros((num_states, num_actions))

    def policy(self, state: int) -> np.ndarray:
        """``pi(.|s)``."""
        return softmax(self.theta[state], self.temperature)

    def act(self, state: int) -> int:
        """Samples an action."""
        return sample_index(self.policy(state), self.rng)

    def update(
        self, state: int, action: int, reward: float, next_state: int, terminated: bool
    ) -> float:
        """One actor-critic step; returns the TD error of ``V(s)``."""
        target = reward if terminated else reward + self.gamma * self.v[next_state]
        error = target - self.v[state]
        self.v[state] += self.critic_lr * error
        self.q[state, action] += self.critic_lr * (target - self.q[state, action])
        grad = -self.policy(state)
        grad[action] += 1.0
        advantage = self.q[state, action] - (self.v[state] if self.baseline else 0.0)
        self.theta[state] += self.policy_lr * advantage * grad
        return float(error)

    def run_episode(
        self,
        env: gym.Env,
        *,
        seed: int | None = None,
        max_steps: int = 100_000,
        learn: bool = True,
    ) -> TabularEpisode:
        """Plays one episode, learning online (``durations`` holds the episode length)."""

        def transition(s: int, o: int, a: int, r: float, s2: int, terminated: bool) -> None:
            if learn:
                self.update(s, a, r, s2, terminated)

        return play_episode(
            env,
            self.rng,
            self.gamma,
            first_option=lambda s: 0,
            act=lambda s, o: self.act(s),
            transition=transition,
            next_option=lambda s: 0,
            seed=seed,
            max_steps=max_steps,
        )
