"""Tabular MDP machinery: explicit models, exact planning, a simulator, draws, step sizes.

The finite-state learners of :mod:`ldlf.rl.options`, :mod:`ldlf.rl.option_critic` and
:mod:`ldlf.rl.gvf` share this layer; it imports nothing of theirs.

Modules:
    mdp: :class:`~ldlf.rl.tabular.mdp.TabularMDP` (``P[s, a, s']``, ``R[s, a]``) and exact
        planning (value iteration, policy evaluation, greedy policies).
    env: :class:`~ldlf.rl.tabular.env.TabularEnv`, a gymnasium simulator of a tabular MDP.
    sampling: categorical, epsilon-greedy and tie-breaking draws.
    schedules: constant or visit-count step sizes.
    records: the primitive :class:`~ldlf.rl.tabular.records.TabularStep` and the
        :class:`~ldlf.rl.tabular.records.TabularEpisode` of the one-episode-at-a-time
        learners.
"""

from ldlf.rl.tabular.env import TabularEnv
from ldlf.rl.tabular.mdp import (
    SweepResult,
    TabularMDP,
    evaluate_policy,
    greedy_policy,
    iterate_backups,
    q_from_values,
    sweeps_to_tolerance,
    value_iteration,
)
from ldlf.rl.tabular.records import TabularEpisode, TabularStep
from ldlf.rl.tabular.sampling import epsilon_greedy, greedy_with_ties, sample_from_cdf, sample_index
from ldlf.rl.tabular.schedules import VisitStepSize

__all__ = [
    "SweepResult",
    "TabularEnv",
    "TabularEpisode",
    "TabularMDP",
    "TabularStep",
    "VisitStepSize",
    "epsilon_greedy",
    "evaluate_policy",
    "greedy_policy",
    "greedy_with_ties",
    "iterate_backups",
    "q_from_values",
    "sample_from_cdf",
    "sample_index",
    "sweeps_to_tolerance",
    "value_iteration",
]
