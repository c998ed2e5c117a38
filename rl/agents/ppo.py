"""Proximal policy optimisation (PPO, clipped) over a vector of product-MDP environments.

The same rollout machinery as A2C (:mod:`ldlf.rl.agents.rollout`) and the same multi-head
networks; only the update differs (Schulman et al. 2017, as in cleanrl's ``ppo.py`` and
Stable-Baselines3's PPO): after each rollout of ``n_steps`` from every sub-environment,
``update_epochs`` passes over the valid transitions in ``num_minibatches`` shuffled
minibatches, each one gradient step on

    ``L = -mean(min(A ρ, A clip(ρ, 1-ε, 1+ε))) + vf_coef · L_V - ent_coef · H``

with ``ρ = π(a|s) / π_old(a|s)`` (``π_old`` the policy that collected the rollout),
advantages ``A`` from GAE(λ) (standardised per minibatch when ``normalize_advantage``), and
``L_V = mean(max((V - R)², (V_old + clip(V - V_old, -ε, ε) - R)²))`` when ``clip_vloss``
(else the plain squared error).  With ``target_kl`` set, an update stops its epochs once the
approximate KL ``mean((ρ - 1) - log ρ)`` of a minibatch exceeds it.  With
``config.counterfactual`` each minibatch also trains the critics on its steps'
counterfactual targets (:mod:`ldlf.rl.agents.counterfactual_critic`, targets computed once per
rollout), weighted by ``vf_coef``.
"""

from __future__ import annotations

import torch

from ldlf.rl.agents.config import PPOConfig
from ldlf.rl.agents.flat_batch import flatten_rollout
from ldlf.rl.agents.rollout import Rollout, RolloutAgent, UpdateStats

__all__ = ["PPO", "PPOConfig", "ppo_loss"]


def ppo_loss(
    new_log_probs: torch.Tensor,
    old_log_probs: torch.Tensor,
    advantages: torch.Tensor,
    values: torch.Tensor,
    old_values: torch.Tensor,
    returns: torch.Tensor,
    clip_coef: float,
    clip_vloss: bool,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """The clipped policy loss, the value loss, the approximate KL and the clip fraction.

    Example:
        >>> one = torch.ones(1)
        >>> pl, vl, kl, frac = ppo_loss(torch.log(1.5 * one), 0 * one, one, 0 * one, 0 * one,
        ...                             one, clip_coef=0.2, clip_vloss=False)
        >>> round(pl.item(), 6), vl.item(), frac.item()   # ratio 1.5 clipped to 1.2
        (-1.2, 1.0, 1.0)
    """
    log_ratio = new_log_probs - old_log_probs
    ratio = log_ratio.exp()
    pg = torch.max(
        -advantages * ratio, -advantages * ratio.clamp(1.0 - clip_coef, 1.0 + clip_coef)
    ).mean()
    if clip_vloss:
        clipped = old_values + (values - old_values).clamp(-clip_coef, clip_coef)
        v_loss = torch.max((values - returns) ** 2, (clipped - returns) ** 2).mean()
    else:
        v_loss = ((values - returns) ** 2).mean()
    with torch.no_grad():
        approx_kl = ((ratio - 1.0) - log_ratio).mean()
        clip_fraction = ((ratio - 1.0).abs() > clip_coef).float().mean()
    return pg, v_loss, approx_kl, clip_fraction


class PPO(RolloutAgent):
    """Clipped PPO (see the module docstring and :class:`~ldlf.rl.agents.rollout.RolloutAgent`).

    Example:
        >>> from ldlf.rl.envs import SapientinoVectorEnv, order_formula
        >>> from ldlf.rl.labelers import IndexLabeler
        >>> from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper
        >>> from ldlf.rl.agents import make_network
        >>> base = SapientinoVectorEnv(4)
        >>> envs = VectorTemporalGoalWrapper(base, [(order_formula(base.colors), 1.0)],
        ...                                  IndexLabeler("beep_color_index", base.map_colors))
        >>> net = make_network("shared", 4, 5, [4], seed=0)
        >>> agent = PPO(envs, net, PPOConfig(n_steps=8, counterfactual=True), seed=0)
        >>> [s.step for s in agent.learn(64)]
        [32, 64]
    """

    config_class = PPOConfig
    config: PPOConfig

    def update(self, rollout: Rollout, learning_rate: float | None = None) -> UpdateStats:
        """``update_epochs`` passes of minibatch steps on one rollout of :meth:`collect`."""
        c = self.config
        batch = flatten_rollout(rollout, *self.advantages(rollout))
        obs, auto, actions = batch.obs, batch.automata, batch.actions
        old_logp, old_values = batch.log_probs, batch.values
        adv, returns = batch.advantages, batch.returns
        lr = self._set_lr(learning_rate)
        cf = None
        if self.counterfactual is not None:
            cf = self.counterfactual.batch(self.network, rollout)
            k = self.counterfactual.states.shape[0]
        n = obs.shape[0]
        size = max(1, n // c.num_minibatches)
        sums = torch.zeros(5)
        count, grad_norm, stop = 0, 0.0, False
        last_kl = last_frac = 0.0
        for _ in range(c.update_epochs):
            order = torch.randperm(n, generator=self.generator)
            for start in range(0, n, size):
                mb = order[start : start + size]
                if mb.numel() < 2 and n >= 2:
                    continue
                _, logp, entropy, value = self.network.get_action_and_value(
                    obs[mb], auto[mb], actions[mb]
                )
                a = adv[mb]
                if c.normalize_advantage and a.numel() > 1:
                    a = (a - a.mean()) / (a.std() + 1e-8)
                pg, v_loss, kl, frac = ppo_loss(
                    logp,
                    old_logp[mb],
                    a,
                    value,
                    old_values[mb],
                    returns[mb],
                    c.clip_coef,
                    c.clip_vloss,
                )
                ent = entropy.mean()
                cf_loss = torch.zeros(())
                if cf is not None and self.counterfactual is not None:
                    cf_loss = self.counterfactual.loss(self.network, cf.select(mb, k))
                loss = pg + c.vf_coef * (v_loss + cf_loss) - c.ent_coef * ent
                grad_norm = self._step(loss)
                sums += torch.tensor(
                    [pg.item(), v_loss.item(), ent.item(), loss.item(), cf_loss.item()]
                )
                count += 1
                last_kl, last_frac = kl.item(), frac.item()
                if c.target_kl is not None and last_kl > c.target_kl:
                    stop = True
                    break
            if stop:
                break
        mean = (sums / max(1, count)).tolist()
        return UpdateStats(
            update=0,
            step=0,
            policy_loss=mean[0],
            value_loss=mean[1],
            entropy=mean[2],
            loss=mean[3],
            grad_norm=grad_norm,
            learning_rate=lr,
            episodes=(),
            cf_value_loss=mean[4],
            approx_kl=last_kl,
            clip_fraction=last_frac,
        )
