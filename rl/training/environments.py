"""The environment of a run: ``--env``, ``--env-kwargs``, ``--env-wrapper``, ``--labeler``.

An environment ENTRY is one of

* a **named** environment of ldlf: ``sapientino`` (the default; ``--map FILE`` picks the map,
  the goal is the colour order or ``--spec``), ``office`` (the office world of the
  reward-machine papers, atoms :data:`~ldlf.rl.envs.OFFICE_ATOMS`) and ``four-rooms``
  (Sutton, Precup & Singh's four rooms, atoms ``nw ne sw se hallway``); each brings its
  labeler and its batched implementation;
* a **registered gymnasium id** (``CartPole-v1``, ``MiniGrid-DoorKey-5x5-v0``; an id whose
  package registers it on import, e.g. ``minigrid``, is found by importing the package named
  by the id's prefix);
* ``module:attribute``: a class or function returning a ``gymnasium.Env`` (called with the
  ``--env-kwargs``), importable from the working directory or ``PYTHONPATH``; the module may
  also be a file, ``path/to/file.py:attribute``.

A labeler ENTRY (``--labeler``) is ``module:attribute`` or ``path/to/file.py:attribute`` too:
a plain function ``labeler(obs, info) -> set of atom names`` written for *one* environment
(or ``labeler(obs, info, env)``, see :mod:`ldlf.rl.labelers` for what a labeler may read),
an object with ``batch = True`` whose ``__call__`` returns the batched boolean matrix of
:class:`~ldlf.rl.vector_wrapper.BatchLabeler`, or a zero-argument factory of either
(a class).  A labeler may declare ``atoms``: then spec atoms it can never produce are
reported before training, and its other atoms are accepted in its output.

Each sub-environment is made as gymnasium expects: a ``TimeLimit`` of
``--max-episode-steps``, the ``--env-wrapper`` wrappers, seeded by the learners' first
reset; the vector env is gymnasium's ``SyncVectorEnv`` in ``NEXT_STEP`` autoreset mode, the
single-env labeler runs inside each sub-environment
(:class:`~ldlf.rl.labeler_adapter.LetterInfo`) and the batched product
:class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper` reads its letters -- so every
trainer (a2c, ppo, dqn, q, HRM) runs on a user's environment.

Errors are one sentence each (:class:`~ldlf.errors.ConfigError`): an unknown id, a missing
module or attribute, bad ``--env-kwargs`` JSON, an entry that makes no environment, spec atoms
the labeler can never produce; a labeler that returns unknown atoms or not a set of names
fails on the first reset (:class:`~ldlf.rl.wrapper.LabelError`).

Example:
    >>> import pathlib, tempfile
    >>> from ldlf.rl.training.config import Args
    >>> spec = pathlib.Path(tempfile.mkdtemp()) / "coffee.ltlf"
    >>> _ = spec.write_text("F(coffee & F office) & G !decoration")
    >>> env = resolve_environment(Args(env="office", spec=str(spec)))
    >>> env.name, env.grid, env.start_letters, env.action_space
    ('office', True, (0,), Discrete(4))
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, SyncVectorEnv, VectorEnv

from ldlf.errors import ConfigError
from ldlf.rl.goals import Goals, resolve_goals
from ldlf.rl.labeler_adapter import InfoLetterLabeler, LetterInfo
from ldlf.rl.labelers import IndexLabeler
from ldlf.rl.training.config import parse_env_kwargs
from ldlf.rl.training.entries import (
    declared_atoms,
    env_maker,
    is_batch,
    load_entry,
    load_labeler,
    wrapped,
)
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper
from ldlf.rl.wrapper import TemporalGoalWrapper

__all__ = [
    "NAMED_ENVS",
    "RunEnvironment",
    "resolve_environment",
    "load_entry",
    "parse_env_kwargs",
    "GRID_CELLS",
]

#: the named environments of ``--env`` and what each is
NAMED_ENVS: dict[str, str] = {
    "sapientino": "SapientinoCase (the default): --map FILE, goal the colour order or --spec",
    "office": "the office world of the reward-machine papers (needs --spec)",
    "four-rooms": "the four rooms of Sutton et al. 1999, atoms nw ne sw se hallway (--spec)",
}
#: an observation space with at most this many cells (Discrete, MultiDiscrete or an integer
#: Box) is a small discrete grid: tabular learners can number it
GRID_CELLS = 100_000


def is_grid(space: spaces.Space[Any]) -> bool:
    """Whether ``space`` is a small discrete grid (at most :data:`GRID_CELLS` cells).

    ``Discrete``, ``MultiDiscrete``, and bounded ``Box`` spaces of an integer dtype are
    discrete; float boxes are not (their bounds say nothing of the values taken).

    Example:
        >>> is_grid(spaces.Discrete(104)), is_grid(spaces.Box(0.0, 1.0, (2,)))
        (True, False)
    """
    if isinstance(space, spaces.Discrete):
        return int(space.n) <= GRID_CELLS
    if isinstance(space, spaces.MultiDiscrete):
        return float(np.prod(np.asarray(space.nvec, dtype=np.float64))) <= GRID_CELLS
    if isinstance(space, spaces.Box) and np.issubdtype(space.dtype, np.integer):
        if not space.is_bounded():
            return False
        cells = np.prod(space.high.astype(np.float64) - space.low.astype(np.float64) + 1)
        return float(cells) <= GRID_CELLS
    return False


@dataclass(frozen=True)
class RunEnvironment:
    """The environment of a run, resolved from its :class:`~ldlf.rl.training.config.Args`.

    Attributes:
        name: the ``--env`` entry (a named environment's name).
        goals: the goals (a spec path or formula/reward pairs).
        make_base: ``make_base(render_mode=None)``: one base environment (time limit and
            ``--env-wrapper`` wrappers applied).
        labeler: the labeler (single-env, or batched if :attr:`batch_labeler`).
        labeler_name: how messages name it.
        labeler_atoms: the atoms the labeler declares it can return, or None.
        grid: the observation is a small discrete grid (tabular learners apply).
        start_letters: the letters an episode can start on (``(0,)``: unlabelled starts),
            None for any.
        batched: ``batched(num_envs)`` -> the native batched product, or None.
        batch_labeler: :attr:`labeler` is batched (a :class:`~ldlf.rl.vector_wrapper.
            BatchLabeler`): no single-env product can be made.
        observation_space: one base environment's observation space.
        action_space: one base environment's action space.
    """

    name: str
    goals: Goals
    make_base: Callable[..., gym.Env]
    labeler: Any
    labeler_name: str
    labeler_atoms: tuple[str, ...] | None
    grid: bool
    start_letters: tuple[int, ...] | None
    batched: Callable[[int], VectorTemporalGoalWrapper] | None
    batch_labeler: bool
    observation_space: spaces.Space[Any]
    action_space: spaces.Space[Any]

    def single(self, render_mode: str | None = None) -> Callable[[], gym.Env]:
        """``make() -> env``: one product environment (a :class:`TemporalGoalWrapper`)."""
        if self.batch_labeler:
            raise ConfigError(
                f"expected a single-env labeler (obs, info) -> set of atoms for one "
                f"environment, actually: the batch labeler {self.labeler_name}"
            )

        def make() -> gym.Env:
            return TemporalGoalWrapper(self.make_base(render_mode), self.goals, self.labeler)

        return make

    def _atoms(self) -> tuple[str, ...]:
        goal_atoms = sorted({a for g in resolve_goals(self.goals) for a in g.dfa.atoms})
        return tuple(goal_atoms) or ("_none",)

    def vector(self, num_envs: int, kind: str = "batched") -> VectorEnv:
        """The product vector env of ``num_envs`` sub-environments.

        ``kind``: ``batched`` (one batched product) or ``sync`` (a ``SyncVectorEnv`` of
        single-env products).
        """
        if kind == "sync":
            return SyncVectorEnv([self.single()] * num_envs)
        if self.batched is not None:
            return self.batched(num_envs)
        if self.batch_labeler:
            base = SyncVectorEnv(
                [self.make_base] * num_envs, autoreset_mode=AutoresetMode.NEXT_STEP
            )
            return VectorTemporalGoalWrapper(base, self.goals, self.labeler)
        atoms = self._atoms()
        allowed = set(atoms) | set(self.labeler_atoms or ())

        def make() -> gym.Env:
            return LetterInfo(self.make_base(), self.labeler, atoms, allowed, self.labeler_name)

        base = SyncVectorEnv([make] * num_envs, autoreset_mode=AutoresetMode.NEXT_STEP)
        return VectorTemporalGoalWrapper(base, self.goals, InfoLetterLabeler(atoms))


def _check_producible(goals: Goals, atoms: tuple[str, ...] | None, who: str) -> None:
    """Spec atoms that the labeler can never make true are an error (when it says its atoms)."""
    if atoms is None:
        return
    used = sorted({a for g in resolve_goals(goals) for a in g.dfa.atoms})
    never = [a for a in used if a not in atoms]
    if never:
        raise ConfigError(
            f"expected the spec's atoms among those {who} can return {sorted(atoms)}, "
            f"actually: {never} (nothing could ever make them true)"
        )


def _require_spec(args: Any, name: str) -> str:
    if args.spec is None:
        raise ConfigError(f"expected --spec FILE with --env {name}, actually: no --spec")
    return str(args.spec)


def _sapientino(args: Any) -> RunEnvironment:
    from ldlf.rl.envs import ENV_ID, SapientinoLabeler, SapientinoVectorEnv, order_formula
    from ldlf.rl.envs.sapientino import resolve_map

    grid = resolve_map(args.map)
    if args.spec is None:
        colors = tuple(args.colors) if args.colors else grid.colors
        for c in colors:
            if c not in grid.colors:
                raise ConfigError(
                    f"expected one of the map's colours {list(grid.colors)}, actually: {c!r}"
                )
        goals: Goals = [(order_formula(colors), 1.0)]
    else:
        goals = str(args.spec)
        colors = grid.colors
        used = sorted({a for g in resolve_goals(goals) for a in g.dfa.atoms})
        unknown = [a for a in used if a not in grid.colors]
        if unknown and args.labeler is None:
            raise ConfigError(
                f"expected the spec's atoms among the map's colours "
                f"{list(grid.colors)}, actually: {unknown}"
            )

    def make_base(render_mode: str | None = None) -> gym.Env:
        return gym.make(
            ENV_ID,
            map_file=args.map,
            colors=list(colors),
            max_episode_steps=args.max_episode_steps,
            disable_env_checker=True,
            render_mode=render_mode,
        )

    def batched(n: int) -> VectorTemporalGoalWrapper:
        base = SapientinoVectorEnv(
            n, args.map, list(colors), max_episode_steps=args.max_episode_steps
        )
        return VectorTemporalGoalWrapper(
            base, goals, IndexLabeler("beep_color_index", base.map_colors)
        )

    obs = SapientinoVectorEnv(1, args.map, list(colors)).single_observation_space
    return RunEnvironment(
        "sapientino", goals, make_base, SapientinoLabeler(), "the Sapientino labeler",
        tuple(grid.colors), True, (0,), batched, False, obs, gym.spaces.Discrete(5),
    )  # fmt: skip


def _office(args: Any) -> RunEnvironment:
    from ldlf.rl.envs import OFFICE_ATOMS, OFFICE_ENV_ID, OfficeLabeler, OfficeVectorEnv

    goals = _require_spec(args, "office")

    def make_base(render_mode: str | None = None) -> gym.Env:
        return gym.make(
            OFFICE_ENV_ID,
            max_episode_steps=args.max_episode_steps,
            disable_env_checker=True,
            render_mode=render_mode,
        )

    def batched(n: int) -> VectorTemporalGoalWrapper:
        base = OfficeVectorEnv(n, max_episode_steps=args.max_episode_steps)
        return VectorTemporalGoalWrapper(base, goals, IndexLabeler("object_index", OFFICE_ATOMS))

    probe = OfficeVectorEnv(1)
    return RunEnvironment(
        "office", goals, make_base, OfficeLabeler(), "the office labeler", OFFICE_ATOMS,
        True, (0,), batched, False, probe.single_observation_space, probe.single_action_space,
    )  # fmt: skip


def _four_rooms(args: Any) -> RunEnvironment:
    from ldlf.rl.envs.four_rooms import FOUR_ROOMS_ATOMS, FourRoomsEnv, four_rooms_labeler

    goals = _require_spec(args, "four-rooms")

    def make_base(render_mode: str | None = None) -> gym.Env:
        return gym.wrappers.TimeLimit(FourRoomsEnv(max_episode_steps=None), args.max_episode_steps)

    probe = FourRoomsEnv()
    return RunEnvironment(
        "four-rooms", goals, make_base, four_rooms_labeler, "the four-rooms labeler",
        FOUR_ROOMS_ATOMS, True, None, None, False, probe.observation_space, probe.action_space,
    )  # fmt: skip


_NAMED: dict[str, Callable[[Any], RunEnvironment]] = {
    "sapientino": _sapientino,
    "office": _office,
    "four-rooms": _four_rooms,
}


def resolve_environment(args: Any) -> RunEnvironment:
    """The :class:`RunEnvironment` of ``args`` (see the module docstring).

    Raises:
        ConfigError: see the module docstring.
    """
    name = "sapientino" if args.env is None else str(args.env)
    if name != "sapientino" and (args.map is not None or args.colors is not None):
        flag = "--map" if args.map is not None else "--colors"
        raise ConfigError(f"expected {flag} with --env sapientino only, actually: --env {name}")
    kwargs = parse_env_kwargs(args.env_kwargs)
    wrappers = tuple(args.env_wrapper or ())
    named = _NAMED.get(name)
    if named is not None and not kwargs and not wrappers and args.labeler is None:
        env = named(args)
        _check_producible(env.goals, env.labeler_atoms, env.labeler_name)
        return env
    if named is not None:
        if kwargs:
            raise ConfigError(
                f"expected --env-kwargs with a gymnasium id or module:attribute, actually: "
                f"--env {name} (a named environment)"
            )
        env = named(args)
        make = wrapped(env.make_base, wrappers)
        grid, start = env.grid and not wrappers, env.start_letters
        goals: Goals = env.goals
        labeler, who, atoms = env.labeler, env.labeler_name, env.labeler_atoms
    else:
        make = wrapped(env_maker(name, kwargs, args.max_episode_steps), wrappers)
        grid, start = False, None
        goals = _require_spec(args, name)
        labeler, who, atoms = None, name, None
    if args.labeler is not None:
        labeler, who = load_labeler(args.labeler)
        atoms = declared_atoms(labeler)
        who = f"--labeler {who}"
    elif labeler is None:  # a gymnasium id or module:attribute has no labeler of its own
        raise ConfigError(f"expected --labeler ENTRY with --env {name}, actually: no --labeler")
    resolve_goals(goals)  # a bad spec file fails here, before any environment is made
    _check_producible(goals, atoms, who)
    probe = make()
    try:
        obs_space, act_space = probe.observation_space, probe.action_space
    finally:
        probe.close()
    return RunEnvironment(
        name, goals, make, labeler, who, atoms, grid or is_grid(obs_space), start, None,
        is_batch(labeler), obs_space, act_space,
    )  # fmt: skip
