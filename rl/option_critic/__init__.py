"""Option-critic (Bacon, Harb & Precup 2017) and the termination critic (Harutyunyan et al. 2019).

Modules:
    tabular: tabular option-critic (:class:`~ldlf.rl.option_critic.tabular.TabularOptionCritic`).
    exact: its gradient theorems computed exactly on a tabular MDP.
    actor_critic: the primitive actor-critic baseline.
    termination_critic: terminations optimised for predictability (ACTC, exact tabular).
    batched: the tabular learners vectorised across independent runs.
    neural: option-critic with a neural network (import it explicitly; it loads torch).
    episode: the episode loop the one-run learners share.
"""

from ldlf.rl.option_critic.actor_critic import TabularActorCritic
from ldlf.rl.option_critic.exact import (
    exact_option_critic,
    intra_option_policy_gradient,
    termination_gradient,
)
from ldlf.rl.option_critic.tabular import OptionCriticConfig, TabularOptionCritic
from ldlf.rl.option_critic.termination_critic import ActorTerminationCritic

__all__ = [
    "ActorTerminationCritic",
    "OptionCriticConfig",
    "TabularActorCritic",
    "TabularOptionCritic",
    "exact_option_critic",
    "intra_option_policy_gradient",
    "termination_gradient",
]
