"""The records of the tabular learners: one primitive step, one learning episode.

Episodes of the batched product-MDP learners (HRM) are the project's
:class:`ldlf.rl.agents.EpisodeRecord`, as for the policy-gradient agents;
:class:`TabularEpisode` is the record of the tabular learners that play one environment
episode at a time and also report how long each option ran.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["TabularStep", "TabularEpisode"]


@dataclass(frozen=True)
class TabularStep:
    """One primitive step ``(s, a, r, s')`` and whether the episode terminated there."""

    state: int
    action: int
    reward: float
    next_state: int
    terminated: bool


@dataclass(frozen=True)
class TabularEpisode:
    """What happened in one episode played with options.

    Attributes:
        steps: Primitive steps.
        total_reward: Undiscounted sum of rewards.
        discounted_return: Return discounted at the primitive time scale.
        terminated: Whether a terminal state was reached.
        durations: Length of every option run in the episode, in order (the last one may
            have been cut short by the end of the episode; ``(steps,)`` for a learner
            without options).
    """

    steps: int
    total_reward: float
    discounted_return: float
    terminated: bool
    durations: tuple[int, ...]

    @property
    def decisions(self) -> int:
        """Number of options started."""
        return len(self.durations)
