"""Temporal abstraction with options (Sutton, Precup & Singh 1999; Bacon et al. 2017).

How options relate to the product MDP.  The options framework works on finite state
spaces (states ``0..num_states-1``, e.g. the four-rooms cells).  The product MDP of
:class:`ldlf.rl.TemporalGoalWrapper` is such a space once its observations are numbered:
:mod:`~ldlf.rl.options.product_states` numbers the pairs (environment state, joint
automaton state) and :class:`~ldlf.rl.options.product_states.TabularProductEnv` is the
product with those numbers as observations, so every learner here runs on it unchanged.
The goal automaton also *gives* options: :mod:`~ldlf.rl.options.automaton` makes one per
edge between distinct automaton states (subgoal: the edge's guard; termination: any change
of automaton state), and :mod:`~ldlf.rl.options.hrm` learns them all off-policy from every
transition, with a policy over options per automaton state (HRM, Toro Icarte et al. 2022).

Modules:
    option: ``Option(I, pi, beta)``, primitive actions as options, semi-Markov options.
    execution: call-and-return execution with an option stack.
    records: the primitive ``Step`` and the ``Episode`` record of the tabular learners.
    mdp: tabular MDPs and exact planning.
    models: exact option models and SMDP value iteration.
    evaluation, interruption: exact evaluation of policies over options, Theorem 2.
    smdp_q, intra_option, model_learning, subgoal: learning with and about options.
    option_critic, option_critic_exact, actor_critic: tabular option-critic, its gradient
        theorems computed exactly, and the primitive actor-critic baseline.
    option_critic_torch: neural option-critic (import it explicitly; it loads torch).
    grid, four_rooms, tabular_env, hallway: the four-rooms gridworld (in the project's map
        format, cells ``(x, y)``) and hallway options.
    sampling, schedules: categorical and epsilon-greedy draws, step sizes.
    automaton, product_states: automaton-derived options and the product-state adapter.
    hrm: HRM on the batched product MDP (import it explicitly; it loads torch for the
        project's episode record).
    gvf, horde: general value functions (option models and successor features among them)
        and Horde, many GVFs learned off-policy from one behaviour stream.
    formula_gvf: temporal formulas as GVF questions over the product with their DFA.
    termination_critic: terminations optimised for predictability (ACTC, exact tabular).
    discovery: bottleneck states (betweenness, graph partitioning) and subgoal options.
"""

from ldlf.rl.options.actor_critic import TabularActorCritic
from ldlf.rl.options.automaton import AutomatonOption, automaton_options, option_outcomes
from ldlf.rl.options.discovery import (
    betweenness_bottlenecks,
    bottleneck_options,
    partition_bottlenecks,
    state_graph,
)
from ldlf.rl.options.evaluation import (
    evaluate_call_and_return,
    evaluate_pair_chain,
    evaluate_with_models,
)
from ldlf.rl.options.execution import Execution, env_stepper, execute_option
from ldlf.rl.options.formula_gvf import FormulaHorde, FormulaQuestion, spec_questions
from ldlf.rl.options.four_rooms import FOUR_ROOMS_MAP, FourRoomsEnv
from ldlf.rl.options.grid import GridLayout, parse_grid
from ldlf.rl.options.gvf import GVF, gvf_values
from ldlf.rl.options.hallway import (
    TIE_BREAKS,
    hallway_options,
    shortest_path_policy,
    stumble_probabilities,
)
from ldlf.rl.options.horde import Horde
from ldlf.rl.options.interruption import evaluate_interruption
from ldlf.rl.options.intra_option import IntraOptionQLearning
from ldlf.rl.options.mdp import (
    TabularMDP,
    evaluate_policy,
    greedy_policy,
    q_from_values,
    sweeps_to_tolerance,
    value_iteration,
)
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
from ldlf.rl.options.option_critic import OptionCriticConfig, TabularOptionCritic
from ldlf.rl.options.option_critic_exact import (
    exact_option_critic,
    intra_option_policy_gradient,
    termination_gradient,
)
from ldlf.rl.options.product_states import GridHeadingStates, ProductStates, TabularProductEnv
from ldlf.rl.options.records import Episode, Step
from ldlf.rl.options.sampling import epsilon_greedy, sample_index
from ldlf.rl.options.smdp_q import SMDPQLearning
from ldlf.rl.options.subgoal import (
    SubgoalOptionLearner,
    exact_subgoal_values,
    subgoal_policy_values,
)
from ldlf.rl.options.tabular_env import TabularEnv
from ldlf.rl.options.termination_critic import ActorTerminationCritic

__all__ = [
    "ActorTerminationCritic",
    "FormulaHorde",
    "FormulaQuestion",
    "GVF",
    "Horde",
    "betweenness_bottlenecks",
    "bottleneck_options",
    "gvf_values",
    "partition_bottlenecks",
    "spec_questions",
    "state_graph",
    "AutomatonOption",
    "Episode",
    "GridHeadingStates",
    "ProductStates",
    "Step",
    "TabularActorCritic",
    "TabularProductEnv",
    "automaton_options",
    "epsilon_greedy",
    "option_outcomes",
    "sample_index",
    "Execution",
    "IntraOptionModelLearner",
    "IntraOptionQLearning",
    "OptionCriticConfig",
    "SMDPModelLearner",
    "SMDPQLearning",
    "SubgoalOptionLearner",
    "TabularOptionCritic",
    "evaluate_call_and_return",
    "evaluate_interruption",
    "evaluate_pair_chain",
    "evaluate_with_models",
    "exact_option_critic",
    "exact_subgoal_values",
    "intra_option_policy_gradient",
    "subgoal_policy_values",
    "termination_gradient",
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
    "TIE_BREAKS",
    "concatenate_option_models",
    "stumble_probabilities",
    "env_stepper",
    "evaluate_policy",
    "exact_option_model",
    "exact_option_models",
    "execute_option",
    "greedy_policy",
    "hallway_options",
    "option_values",
    "parse_grid",
    "primitive_option",
    "primitive_options",
    "q_from_values",
    "shortest_path_policy",
    "smdp_value_iteration",
    "sweeps_to_tolerance",
    "value_iteration",
]
