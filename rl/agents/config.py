"""The hyper-parameters of each trainer: one frozen config dataclass per learner.

These dataclasses are the single source of every learner's setting and its default; the
``ldlf train`` command line is generated from them and from the run's
:class:`~ldlf.rl.training.config.Args` (one flag per field, ``--`` plus the field name with
``_`` written ``-``, the help text and choices from the field's :func:`setting` metadata).
Nothing here imports torch, so building the parser is cheap.  The agents of
:mod:`ldlf.rl.agents` take these configs; :mod:`ldlf.rl.training.config` registers them as
``--algo`` values.

Example:
    >>> PPOConfig(clip_coef=0.1).learning_rate == PPOConfig().learning_rate
    True
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from ldlf.errors import ConfigError

__all__ = [
    "A2CConfig",
    "PPOConfig",
    "ActorCriticConfig",
    "DQNConfig",
    "SACConfig",
    "TabularConfig",
    "QConfig",
    "HRMConfig",
    "NETWORK_KINDS",
    "ENCODINGS",
    "OPTIMIZERS",
    "SHAPING_KINDS",
    "setting",
    "check_choices",
    "check_positive",
    "check_unit",
]

#: the network kinds of ``rl.agents.networks.make_network``
NETWORK_KINDS: tuple[str, ...] = ("separate", "shared", "flat")
#: the observation encodings of ``rl.agents.encoders.make_encoder`` ("auto": from the space)
ENCODINGS: tuple[str, ...] = ("auto", "scale", "onehot", "cnn")
_ENCODING_HELP = (
    "observation encoding: auto (from the space: one-hot for Discrete/MultiDiscrete and "
    "integer grids, a CNN for images, scaled vectors otherwise), scale, onehot or cnn"
)
_NORMALIZE_HELP = "running mean/variance normalisation of the scaled observation vectors"
#: ``Args.vector`` values: gymnasium's SyncVectorEnv of wrapped envs, or the batched
#: numpy SapientinoVectorEnv under rl.vector_wrapper.VectorTemporalGoalWrapper
VECTOR_KINDS: tuple[str, ...] = ("sync", "batched")
#: ``Args.shaping_kind`` values (see rl.agents.shaping)
SHAPING_KINDS: tuple[str, ...] = ("potential", "progress")
#: the optimisers of the actor-critic trainers
OPTIMIZERS: tuple[str, ...] = ("rmsprop", "adam")
#: ``Args.options`` values: primitive actions, or the options of the goal automaton's edges
OPTIONS: tuple[str, ...] = ("none", "automaton")
#: the trainers that learn off-policy from the batched product (no shaping, no sync vector)
OFF_POLICY: tuple[str, ...] = ("dqn", "sac", "q")


def setting(
    default: Any,
    help: str,
    *,
    choices: tuple[Any, ...] | None = None,
    metavar: str | None = None,
    bare: str | None = None,
) -> Any:
    """A dataclass field with the metadata the command line is generated from.

    Args:
        default: the default (immutable: tuples, not lists).
        help: the flag's help text (without the default: it is added).
        choices: the allowed values, if any (checked by the parser and by the config).
        metavar: the flag's value name in ``--help``.
        bare: for a ``str | None`` field, the value of the flag given without a value
            (``--resume`` alone); None: the flag needs its value.
    """
    return field(
        default=default,
        metadata={"help": help, "choices": choices, "metavar": metavar, "bare": bare},
    )


def check_choices(obj: object) -> None:
    """Raise :class:`~ldlf.ConfigError` when a field's value is not among its choices."""
    for f in dataclasses.fields(obj):  # type: ignore[arg-type]
        choices = f.metadata.get("choices")
        value = getattr(obj, f.name)
        if choices is not None and value is not None and value not in choices:
            raise ConfigError(
                f"expected {f.name} in {choices}, actually: {value!r}", fields=[f.name]
            )


def check_positive(obj: object, *names: str) -> None:
    """Raise :class:`~ldlf.ConfigError` unless each named field is >= 1."""
    for name in names:
        value = getattr(obj, name)
        if not value >= 1:
            raise ConfigError(f"expected {name} >= 1, actually: {value}", fields=[name])


def check_unit(obj: object, *names: str) -> None:
    """Raise :class:`~ldlf.ConfigError` unless each named field is in [0, 1]."""
    for name in names:
        value = getattr(obj, name)
        if not 0.0 <= value <= 1.0:
            raise ConfigError(f"expected {name} in [0, 1], actually: {value}", fields=[name])


@dataclass(frozen=True)
class ActorCriticConfig:
    """The settings A2C and PPO share (their defaults are set by each subclass).

    Attributes: see the ``help`` of each field (``ldlf train --help``).
    """

    n_steps: int = setting(8, "rollout length per sub-environment and update")
    gamma: float = setting(0.99, "discount factor")
    gae_lambda: float = setting(0.95, "lambda of GAE (1: n-step returns)")
    ent_coef: float = setting(0.01, "weight of the entropy bonus")
    vf_coef: float = setting(0.5, "weight of the value loss")
    max_grad_norm: float = setting(0.5, "clip the gradient norm to this (<= 0: no clipping)")
    learning_rate: float = setting(1e-2, "optimiser step size")
    optimizer: str = setting("rmsprop", "optimiser", choices=OPTIMIZERS)
    eps: float = setting(1e-5, "the optimiser's epsilon")
    normalize_advantage: bool = setting(False, "standardise the advantages of each batch")
    anneal_lr: bool = setting(False, "decay the learning rate linearly to 0 over the run")
    counterfactual: bool = setting(
        False,
        "CRM: replay every transition in every acting automaton state (actor-critic: every "
        "critic head also learns from those counterfactual transitions)",
    )
    encoding: str = setting("auto", _ENCODING_HELP, choices=ENCODINGS)
    normalize_obs: bool = setting(False, _NORMALIZE_HELP)

    def __post_init__(self) -> None:
        """Validate the values."""
        check_choices(self)
        check_positive(self, "n_steps")
        if not 0.0 <= self.gamma <= 1.0 or not 0.0 <= self.gae_lambda <= 1.0:
            raise ConfigError(
                f"expected gamma and gae_lambda in [0, 1], actually: "
                f"{self.gamma}, {self.gae_lambda}"
            )
        if not self.learning_rate > 0:
            raise ConfigError(f"expected learning_rate > 0, actually: {self.learning_rate}")


@dataclass(frozen=True)
class A2CConfig(ActorCriticConfig):
    """Synchronous advantage actor-critic (``rl.agents.A2C``): one gradient step per rollout.

    Defaults measured on the two-colour map (``examples/train``): 8-step rollouts, GAE 0.95,
    RMSprop at 1e-2.
    """


@dataclass(frozen=True)
class PPOConfig(ActorCriticConfig):
    """Proximal policy optimisation (``rl.agents.PPO``): clipped surrogate, several epochs.

    Attributes: the shared ones (:class:`ActorCriticConfig`) and the PPO ones below.
    """

    n_steps: int = setting(16, "rollout length per sub-environment and update")
    learning_rate: float = setting(1e-3, "optimiser step size")
    optimizer: str = setting("adam", "optimiser", choices=OPTIMIZERS)
    normalize_advantage: bool = setting(True, "standardise the advantages of each batch")
    clip_coef: float = setting(0.2, "PPO: clip the probability ratio to 1 +- this")
    update_epochs: int = setting(4, "PPO: passes over each rollout")
    num_minibatches: int = setting(4, "PPO: minibatches per pass")
    clip_vloss: bool = setting(True, "PPO: clip the value update like the policy's")
    target_kl: float | None = setting(
        None, "PPO: stop an update's epochs once the approximate KL exceeds this"
    )

    def __post_init__(self) -> None:
        """Validate the values."""
        super().__post_init__()
        check_positive(self, "update_epochs", "num_minibatches")
        if not self.clip_coef > 0:
            raise ConfigError(f"expected clip_coef > 0, actually: {self.clip_coef}")


@dataclass(frozen=True)
class DQNConfig:
    """Deep Q-learning over the product (``rl.agents.dqn.DQN``, ``--algo dqn``).

    The network kind and sizes are the run's (``Args.network``, ``Args.hidden``).  The
    defaults are tuned by measurement on the Sapientino maps (``examples/train/offpolicy_dqn.py``;
    why γ 0.9, the one-hot input of the grid maps and a fixed exploration span: ``rl.agents.dqn``).

    Attributes: see the ``help`` of each field (``ldlf train --help``).
    """

    learning_rate: float = setting(1e-3, "optimiser step size")
    gamma: float = setting(0.9, "discount factor")
    buffer_size: int = setting(100_000, "DQN: replay capacity (transitions)")
    batch_size: int = setting(
        64, "DQN: transitions per minibatch (times the acting automaton states with CRM)"
    )
    learning_starts: int = setting(1_000, "DQN: environment steps before the first update")
    train_freq: int = setting(
        8, "DQN: environment steps (over all sub-environments) per gradient step"
    )
    target_update: int = setting(2_000, "DQN: environment steps between target-network copies")
    epsilon_start: float = setting(1.0, "DQN: initial exploration rate (decays linearly)")
    epsilon_end: float = setting(0.05, "DQN: final exploration rate")
    exploration_steps: int = setting(
        20_000, "DQN: environment steps over which the exploration rate decays"
    )
    encoding: str = setting("auto", _ENCODING_HELP, choices=ENCODINGS)
    normalize_obs: bool = setting(False, _NORMALIZE_HELP)
    max_grad_norm: float = setting(10.0, "clip the gradient norm to this (<= 0: no clipping)")
    double: bool = setting(True, "DQN: double-DQN targets (the online network picks the action)")
    counterfactual: bool = setting(
        True,
        "CRM: replay every transition in every acting automaton state (actor-critic: every "
        "critic head also learns from those counterfactual transitions)",
    )
    exploration: str = setting(
        "epsilon",
        "DQN: epsilon-greedy only, or also a count bonus beta/sqrt(N) over (automaton state, "
        "position cell) added to the reward (rl.agents.exploration)",
        choices=("epsilon", "count"),
    )
    bonus_beta: float = setting(0.05, "DQN, exploration count: the bonus scale beta")
    bonus_cell: float = setting(
        1.0, "DQN, exploration count: the side of a position cell (observation units)"
    )

    def __post_init__(self) -> None:
        """Validate the values."""
        check_positive(self, "buffer_size", "batch_size", "train_freq", "target_update")
        if not self.bonus_beta >= 0 or not self.bonus_cell > 0:
            raise ConfigError(
                f"expected bonus_beta >= 0 and bonus_cell > 0, actually: "
                f"{self.bonus_beta}, {self.bonus_cell}"
            )
        check_unit(self, "gamma")
        check_choices(self)
        if not 0.0 <= self.epsilon_end <= self.epsilon_start <= 1.0:
            raise ConfigError(
                f"expected 0 <= epsilon_end <= epsilon_start <= 1, actually: "
                f"{self.epsilon_end}, {self.epsilon_start}"
            )
        if not self.learning_rate > 0:
            raise ConfigError(f"expected learning_rate > 0, actually: {self.learning_rate}")
        if self.learning_starts < 0 or self.exploration_steps < 0:
            raise ConfigError(
                f"expected learning_starts and exploration_steps >= 0, actually: "
                f"{self.learning_starts}, {self.exploration_steps}"
            )


@dataclass(frozen=True)
class SACConfig:
    """Soft actor-critic over the product for Box actions (``rl.agents.sac.SAC``, ``--algo sac``).

    Multi-head actor and twin critics (one head per automaton state, the run's ``network``
    and ``hidden``), automatic entropy tuning, counterfactual experience (CRM) on.  Defaults
    measured on the Box-action point task (``examples/continuous/sac_crm.py``): with
    ``gamma`` 0.99 the critics' values of moving towards and away from the next region
    differed by about 1 % and no greedy episode succeeded in 25k steps; with 0.9 greedy
    success appeared from 35k steps (the same effect as DQN's, ``rl.agents.dqn``).  A
    uniform warm-up of 5000 steps fills the buffer with region visits before the policy
    narrows.

    Attributes: see the ``help`` of each field (``ldlf train --help``).
    """

    learning_rate: float = setting(1e-3, "optimiser step size")
    gamma: float = setting(0.9, "discount factor")
    buffer_size: int = setting(100_000, "off-policy: replay capacity (transitions)")
    batch_size: int = setting(
        64, "off-policy: transitions per minibatch (times the acting automaton states with CRM)"
    )
    learning_starts: int = setting(
        5_000, "off-policy: environment steps before the first update (random actions until then)"
    )
    train_freq: int = setting(
        4, "off-policy: environment steps (over all sub-environments) per gradient step"
    )
    tau: float = setting(0.005, "SAC: soft target update rate (target += tau (online - target))")
    init_alpha: float = setting(0.2, "SAC: initial entropy temperature")
    autotune: bool = setting(True, "SAC: tune the temperature to the target entropy")
    target_entropy: float | None = setting(
        None, "SAC: the entropy the temperature aims at (default: -action dimensions)"
    )
    counterfactual: bool = setting(
        True,
        "CRM: replay every transition in every acting automaton state (actor-critic: every "
        "critic head also learns from those counterfactual transitions)",
    )

    def __post_init__(self) -> None:
        """Validate the values."""
        check_positive(self, "buffer_size", "batch_size", "train_freq")
        check_unit(self, "gamma", "tau")
        if not self.learning_rate > 0 or not self.init_alpha > 0:
            raise ConfigError(
                f"expected learning_rate and init_alpha > 0, actually: "
                f"{self.learning_rate}, {self.init_alpha}"
            )
        if self.learning_starts < 0:
            raise ConfigError(f"expected learning_starts >= 0, actually: {self.learning_starts}")


@dataclass(frozen=True)
class TabularConfig:
    """The settings the tabular learners share (their defaults are set by each subclass).

    Attributes: see the ``help`` of each field (``ldlf train --help``).
    """

    learning_rate: float = setting(0.5, "optimiser step size")
    gamma: float = setting(0.9, "discount factor")
    epsilon: float = setting(0.1, "tabular: probability of a uniformly random action")
    q_init: float = setting(2.0, "tabular: initial value of every table entry (optimism explores)")

    def __post_init__(self) -> None:
        """Validate the values."""
        if not 0.0 < self.learning_rate <= 1.0:
            raise ConfigError(f"expected learning_rate in (0, 1], actually: {self.learning_rate}")
        check_unit(self, "gamma", "epsilon")


@dataclass(frozen=True)
class QConfig(TabularConfig):
    """Tabular Q-learning over the product (``rl.agents.qlearning.TabularQ``, ``--algo q``).

    Defaults: the reward-machine papers' tabular runs (alpha 0.5, gamma 0.9, epsilon 0.1,
    optimistic initial values 2.0); counterfactual experience (CRM) on, measured faster on
    every map (``examples/train/offpolicy_sapientino.py``).

    Attributes: the shared ones (:class:`TabularConfig`) and ``counterfactual``.
    """

    counterfactual: bool = setting(
        True,
        "CRM: replay every transition in every acting automaton state (actor-critic: every "
        "critic head also learns from those counterfactual transitions)",
    )


@dataclass(frozen=True)
class HRMConfig(TabularConfig):
    """HRM: tabular Q-learning of the automaton's options (``--algo q --options automaton``).

    One option per edge of the goal automaton (``ldlf.rl.agents.automaton_options``), every option
    learned from every transition, and a policy over options per automaton state
    (``ldlf.rl.agents.hrm.HRM``).  Defaults measured on Sapientino
    (``examples/options/hrm_sapientino.py``): epsilon 0.05 and optimistic initial values 1.0
    (``q_init`` of the policy over options, ``option_q_init`` of the options' policies); with
    Q-learning's gamma 0.9, epsilon 0.1 and 2.0 two colours took 64-80k steps, not 17-18k.

    Attributes: the shared ones (:class:`TabularConfig`) and the HRM ones below.
    """

    gamma: float = setting(0.99, "discount factor")
    epsilon: float = setting(0.05, "tabular: probability of a uniformly random action")
    q_init: float = setting(1.0, "tabular: initial value of every table entry (optimism explores)")
    option_gamma: float = setting(0.95, "HRM: discount of the options' pseudo-rewards")
    option_q_init: float = setting(1.0, "HRM: initial action value of every option's policy")
    success_reward: float = setting(1.0, "HRM: an option's pseudo-reward for its target state")
    failure_reward: float = setting(
        0.0, "HRM: an option's pseudo-reward for leaving its source state elsewhere"
    )
    step_reward: float = setting(0.0, "HRM: an option's pseudo-reward on every other step")

    def __post_init__(self) -> None:
        """Validate the values."""
        super().__post_init__()
        check_unit(self, "option_gamma")
