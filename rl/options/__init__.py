"""Temporal abstraction with options (Sutton, Precup & Singh 1999; Bacon et al. 2017).

Modules:
    option: ``Option(I, pi, beta)``, primitive actions as options, semi-Markov options.
    execution: call-and-return execution with an option stack.
    mdp: tabular MDPs and exact planning.
    models: exact option models and SMDP value iteration.
    grid, four_rooms, tabular_env, hallway: the four-rooms gridworld and hallway options.
"""

from rl.options.execution import Execution, Transition, env_stepper, execute_option
from rl.options.four_rooms import FOUR_ROOMS_MAP, FourRoomsEnv, register_four_rooms
from rl.options.grid import GridLayout, parse_grid_map
from rl.options.hallway import hallway_options, shortest_path_policy
from rl.options.mdp import (
    TabularMDP,
    evaluate_policy,
    greedy_policy,
    q_from_values,
    sweeps_to_tolerance,
    value_iteration,
)
from rl.options.models import (
    OptionModels,
    exact_option_model,
    exact_option_models,
    option_values,
    smdp_value_iteration,
)
from rl.options.option import (
    Option,
    OptionBase,
    SemiMarkovOption,
    SequenceOption,
    TimeoutOption,
    primitive_option,
    primitive_options,
)
from rl.options.tabular_env import TabularEnv

__all__ = [
    "Execution",
    "FOUR_ROOMS_MAP",
    "FourRoomsEnv",
    "GridLayout",
    "Option",
    "OptionBase",
    "OptionModels",
    "SemiMarkovOption",
    "SequenceOption",
    "TabularEnv",
    "TabularMDP",
    "TimeoutOption",
    "Transition",
    "env_stepper",
    "evaluate_policy",
    "exact_option_model",
    "exact_option_models",
    "execute_option",
    "greedy_policy",
    "hallway_options",
    "option_values",
    "parse_grid_map",
    "primitive_option",
    "primitive_options",
    "q_from_values",
    "register_four_rooms",
    "shortest_path_policy",
    "smdp_value_iteration",
    "sweeps_to_tolerance",
    "value_iteration",
]
