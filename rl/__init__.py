"""Reinforcement-learning tooling: product-MDP wrapper, environments, agents, options.

Example:
    >>> from ldlf import rl
    >>> from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
    >>> base = SapientinoCase()
    >>> env = rl.TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler())
    >>> env.observation_space["automata"]
    MultiDiscrete([4])
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ldlf.lazy import lazy_attributes

if TYPE_CHECKING:
    from ldlf.rl.goals import DEFAULT_DFA_CACHE, DFACache, Goal, resolve_goals
    from ldlf.rl.labelers import FunctionLabeler, IndexLabeler, InfoKeyLabeler, UnionLabeler
    from ldlf.rl.product import GoalProduct
    from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper
    from ldlf.rl.wrapper import LabelError, TemporalGoalWrapper, joint_index, one_hot_automata

# Imported on first use: ``ldlf train``'s parser reads ``ldlf.rl.training.config``, which
# must load without gymnasium or torch (the core install has neither).
_LAZY: dict[str, str] = {
    "DEFAULT_DFA_CACHE": "ldlf.rl.goals",
    "DFACache": "ldlf.rl.goals",
    "Goal": "ldlf.rl.goals",
    "resolve_goals": "ldlf.rl.goals",
    "FunctionLabeler": "ldlf.rl.labelers",
    "IndexLabeler": "ldlf.rl.labelers",
    "InfoKeyLabeler": "ldlf.rl.labelers",
    "UnionLabeler": "ldlf.rl.labelers",
    "GoalProduct": "ldlf.rl.product",
    "VectorTemporalGoalWrapper": "ldlf.rl.vector_wrapper",
    "LabelError": "ldlf.rl.wrapper",
    "TemporalGoalWrapper": "ldlf.rl.wrapper",
    "joint_index": "ldlf.rl.wrapper",
    "one_hot_automata": "ldlf.rl.wrapper",
}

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

__getattr__ = lazy_attributes(__name__, _LAZY)
