"""Synchronous advantage actor-critic (A2C) over a vector of product-MDP environments.

The loop follows cleanrl's and Stable-Baselines3's A2C (the rollout machinery is
:mod:`ldlf.rl.agents.rollout`'s): collect ``n_steps`` transitions from every sub-environment with
the current policy, compute n-step returns or GAE(λ) advantages, then one gradient step on
``policy_loss + vf_coef * value_loss - ent_coef * entropy`` with the gradient norm clipped.
With ``gae_lambda = 1`` the advantages are the n-step returns of the rollout minus the values
(SB3's default A2C).  With ``config.counterfactual`` the value loss gains the counterfactual
critics' term (:mod:`ldlf.rl.agents.counterfactual_critic`), weighted by ``vf_coef`` too.
"""

from __future__ import annotations

import torch

from ldlf.rl.agents.config import A2CConfig
from ldlf.rl.agents.flat_batch import flatten_rollout
from ldlf.rl.agents.rollout import Rollout, RolloutAgent, UpdateStats

__all__ = ["A2C", "A2CConfig"]


class A2C(RolloutAgent):
    """Synchronous A2C (see the module docstring and :class:`~ldlf.rl.agents.rollout.RolloutAgent`).

    Example:
        >>> import gymnasium as gym
        >>> from ldlf import rl
        >>> from ldlf.rl.envs import SapientinoLabeler, order_formula
        >>> from ldlf.rl.agents import make_network
        >>> def make():
        ...     base = gym.make("ldlf/SapientinoCase-v0")
        ...     return rl.TemporalGoalWrapper(base, [(order_formula(["red", "green"]), 1.0)],
        ...                                   SapientinoLabeler())
        >>> envs = gym.vector.SyncVectorEnv([make, make])
        >>> net = make_network("shared", 4, 5, [4], seed=0)
        >>> agent = A2C(envs, net, A2CConfig(n_steps=4), seed=0)
        >>> [s.step for s in agent.learn(16)]
        [8, 16]
    """

    config_class = A2CConfig

    def update(self, rollout: Rollout, learning_rate: float | None = None) -> UpdateStats:
        """One gradient step on a rollout of :meth:`collect`; returns the loss terms."""
        c = self.config
        batch = flatten_rollout(rollout, *self.advantages(rollout))
        obs, auto, actions = batch.obs, batch.automata, batch.actions
        adv, returns = batch.advantages, batch.returns
        if c.normalize_advantage and adv.numel() > 1:
            adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        lr = self._set_lr(learning_rate)
        _, logp, entropy, value = self.network.get_action_and_value(obs, auto, actions)
        policy_loss = -(adv * logp).mean()
        value_loss = ((returns - value) ** 2).mean()
        ent = entropy.mean()
        cf_loss = torch.zeros(())
        if self.counterfactual is not None:
            cf_loss = self.counterfactual.loss(
                self.network, self.counterfactual.batch(self.network, rollout)
            )
        loss = policy_loss + c.vf_coef * (value_loss + cf_loss) - c.ent_coef * ent
        grad_norm = self._step(loss)
        return UpdateStats(
            update=0,
            step=0,
            policy_loss=policy_loss.item(),
            value_loss=value_loss.item(),
            entropy=ent.item(),
            loss=loss.item(),
            grad_norm=grad_norm,
            learning_rate=lr,
            episodes=(),
            cf_value_loss=cf_loss.item(),
        )
