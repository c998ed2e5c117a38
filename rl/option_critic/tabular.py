"""Tabular option-critic (Bacon, Harb & Precup 2017) with a deliberation cost (Harb et al. 2018).

Intra-option policies are softmax ``pi(a|s, o) ∝ exp(theta[s, o, a] / T)``, terminations
sigmoid ``beta(s, o) = sigmoid(nu[s, o])`` and the policy over options is epsilon-greedy
on the critic ``Q_Omega``.  After each primitive step ``(s, o, a, r, s')``:

* critic (intra-option Q-learning, with switching cost ``eta``)::

      target = r + gamma [(1 - beta(s', o)) Q(s', o) + beta(s', o) (max_o' Q(s', o') - eta)]
      Q_Omega(s, o) += alpha_c (target - Q_Omega(s, o)),  Q_U(s, o, a) likewise

* intra-option policy gradient (Theorem 1), with baseline ``Q_Omega(s, o)``::

      theta[s, o] += alpha_theta (Q_U(s, o, a) - Q_Omega(s, o)) (e_a - pi(.|s, o))

  (the gradient of ``log pi`` is ``(e_a - pi) / T``; the factor ``1/T`` is folded into the
  step size);

* termination gradient (Theorem 2), with regulariser ``xi`` and cost ``eta``::

      nu[s', o] -= alpha_beta beta(1 - beta) (Q_Omega(s', o) - V_Omega(s') + xi + eta)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from ldlf.rl.option_critic.episode import play_episode
from ldlf.rl.tabular.records import TabularEpisode
from ldlf.rl.tabular.sampling import epsilon_greedy, sample_index

__all__ = ["OptionCriticConfig", "TabularOptionCritic", "softmax", "sigmoid"]


def softmax(logits: np.ndarray, temperature: float = 1.0) -> np.ndarray:
    """Numerically stable softmax of ``logits / temperature`` along the last axis."""
    z = np.asarray(logits, dtype=float) / temperature
    z = z - z.max(axis=-1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=-1, keepdims=True)


def sigmoid(x: np.ndarray | float) -> np.ndarray | float:
    """Logistic function."""
    return 1.0 / (1.0 + np.exp(-np.asarray(x, dtype=float)))


def _positive(name: str, value: float) -> None:
    if not value > 0:
        raise ValueError(f"expected a positive {name}, actually: {value}")


@dataclass(frozen=True)
class OptionCriticConfig:
    """Hyper-parameters of tabular option-critic.

    The defaults are our reading of the tabular four-rooms setup of Bacon et al. (2017);
    they were not tuned here.

    Attributes:
        num_options: Number of options.
        gamma: Discount factor.
        critic_lr: Step size of ``Q_Omega`` and ``Q_U``.
        policy_lr: Step size of the intra-option policies.
        termination_lr: Step size of the terminations.
        temperature: Softmax temperature ``T``.
        epsilon: Exploration of the epsilon-greedy policy over options.
        termination_regulariser: ``xi``, added to the advantage in the termination gradient.
        deliberation_cost: ``eta``, the switching cost paid whenever an option terminates.
        baseline: Whether to subtract ``Q_Omega(s, o)`` in the policy gradient.
    """

    num_options: int = 4
    gamma: float = 0.99
    critic_lr: float = 0.5
    policy_lr: float = 0.25
    termination_lr: float = 0.25
    temperature: float = 0.01
    epsilon: float = 0.01
    termination_regulariser: float = 0.0
    deliberation_cost: float = 0.0
    baseline: bool = True

    def __post_init__(self) -> None:
        if self.num_options < 1:
            raise ValueError(f"expected at least one option, actually: {self.num_options}")
        if not 0.0 <= self.gamma <= 1.0:
            raise ValueError(f"expected gamma in [0, 1], actually: {self.gamma}")
        if not 0.0 <= self.epsilon <= 1.0:
            raise ValueError(f"expected epsilon in [0, 1], actually: {self.epsilon}")
        for name in ("critic_lr", "policy_lr", "temperature"):
            _positive(name, getattr(self, name))
        if self.termination_lr < 0:
            raise ValueError(f"expected termination_lr >= 0, actually: {self.termination_lr}")


class TabularOptionCritic:
    """Option-critic learner over a finite state space.

    Args:
        num_states: Number of states.
        num_actions: Number of primitive actions.
        config: Hyper-parameters.
        seed: Seed of the agent's generator (actions, options, terminations).
    """

    def __init__(
        self,
        num_states: int,
        num_actions: int,
        config: OptionCriticConfig | None = None,
        *,
        seed: int | None = None,
    ) -> None:
        self.config = config or OptionCriticConfig()
        num_options = self.config.num_options
        self.rng = np.random.default_rng(seed)
        self.theta = np.zeros((num_states, num_options, num_actions))
        self.nu = np.zeros((num_states, num_options))
        self.q_omega = np.zeros((num_states, num_options))
        self.q_u = np.zeros((num_states, num_options, num_actions))
        self._all = np.ones(num_options, dtype=bool)

    def policy(self, state: int, option: int) -> np.ndarray:
        """``pi(.|s, o)``."""
        return softmax(self.theta[state, option], self.config.temperature)

    def termination(self, state: int, option: int) -> float:
        """``beta(s, o)``."""
        return 1.0 / (1.0 + math.exp(-self.nu[state, option]))

    def policies(self) -> np.ndarray:
        """All intra-option policies as ``pi[o, s, a]``."""
        return softmax(self.theta, self.config.temperature).transpose(1, 0, 2)

    def terminations(self) -> np.ndarray:
        """All terminations as ``beta[o, s]``."""
        return np.asarray(sigmoid(self.nu)).T

    def select_option(self, state: int) -> int:
        """Epsilon-greedy option in ``state``."""
        return epsilon_greedy(self.q_omega[state], self._all, self.config.epsilon, self.rng)

    def act(self, state: int, option: int) -> int:
        """Samples a primitive action from ``pi(.|s, o)``."""
        return sample_index(self.policy(state, option), self.rng)

    def update(
        self,
        state: int,
        option: int,
        action: int,
        reward: float,
        next_state: int,
        terminated: bool,
    ) -> float:
        """Critic, intra-option policy and termination updates for one transition.

        Returns:
            The critic's TD error on ``Q_Omega(s, o)``.
        """
        cfg = self.config
        s, o, a, s2 = state, option, action, next_state
        beta2 = self.termination(s2, o)
        target = reward
        if not terminated:
            best = float(self.q_omega[s2].max())
            target += cfg.gamma * (
                (1.0 - beta2) * self.q_omega[s2, o] + beta2 * (best - cfg.deliberation_cost)
            )
        error = target - self.q_omega[s, o]
        self.q_omega[s, o] += cfg.critic_lr * error
        self.q_u[s, o, a] += cfg.critic_lr * (target - self.q_u[s, o, a])
        advantage = self.q_u[s, o, a] - (self.q_omega[s, o] if cfg.baseline else 0.0)
        grad = -self.policy(s, o)
        grad[a] += 1.0
        self.theta[s, o] += cfg.policy_lr * advantage * grad
        if not terminated:
            term_adv = (
                self.q_omega[s2, o]
                - float(self.q_omega[s2].max())
                + cfg.termination_regulariser
                + cfg.deliberation_cost
            )
            self.nu[s2, o] -= cfg.termination_lr * beta2 * (1.0 - beta2) * term_adv
        return float(error)

    def run_episode(
        self,
        env: gym.Env,
        *,
        seed: int | None = None,
        max_steps: int = 100_000,
        learn: bool = True,
    ) -> TabularEpisode:
        """Plays one episode, learning online.

        Args:
            env: Gymnasium env with integer observations (e.g. ``FourRoomsEnv``).
            seed: Passed to ``env.reset``.
            max_steps: Hard cap on primitive steps (the env may truncate earlier).
            learn: Whether to update the parameters.

        Returns:
            The :class:`~ldlf.rl.tabular.records.TabularEpisode` (see
            :func:`~ldlf.rl.option_critic.episode.play_episode`).
        """

        def transition(s: int, o: int, a: int, r: float, s2: int, terminated: bool) -> float:
            if learn:
                self.update(s, o, a, r, s2, terminated)
            return self.termination(s2, o)

        return play_episode(
            env,
            self.rng,
            self.config.gamma,
            first_option=self.select_option,
            act=self.act,
            transition=transition,
            next_option=self.select_option,
            seed=seed,
            max_steps=max_steps,
        )
