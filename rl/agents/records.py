"""The records the learners keep: finished episodes and what an update did.

:class:`EpisodeRecord` is every learner's episode (A2C, PPO, DQN, tabular Q, HRM, the
evaluation); :class:`UpdateStats` is what one actor-critic update reports.

Example:
    >>> EpisodeRecord(step=40, env=0, ret=1.0, length=12, success=True, terminated=True).task
    0
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["EpisodeRecord", "UpdateStats"]


@dataclass(frozen=True)
class EpisodeRecord:
    """One finished episode.

    Attributes:
        step: the agent's environment-step count when the episode ended.
        env: the sub-environment index.
        ret: the undiscounted return.
        length: the number of transitions.
        success: whether every goal was satisfied at the end (``info["satisfied"]``), or
            None when the environment does not report it.
        terminated: ended by termination (False: truncated).
        task: the task index, for learners trained on several tasks at once (else 0).
    """

    step: int
    env: int
    ret: float
    length: int
    success: bool | None
    terminated: bool
    task: int = 0


@dataclass(frozen=True)
class UpdateStats:
    """What one update did.

    Attributes:
        update: the update number (1-based).
        step: environment steps (valid transitions over all sub-environments) so far.
        policy_loss, value_loss, entropy, loss: the loss terms of the update (PPO: means
            over its minibatches).
        grad_norm: the gradient norm before clipping (PPO: of the last minibatch).
        learning_rate: the step size used.
        episodes: the episodes that ended during this update's rollout.
        cf_value_loss: the counterfactual critics' loss (0 when they are off).
        approx_kl: PPO's approximate KL of the new policy from the rollout's (A2C: 0).
        clip_fraction: PPO's fraction of clipped ratios (A2C: 0).
    """

    update: int
    step: int
    policy_loss: float
    value_loss: float
    entropy: float
    loss: float
    grad_norm: float
    learning_rate: float
    episodes: tuple[EpisodeRecord, ...]
    cf_value_loss: float = 0.0
    approx_kl: float = 0.0
    clip_fraction: float = 0.0

    def progress(self) -> str:
        """The algorithm's part of a progress line."""
        text = f"entropy {self.entropy:.3f}  value_loss {self.value_loss:.4f}"
        if self.cf_value_loss:
            text += f"  cf_value_loss {self.cf_value_loss:.4f}"
        if self.approx_kl:
            text += f"  kl {self.approx_kl:.4f}"
        return text
