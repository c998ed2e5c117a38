"""Reinforcement-learning tooling: product-MDP wrapper, environments, agents, options.

Example:
    >>> from ldlf import rl
    >>> from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
    >>> base = SapientinoCase()
    >>> env = rl.TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler())
    >>> env.observation_space["automata"]
    MultiDiscrete([4])
"""

from ldlf.rl.goals import DEFAULT_DFA_CACHE, DFACache, Goal, resolve_goals
from ldlf.rl.labelers import FunctionLabeler, IndexLabeler, InfoKeyLabeler, UnionLabeler
from ldlf.rl.product import GoalProduct
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper
from ldlf.rl.wrapper import LabelError, TemporalGoalWrapper, joint_index, one_hot_automata

__all__ = [
    "TemporalGoalWrapper",
    "VectorTemporalGoalWrapper",
    "LabelError",
    "one_hot_automata",
    "joint_index",
    "DFACache",
    "DEFAULT_DFA_CACHE",
    "Goal",
    "resolve_goals",
    "GoalProduct",
    "FunctionLabeler",
    "InfoKeyLabeler",
    "UnionLabeler",
    "IndexLabeler",
]
