"""Option-critic with a neural network: a shared trunk and three heads.

The network maps state features to ``Q_Omega(s, .)`` (one value per option), termination
probabilities ``beta(s, .)`` (sigmoid) and intra-option policy logits ``[O, A]``.  Learning
is online, one transition at a time, with the losses of :func:`option_critic_losses`:

* critic: ``(target - Q(s, o))^2 / 2`` with the intra-option target
  ``r + gamma [(1 - beta(s', o)) Q(s', o) + beta(s', o) (max_o' Q(s', o') - eta)]``
  (computed without gradient);
* policy: ``-log pi(a|s, o) (target - Q(s, o)) - c_H H(pi(.|s, o))``;
* termination: ``beta(s', o) (Q(s', o) - V(s') + xi + eta)`` with the advantage held fixed,
  whose gradient is the termination-gradient theorem's ``dbeta/dnu A``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import torch
from torch import nn

from ldlf.rl.agents.heads import layer_init
from ldlf.rl.option_critic.episode import play_episode
from ldlf.rl.tabular.records import TabularEpisode
from ldlf.rl.tabular.sampling import sample_index

__all__ = [
    "OptionCriticOutput",
    "OptionCriticNetwork",
    "OptionCriticLosses",
    "option_critic_losses",
    "TorchOptionCritic",
    "one_hot_encoder",
]


@dataclass(frozen=True)
class OptionCriticOutput:
    """Network outputs for a batch: ``q [B, O]``, ``beta [B, O]``, ``logits [B, O, A]``."""

    q: torch.Tensor
    beta: torch.Tensor
    logits: torch.Tensor


class OptionCriticNetwork(nn.Module):
    """Shared MLP trunk with ``Q_Omega``, termination and intra-option policy heads.

    Args:
        num_inputs: Feature size.
        num_actions: Number of primitive actions.
        num_options: Number of options.
        hidden: Widths of the trunk's hidden layers (empty for linear heads on the features).
        temperature: Softmax temperature applied to the policy logits.
    """

    def __init__(
        self,
        num_inputs: int,
        num_actions: int,
        num_options: int,
        hidden: Sequence[int] = (64,),
        temperature: float = 1.0,
    ) -> None:
        super().__init__()
        for name, value in (
            ("num_inputs", num_inputs),
            ("num_actions", num_actions),
            ("num_options", num_options),
        ):
            if value < 1:
                raise ValueError(f"expected a positive {name}, actually: {value}")
        if temperature <= 0:
            raise ValueError(f"expected a positive temperature, actually: {temperature}")
        # the project's torch convention (rl.agents.heads): tanh hidden layers,
        # orthogonal weights, gain sqrt(2) inside, 1 for values, 0.01 for policy logits
        layers: list[nn.Module] = []
        width = num_inputs
        for h in hidden:
            layers += [layer_init(nn.Linear(width, h)), nn.Tanh()]
            width = h
        self.trunk = nn.Sequential(*layers)
        self.q_head = layer_init(nn.Linear(width, num_options), std=1.0)
        self.termination_head = layer_init(nn.Linear(width, num_options), std=0.01)
        self.policy_head = layer_init(nn.Linear(width, num_options * num_actions), std=0.01)
        self.num_actions, self.num_options = num_actions, num_options
        self.temperature = float(temperature)

    def forward(self, features: torch.Tensor) -> OptionCriticOutput:
        """Evaluates the heads on a batch of features ``[B, num_inputs]``."""
        h = self.trunk(features)
        logits = self.policy_head(h).view(-1, self.num_options, self.num_actions) / self.temperature
        return OptionCriticOutput(self.q_head(h), torch.sigmoid(self.termination_head(h)), logits)


@dataclass(frozen=True)
class OptionCriticLosses:
    """The three loss terms and their sum (scalars)."""

    critic: torch.Tensor
    policy: torch.Tensor
    termination: torch.Tensor
    total: torch.Tensor


def option_critic_losses(
    current: OptionCriticOutput,
    following: OptionCriticOutput,
    option: int,
    action: int,
    reward: float,
    terminated: bool,
    *,
    gamma: float,
    termination_regulariser: float = 0.0,
    deliberation_cost: float = 0.0,
    entropy_coef: float = 0.0,
) -> OptionCriticLosses:
    """Option-critic losses for one transition (batch of one).

    Args:
        current: Outputs at ``s`` (with gradient).
        following: Outputs at ``s'`` (with gradient; the target is detached inside).
        option: Running option ``o``.
        action: Action ``a`` taken.
        reward: Reward ``r``.
        terminated: Whether ``s'`` is terminal.
        gamma: Discount factor.
        termination_regulariser: ``xi``.
        deliberation_cost: ``eta``.
        entropy_coef: Weight of the policy-entropy bonus.

    Returns:
        The :class:`OptionCriticLosses`.
    """
    q_s = current.q[0, option]
    with torch.no_grad():
        q2, beta2 = following.q[0], following.beta[0, option]
        target = torch.tensor(float(reward), dtype=q2.dtype)
        if not terminated:
            target = target + gamma * (
                (1.0 - beta2) * q2[option] + beta2 * (q2.max() - deliberation_cost)
            )
        advantage = target - q_s
        term_adv = q2[option] - q2.max() + termination_regulariser + deliberation_cost
    critic = 0.5 * (target - q_s) ** 2
    log_pi = torch.log_softmax(current.logits[0, option], dim=-1)
    entropy = -(log_pi.exp() * log_pi).sum()
    policy = -log_pi[action] * advantage - entropy_coef * entropy
    if terminated:
        termination = torch.zeros((), dtype=q_s.dtype)
    else:
        termination = following.beta[0, option] * term_adv
    return OptionCriticLosses(critic, policy, termination, critic + policy + termination)


def one_hot_encoder(num_states: int) -> Callable[[int], torch.Tensor]:
    """Feature map of a discrete state as a ``[1, num_states]`` one-hot tensor."""
    eye = torch.eye(num_states)

    def encode(state: int) -> torch.Tensor:
        return eye[int(state)].unsqueeze(0)

    return encode


class TorchOptionCritic:
    """Online option-critic agent with an :class:`OptionCriticNetwork`.

    Args:
        num_inputs: Feature size.
        num_actions: Number of actions.
        num_options: Number of options.
        encode: Maps an observation to ``[1, num_inputs]`` features.
        hidden: Trunk widths.
        gamma: Discount factor.
        lr: Learning rate of the RMSprop optimiser.
        epsilon: Exploration of the epsilon-greedy policy over options.
        termination_regulariser: ``xi``.
        deliberation_cost: ``eta``.
        entropy_coef: Entropy bonus weight.
        temperature: Policy softmax temperature.
        seed: Seeds the network initialisation and the agent's generator.
    """

    def __init__(
        self,
        num_inputs: int,
        num_actions: int,
        num_options: int,
        encode: Callable[[int], torch.Tensor],
        *,
        hidden: Sequence[int] = (64,),
        gamma: float = 0.99,
        lr: float = 1e-3,
        epsilon: float = 0.05,
        termination_regulariser: float = 0.01,
        deliberation_cost: float = 0.0,
        entropy_coef: float = 0.01,
        temperature: float = 1.0,
        seed: int = 0,
    ) -> None:
        if not 0.0 <= epsilon <= 1.0:
            raise ValueError(f"expected epsilon in [0, 1], actually: {epsilon}")
        generator_state = torch.random.get_rng_state()
        torch.manual_seed(seed)
        self.net = OptionCriticNetwork(num_inputs, num_actions, num_options, hidden, temperature)
        torch.random.set_rng_state(generator_state)
        self.optimizer = torch.optim.RMSprop(self.net.parameters(), lr=lr)
        self.encode = encode
        self.rng = np.random.default_rng(seed)
        self.gamma, self.epsilon = float(gamma), float(epsilon)
        self.xi, self.eta = termination_regulariser, deliberation_cost
        self.entropy_coef = entropy_coef

    def _select(self, q: torch.Tensor) -> int:
        if self.rng.random() < self.epsilon:
            return int(self.rng.integers(self.net.num_options))
        return int(torch.argmax(q).item())

    def _sample(self, logits: torch.Tensor) -> int:
        probs = torch.softmax(logits, dim=-1).detach().numpy().astype(float)
        return sample_index(probs, self.rng)

    def run_episode(
        self,
        env: gym.Env,
        *,
        seed: int | None = None,
        max_steps: int = 100_000,
        learn: bool = True,
    ) -> TabularEpisode:
        """Plays one episode, updating after every step."""
        following: list[OptionCriticOutput] = []  # the last step's outputs in s'

        def first_option(state: int) -> int:
            with torch.no_grad():
                return self._select(self.net(self.encode(state)).q[0])

        def act(state: int, option: int) -> int:
            with torch.no_grad():
                return self._sample(self.net(self.encode(state)).logits[0, option])

        def transition(s: int, o: int, a: int, r: float, s2: int, terminated: bool) -> float:
            both = self.net(torch.cat([self.encode(s), self.encode(s2)]))
            current = OptionCriticOutput(both.q[:1], both.beta[:1], both.logits[:1])
            following[:] = [OptionCriticOutput(both.q[1:], both.beta[1:], both.logits[1:])]
            if learn:
                losses = option_critic_losses(
                    current,
                    following[0],
                    o,
                    a,
                    r,
                    terminated,
                    gamma=self.gamma,
                    termination_regulariser=self.xi,
                    deliberation_cost=self.eta,
                    entropy_coef=self.entropy_coef,
                )
                self.optimizer.zero_grad()
                losses.total.backward()
                self.optimizer.step()
            return float(following[0].beta[0, o].detach())

        return play_episode(
            env,
            self.rng,
            self.gamma,
            first_option=first_option,
            act=act,
            transition=transition,
            next_option=lambda s: self._select(following[0].q[0].detach()),
            seed=seed,
            max_steps=max_steps,
        )
