"""Training settings: the run's :class:`Args` and one frozen config dataclass per trainer.

These dataclasses are the single source of every training setting and its default: the
``ldlf train`` command line is *generated* from them (cleanrl's ``Args`` idea), one flag
per field, ``--`` plus the field name with ``_`` written ``-`` (``num_envs`` is
``--num-envs``), the help text and choices from the field's :func:`setting` metadata, the
default from the field's default.  Nothing here imports torch, so building the parser is
cheap.

* :class:`Args` -- what every run has: the map and goal, the network kind, the budget, the
  vector environment, seed, outputs, shaping -- and ``agent``, the config of the trainer.
* one config per trainer, registered in :data:`ALGORITHMS` under its ``--algo`` name (and
  its ``--options`` value): :class:`A2CConfig` (``a2c``), :class:`PPOConfig` (``ppo``),
  :class:`DQNConfig` (``dqn``), :class:`SACConfig` (``sac``), :class:`QConfig` (``q``) and
  :class:`HRMConfig` (``q`` with ``--options automaton``: tabular Q-learning of the
  automaton's options).  Settings that
  several trainers share (``learning_rate``, ``gamma``, ``counterfactual``...) are one flag
  whose default depends on the trainer.

To add a trainer: write its config dataclass here with :func:`setting` fields and register an
:class:`Algorithm` whose ``build`` names (as ``"module:function"``) the function that makes
the agent (see ``rl.training.train.AgentFactory``); the agent configs live in
:mod:`ldlf.rl.agents.config`.

Example:
    >>> a = Args(agent=PPOConfig(clip_coef=0.1), steps=1000)
    >>> a.algo, a.agent.clip_coef, a.agent.learning_rate == PPOConfig().learning_rate
    ('ppo', 0.1, True)
    >>> Args().algo, Args(agent=A2CConfig()).algo   # the trainer: chosen from the spaces
    ('auto', 'a2c')
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ldlf.errors import ConfigError
from ldlf.rl.agents.config import (
    NETWORK_KINDS,
    OPTIMIZERS,
    SHAPING_KINDS,
    A2CConfig,
    ActorCriticConfig,
    DQNConfig,
    HRMConfig,
    PPOConfig,
    QConfig,
    SACConfig,
    TabularConfig,
    check_choices,
    check_positive,
    setting,
)

__all__ = [
    "Args",
    "shown_value",
    "SEED_MAX",
    "check_seed",
    "check_hidden",
    "A2CConfig",
    "PPOConfig",
    "ActorCriticConfig",
    "DQNConfig",
    "SACConfig",
    "TabularConfig",
    "QConfig",
    "HRMConfig",
    "OPTIONS",
    "Algorithm",
    "ALGORITHMS",
    "ConfigError",
    "NETWORK_KINDS",
    "VECTOR_KINDS",
    "OPTIMIZERS",
    "SHAPING_KINDS",
    "setting",
    "algorithm",
    "algorithm_of",
    "RESUMABLE_FIELDS",
    "AUTO",
    "parse_env_kwargs",
]

#: the ``--algo`` value (and :attr:`Args.algo`) that chooses the trainer from the spaces
AUTO = "auto"
#: ``Args.vector`` values: gymnasium's SyncVectorEnv of wrapped envs, or the batched
#: numpy SapientinoVectorEnv under rl.vector_wrapper.VectorTemporalGoalWrapper
VECTOR_KINDS: tuple[str, ...] = ("sync", "batched")
#: ``Args.options`` values: primitive actions, or the options of the goal automaton's edges
OPTIONS: tuple[str, ...] = ("none", "automaton")
#: the trainers that learn off-policy from the batched product (no shaping, no sync vector)
OFF_POLICY: tuple[str, ...] = ("dqn", "sac", "q")


@dataclass(frozen=True)
class Algorithm:
    """A trainer that ``ldlf train --algo NAME`` can run.

    Attributes:
        name: the ``--algo`` value.
        config: its config dataclass (frozen, :func:`setting` fields, all with defaults).
        build: ``"module:function"`` of the agent factory (imported when a run starts, so
            that the parser needs no torch); see ``rl.training.train.AgentFactory``.
        summary: one line for ``--help``.
        options: the ``--options`` value this trainer runs with (``"none"``: primitive
            actions).
    """

    name: str
    config: type
    build: str
    summary: str
    options: str = "none"

    @property
    def key(self) -> str:
        """Its key in :data:`ALGORITHMS`: the name, with ``+options`` if it has options."""
        return self.name if self.options == "none" else f"{self.name}+{self.options}"


#: the trainers by :attr:`Algorithm.key` (``--algo`` name, ``+options``), in ``--help`` order
ALGORITHMS: dict[str, Algorithm] = {
    a.key: a
    for a in (
        Algorithm("a2c", A2CConfig, "ldlf.rl.training.train:build_a2c", "synchronous A2C"),
        Algorithm("ppo", PPOConfig, "ldlf.rl.training.train:build_ppo", "PPO, clipped"),
        Algorithm("dqn", DQNConfig, "ldlf.rl.training.train:build_dqn", "DQN, multi-head Q"),
        Algorithm(
            "sac", SACConfig, "ldlf.rl.training.train:build_sac", "SAC for Box actions, multi-head"
        ),
        Algorithm("q", QConfig, "ldlf.rl.training.train:build_q", "tabular Q-learning"),
        Algorithm(
            "q",
            HRMConfig,
            "ldlf.rl.training.train:build_hrm",
            "with --options automaton: HRM, Q-learning of the automaton's options",
            options="automaton",
        ),
    )
}


def shown_value(value: Any) -> str:
    """A setting's value as it is written on the command line (a tuple: comma-separated).

    Example:
        >>> shown_value((64, 64)), shown_value(0.5)
        ('64,64', '0.5')
    """
    return ",".join(map(str, value)) if isinstance(value, tuple) else str(value)


def algorithm(name: str, options: str = "none") -> Algorithm:
    """The trainer of ``--algo name --options options``.

    Raises:
        ConfigError: no such trainer, or it has no such options.

    Example:
        >>> algorithm("q", "automaton").config.__name__
        'HRMConfig'
    """
    names = tuple(dict.fromkeys(a.name for a in ALGORITHMS.values()))
    if name not in names:
        raise ConfigError(f"expected algo in {names}, actually: {name!r}")
    key = name if options == "none" else f"{name}+{options}"
    if key not in ALGORITHMS:
        with_options = [a.name for a in ALGORITHMS.values() if a.options == options]
        raise ConfigError(
            f"expected --options {options} with --algo {' or '.join(with_options) or '(none)'}"
            f", actually: --algo {name} (it has no {options} options)"
        )
    return ALGORITHMS[key]


def algorithm_of(config: object) -> Algorithm:
    """The registered :class:`Algorithm` whose config class is ``type(config)``."""
    for a in ALGORITHMS.values():
        if type(config) is a.config:
            return a
    raise ConfigError(
        f"expected an agent config among {[a.config.__name__ for a in ALGORITHMS.values()]}, "
        f"actually: {type(config).__name__}"
    )


def parse_env_kwargs(text: str | None) -> dict[str, Any]:
    """``--env-kwargs``: a JSON object (None: no keyword arguments).

    Raises:
        ConfigError: not JSON, or JSON that is not an object.

    Example:
        >>> parse_env_kwargs('{"size": 5}')
        {'size': 5}
    """
    if text is None:
        return {}
    try:
        value = json.loads(text)
    except json.JSONDecodeError as e:
        raise ConfigError(
            f"expected --env-kwargs as a JSON object such as '{{\"speed\": 0.1}}', actually: "
            f"{text!r} ({e.msg} at column {e.colno})"
        ) from None
    if not isinstance(value, dict):
        raise ConfigError(
            f"expected --env-kwargs as a JSON object, actually: {type(value).__name__} {text!r}"
        )
    return value


#: seeds are in ``[0, SEED_MAX]``: what every generator of a run accepts (gymnasium's and
#: numpy's need ``>= 0``, torch's ``< 2**64``); 32 bits, as gymnasium's own seeds
SEED_MAX = 2**32 - 1
#: the widest hidden layer, and the most weights between two hidden layers (64 MB of float32)
HIDDEN_MAX = 65_536
HIDDEN_WEIGHTS_MAX = 2**24


def check_seed(seed: object, flag: str = "--seed") -> int:
    """``seed`` if it is an integer in ``[0, SEED_MAX]``.

    Raises:
        ConfigError: one sentence with the range.
    """
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= SEED_MAX:
        raise ConfigError(f"expected {flag} an integer in [0, {SEED_MAX}], actually: {seed!r}")
    return seed


def check_hidden(hidden: object) -> tuple[int, ...]:
    """``hidden`` as a tuple of layer sizes in ``[1, HIDDEN_MAX]``, none too large together.

    Raises:
        ConfigError: not integers, a size out of range, or two consecutive layers with more
            than :data:`HIDDEN_WEIGHTS_MAX` weights between them.
    """
    given = list(hidden) if isinstance(hidden, list | tuple) else [hidden]
    sizes = [h for h in given if isinstance(h, int) and not isinstance(h, bool)]
    if len(sizes) != len(given):
        raise ConfigError(f"expected hidden layer sizes as integers, actually: {hidden!r}")
    if any(not 1 <= h <= HIDDEN_MAX for h in sizes):
        raise ConfigError(f"expected hidden sizes in [1, {HIDDEN_MAX}], actually: {sizes}")
    for a, b in zip(sizes, sizes[1:], strict=False):
        if a * b > HIDDEN_WEIGHTS_MAX:
            raise ConfigError(
                f"expected at most {HIDDEN_WEIGHTS_MAX} weights between two hidden layers "
                f"(about 64 MB), actually: {a} x {b} = {a * b} in --hidden "
                f"{','.join(map(str, sizes))}"
            )
    return tuple(sizes)


#: the fields of :class:`Args` that a resumed run may set differently from the run it continues
RESUMABLE_FIELDS: tuple[str, ...] = (
    "steps",
    "out",
    "resume",
    "checkpoint_every",
    "window",
    "eval_every",
    "eval_episodes",
    "tensorboard",
)


@dataclass(frozen=True)
class Args:
    """Every setting of a training run (``ldlf train``'s flags are its fields).

    ``agent`` is the trainer's config; its class picks the trainer (:attr:`algo`).  The
    other fields are the run's: see the ``help`` of each field (``ldlf train --help``).
    """

    env: str | None = setting(
        None,
        "the environment: a registered gymnasium id (e.g. CartPole-v1, "
        "MiniGrid-DoorKey-5x5-v0), module:attribute or path/file.py:attribute naming a class "
        "or function that makes a gymnasium env (imported from the working directory or "
        "PYTHONPATH), or a named one: sapientino (the default; --map FILE), office (the "
        "reward-machine papers' office world, atoms a b c d mail coffee office decoration), "
        "four-rooms (atoms nw ne sw se hallway); with --labeler and --spec",
        metavar="ENTRY",
    )
    env_kwargs: str | None = setting(
        None, "keyword arguments of --env, as a JSON object", metavar="JSON"
    )
    env_wrapper: tuple[str, ...] | None = setting(
        None,
        "gymnasium wrappers applied to each environment, module:attribute, comma-separated, "
        "innermost first (e.g. minigrid.wrappers:ImgObsWrapper)",
        metavar="ENTRY",
    )
    labeler: str | None = setting(
        None,
        "the labeler, module:attribute or path/file.py:attribute: labeler(obs, info) -> set "
        "of atom names for one environment (ldlf runs it in every sub-environment), or "
        "labeler(obs, info, env) to read the environment too (env.unwrapped: the raw env), or "
        "a batch labeler (batch = True); an atoms attribute says which atoms it can return "
        "(default: the named environment's)",
        metavar="ENTRY",
    )
    map: str | None = setting(
        None,
        "SapientinoCase map file, the shortcut of --env sapientino (default: the built-in "
        "two-colour map, the same as examples/maps/two_colors.txt)",
        metavar="FILE",
    )
    colors: tuple[str, ...] | None = setting(
        None, "goal colour order, comma-separated (default: the map legend's order)"
    )
    spec: str | None = setting(
        None,
        "reward-spec file over the labeler's atoms (the map's colours with sapientino; "
        "replaces --colors)",
        metavar="FILE",
    )
    network: str = setting(
        "shared", "network: heads per automaton state or flat", choices=NETWORK_KINDS
    )
    hidden: tuple[int, ...] = setting((64, 64), "hidden layer sizes, comma-separated")
    steps: int = setting(1_500_000, "environment steps (all sub-environments together)")
    num_envs: int = setting(128, "parallel sub-environments")
    max_episode_steps: int = setting(400, "truncate episodes after this many steps")
    vector: str = setting(
        "batched",
        "sync: SyncVectorEnv of wrapped envs; batched: the numpy batch",
        choices=VECTOR_KINDS,
    )
    seed: int = setting(0, "seeds the weights, the environments and the action sampling")
    out: str | None = setting(
        None,
        "write episodes.csv, model.pt, args.json and learning_curve.png here",
        metavar="DIR",
    )
    window: int = setting(100, "episodes in the moving success rate")
    init_from: str | None = setting(
        None, "start from the weights of an earlier run's model.pt", metavar="MODEL"
    )
    shaping: float = setting(
        0.0, "scale of the automaton-distance shaping (0: off)", metavar="SCALE"
    )
    shaping_kind: str = setting(
        "potential",
        "potential: gamma*phi(q')-phi(q), optimal policies unchanged, a sink takes back the "
        "progress; progress: each stage paid once when entered, never taken back",
        choices=SHAPING_KINDS,
    )
    options: str = setting(
        "none",
        "automaton: learn one option per edge of the goal automaton and a policy over them "
        "(HRM; with --algo q)",
        choices=OPTIONS,
    )
    resume: str | None = setting(
        None,
        "continue the interrupted run in RUN from its last checkpoint, writing there unless "
        "--out is given (--resume alone: the --out folder); flags given must agree with the "
        "run's, --steps may extend it",
        metavar="RUN",
        bare="",
    )
    checkpoint_every: int = setting(
        50,
        "with --out: save the whole training state (checkpoint.pt, replaced atomically) every "
        "K updates and at the end, for --resume; 0: never",
        metavar="K",
    )
    eval_every: int | None = setting(
        None,
        "greedy evaluation every STEPS environment steps on evaluation environments of "
        "their own (eval.csv); default: every tenth of --steps with --out, else never; 0: never "
        "(with --out the end of training is still evaluated)",
        metavar="STEPS",
    )
    eval_episodes: int = setting(
        20,
        "greedy episodes per evaluation, seeded apart from the training environments "
        "(0: no evaluation at all)",
        metavar="N",
    )
    tensorboard: str | None = setting(
        None,
        "also log to TensorBoard: one sub-folder per run in DIR (Stable-Baselines3's "
        "convention; needs the tensorboard package, pip install 'ldlf[tb]')",
        metavar="DIR",
    )
    #: the trainer's config; None: chosen from the environment's spaces when the run starts
    #: (``--algo auto``, :func:`ldlf.rl.training.auto.choose_learner`)
    agent: Any = field(default=None, metadata={"agent": True})

    def __post_init__(self) -> None:
        """Validate what the library below would report less clearly."""
        check_choices(self)
        check_positive(self, "steps", "num_envs", "max_episode_steps", "window")
        for name in ("eval_every", "eval_episodes"):
            value = getattr(self, name)
            if value is not None and value < 0:
                raise ConfigError(f"expected {name} >= 0, actually: {value}")
        if self.checkpoint_every < 0:
            raise ConfigError(
                f"expected checkpoint_every >= 0, actually: {self.checkpoint_every}",
                fields=["checkpoint_every"],
            )
        if self.resume == "":  # --resume alone: the run in --out
            if self.out is None:
                raise ConfigError(
                    "expected resume RUN, or resume with out RUN", fields=["resume", "out"]
                )
            object.__setattr__(self, "resume", self.out)
        if self.resume is not None and self.out is None:
            object.__setattr__(self, "out", self.resume)
        if self.env_wrapper is not None:
            object.__setattr__(self, "env_wrapper", tuple(self.env_wrapper))
        if self.env_kwargs is not None:
            parse_env_kwargs(self.env_kwargs)  # bad JSON: one sentence before anything runs
        if self.agent is None:  # --algo auto: the trainer is chosen when the env is built
            if self.options != "none":
                raise ConfigError(
                    f"expected --algo q with --options {self.options}, actually: --algo auto"
                )
            self._check_hidden()
            return
        trainer = algorithm_of(self.agent)
        if trainer.options != self.options:
            raise ConfigError(
                f"expected the config of algo {trainer.name} options {self.options}, "
                f"actually: {type(self.agent).__name__} (it runs with options "
                f"{trainer.options})",
                fields=["algo", "options"],
            )
        if trainer.name in OFF_POLICY:
            if self.vector != "batched":
                raise ConfigError(
                    f"expected vector batched with algo {trainer.name} (it reads the "
                    f"letters of the batched wrapper), actually: vector {self.vector}",
                    fields=["vector", "algo"],
                )
            if self.shaping:
                raise ConfigError(
                    f"expected shaping 0 with algo {trainer.name} (shaping is for the "
                    f"actor-critic trainers), actually: shaping {self.shaping}",
                    fields=["shaping", "algo"],
                )
        self._check_hidden()

    def _check_hidden(self) -> None:
        if self.colors is not None:
            object.__setattr__(self, "colors", tuple(self.colors))
        check_seed(self.seed)
        object.__setattr__(self, "hidden", check_hidden(self.hidden))

    @property
    def algo(self) -> str:
        """The ``--algo`` name of :attr:`agent` (``"auto"`` while it is not chosen)."""
        return AUTO if self.agent is None else algorithm_of(self.agent).name

    @property
    def eval_period(self) -> int:
        """Environment steps between two greedy evaluations (0: none during training).

        ``eval_every`` if given, else a tenth of ``steps`` for a run with ``out``.
        """
        if self.eval_episodes == 0:
            return 0
        if self.eval_every is not None:
            return int(self.eval_every)
        return max(1, self.steps // 10) if self.out is not None else 0

    @property
    def learner(self) -> str:
        """A short name of the learner: ``"a2c shared"``, ``"q + crm"``, ``"q + hrm"``..."""
        if self.agent is None:
            return AUTO
        if self.options == "automaton":
            return "q + hrm"
        text = self.algo if self.algo == "q" else f"{self.algo} {self.network}"
        return text + (" + crm" if self.algo in OFF_POLICY and self.agent.counterfactual else "")

    def to_dict(self) -> dict[str, Any]:
        """Plain values (for ``args.json``): the run's fields, ``algo`` and ``agent``."""
        d = dataclasses.asdict(self)
        return {"algo": self.algo, **d}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Args:
        """The inverse of :meth:`to_dict` (extra keys, e.g. results, are ignored)."""
        # args.json files written before --algo auto existed lack "algo" and were A2C runs
        name = str(d.get("algo", "a2c"))
        run = {f.name for f in dataclasses.fields(cls)} - {"agent"}
        if name == AUTO:
            kw0: dict[str, Any] = {
                k: tuple(v) if isinstance(v, list) else v for k, v in d.items() if k in run
            }
            return cls(**kw0)
        algo = algorithm(name, str(d.get("options", "none")))
        names = {f.name for f in dataclasses.fields(algo.config)}
        agent = algo.config(**{k: v for k, v in dict(d.get("agent") or {}).items() if k in names})
        kw: dict[str, Any] = {
            k: tuple(v) if isinstance(v, list) else v for k, v in d.items() if k in run
        }
        return cls(**kw, agent=agent)
