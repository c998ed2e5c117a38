"""Temporal abstraction with options (Sutton, Precup & Singh 1999).

The options framework on finite state spaces (states ``0..num_states-1``, e.g. the
four-rooms cells of :mod:`ldlf.rl.envs.four_rooms`), over the tabular machinery of
:mod:`ldlf.rl.tabular`.  Its neighbours: option-critic and the termination critic in
:mod:`ldlf.rl.option_critic`, general value functions and Horde in :mod:`ldlf.rl.gvf`, and
HRM, the agent whose options are the edges of the goal automaton, in
:mod:`ldlf.rl.agents.hrm` (over the numbered product of
:mod:`ldlf.rl.agents.product_states`).

Modules:
    option: ``Option(I, pi, beta)``, primitive actions as options, semi-Markov options.
    execution: call-and-return execution with an option stack.
    models: exact option models and SMDP value iteration.
    policy_values, interruption: exact values of policies over options, Theorem 2.
    smdp_q, intra_option, model_learning, subgoal: learning with and about options.
    hallway: the hallway options of the four rooms.
    discovery: bottleneck states (betweenness, graph partitioning) and subgoal options.
"""

from ldlf.rl.options.discovery import (
    betweenness_bottlenecks,
    bottleneck_options,
    partition_bottlenecks,
    state_graph,
)
from ldlf.rl.options.execution import Execution, env_stepper, execute_option
from ldlf.rl.options.hallway import (
    TIE_BREAKS,
    hallway_options,
    shortest_path_policy,
    stumble_probabilities,
)
from ldlf.rl.options.interruption import evaluate_interruption
from ldlf.rl.options.intra_option import IntraOptionQLearning
from ldlf.rl.options.model_learning import IntraOptionModelLearner, SMDPModelLearner
from ldlf.rl.options.models import (
    OptionModels,
    concatenate_option_models,
    exact_option_model,
    exact_option_models,
    option_values,
    smdp_value_iteration,
)
from ldlf.rl.options.option import (
    Option,
    OptionBase,
    SemiMarkovOption,
    SequenceOption,
    TimeoutOption,
    primitive_option,
    primitive_options,
)
from ldlf.rl.options.policy_values import (
    PairValues,
    evaluate_call_and_return,
    evaluate_pair_chain,
    evaluate_with_models,
)
from ldlf.rl.options.smdp_q import SMDPQLearning
from ldlf.rl.options.subgoal import (
    SubgoalOptionLearner,
    exact_subgoal_values,
    subgoal_policy_values,
)

__all__ = [
    "Execution",
    "IntraOptionModelLearner",
    "IntraOptionQLearning",
    "Option",
    "OptionBase",
    "OptionModels",
    "PairValues",
    "SMDPModelLearner",
    "SMDPQLearning",
    "SemiMarkovOption",
    "SequenceOption",
    "SubgoalOptionLearner",
    "TIE_BREAKS",
    "TimeoutOption",
    "betweenness_bottlenecks",
    "bottleneck_options",
    "concatenate_option_models",
    "env_stepper",
    "evaluate_call_and_return",
    "evaluate_interruption",
    "evaluate_pair_chain",
    "evaluate_with_models",
    "exact_option_model",
    "exact_option_models",
    "exact_subgoal_values",
    "execute_option",
    "hallway_options",
    "option_values",
    "partition_bottlenecks",
    "primitive_option",
    "primitive_options",
    "shortest_path_policy",
    "smdp_value_iteration",
    "state_graph",
    "stumble_probabilities",
    "subgoal_policy_values",
]
