"""SapientinoCase: a unicycle robot that must beep on coloured cells in a given order.

The environment of the seed paper "Policy Network for Non-Markovian Reinforcement
Learning" (Sec. 3.1).  The raw environment is Markovian and reward-free (reward 0, never
terminates; truncated after ``max_episode_steps``, 400 by default as registered); the
temporal goal is the formula :func:`order_formula` over the atoms emitted by
:class:`SapientinoLabeler`, added by the product-MDP wrapper.

Coordinates: ``x`` is the column, ``y`` the row, ``(0, 0)`` the centre of the top-left cell,
and the robot stands on cell ``(floor(x + 0.5), floor(y + 0.5))``: cells are centred on
integer coordinates, so a grid robot's observation is exactly its cell.  The motion models
are described in :mod:`ldlf.rl.envs.dynamics`.

``info`` after reset and every step holds ``"beep_color"``: the colour name of the cell the
robot beeped on in this step, or ``None`` (no beep, or a beep on an empty cell).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ldlf.errors import ConfigError
from ldlf.printer import atom_text
from ldlf.rl.actions import discrete_action
from ldlf.rl.envs.drawing import frame_cell_pixels, map_image, render_ansi, render_rgb
from ldlf.rl.envs.dynamics import (
    ContinuousAction,
    ContinuousDynamics,
    DiscreteAction,
    DiscreteDynamics,
    Dynamics,
    make_dynamics,
)
from ldlf.rl.envs.maps import DEFAULT_MAP_TEXT, EMPTY, WALL, SapientinoMap, load_map, parse_map
from ldlf.rl.spaces import GridBox

__all__ = [
    "SapientinoCase",
    "SapientinoLabeler",
    "MotionTable",
    "order_formula",
    "resolve_map",
    "registered_sapientino",
    "MAX_EPISODE_STEPS",
]

#: the seed paper's episode length; the constructor's default and the registered limit
MAX_EPISODE_STEPS = 400

# the actions as plain ints: an enum member costs a lookup per comparison in step()
_D_LEFT, _D_RIGHT, _D_FORWARD, _D_NOOP, _D_BEEP = (int(a) for a in DiscreteAction)
_C_LEFT, _C_FORWARD, _C_RIGHT, _C_BACKWARD, _C_BEEP, _C_NOOP = (int(a) for a in ContinuousAction)


def order_formula(colors: Sequence[str]) -> str:
    """The LDLf goal "beep on ``colors`` in this order, no wrong or repeated colour".

    With ``none = !c1 & ... & !cn`` and ``only(ci) = ci & !cj (j ≠ i)`` the formula is
    ``<(none)* ; only(c1) ; (none)* ; ... ; only(cn) ; (none)*>end``: the whole trace is
    ``none* c1 none* ... cn none*``.  Its minimal DFA has exactly ``n + 2`` states: one per
    prefix ``c1..ci`` of the order (``i = 0..n``, the last accepting) and a rejecting sink
    entered by any other colour (wrong, repeated, beyond the end, or several at once).  The
    prefix states are pairwise distinguishable (only ``c(i+1)..cn`` leads from prefix
    ``i`` to acceptance), hence none can be merged.

    Args:
        colors: the colour atoms, in visiting order (distinct, at least one).

    Returns:
        The formula text in the project's syntax.

    Raises:
        ValueError: empty, repeated, or not an atom name.

    Example:
        >>> order_formula(["red", "green"])
        '<(!red & !green)* ; (red & !green) ; (!red & !green)* ; (green & !red) ; \
(!red & !green)*>end'
    """
    cols = list(colors)
    if not cols:
        raise ConfigError("expected at least one colour, actually: none")
    for c in cols:
        # a plain atom name: written bare (an identifier that is not a keyword)
        if not isinstance(c, str) or not c or atom_text(c) != c:
            raise ConfigError(
                f"expected colour atoms [a-z_][a-z0-9_]* (not keywords), actually: {c!r}"
            )
    if len(set(cols)) != len(cols):
        raise ConfigError(f"expected distinct colours, actually: {cols}")
    none = " & ".join(f"!{c}" for c in cols)
    idle = f"({none})*"
    steps = [idle]
    for c in cols:
        only = " & ".join([c] + [f"!{o}" for o in cols if o != c])
        steps += [f"({only})" if len(cols) > 1 else only, idle]
    return f"<{' ; '.join(steps)}>end"


class SapientinoLabeler:
    """Labels for the goal: ``{colour}`` when the robot beeps on a cell of that colour.

    Reads ``info["beep_color"]`` (see the module docstring); returns the empty set
    otherwise, including on reset.

    Args:
        colors: if given, only these colour atoms are emitted (beeps on other colours are
            labelled like beeps on empty cells).

    Example:
        >>> SapientinoLabeler()(None, {"beep_color": "red"})
        {'red'}
    """

    def __init__(self, colors: Iterable[str] | None = None) -> None:
        """Create the labeler."""
        self.colors: frozenset[str] | None = None if colors is None else frozenset(colors)

    def __call__(self, obs: Any, info: Mapping[str, Any]) -> set[str]:
        """The set of atoms true after the step that produced ``obs`` and ``info``."""
        color = info.get("beep_color")
        if color is None or (self.colors is not None and color not in self.colors):
            return set()
        return {color}


def resolve_map(grid_map: str | Path | SapientinoMap | None) -> SapientinoMap:
    """A map from a path, a parsed map, or None (the built-in two-colour map)."""
    if grid_map is None:
        return parse_map(DEFAULT_MAP_TEXT, filename="<default two-colour map>")
    if isinstance(grid_map, SapientinoMap):
        if grid_map.start is None:
            raise ConfigError(
                "expected a map with a start cell (S, >, v, < or ^), actually: none "
                f"in {grid_map.filename or 'the given map'}"
            )
        return grid_map
    return load_map(grid_map)


def _goal_colors(grid_map: SapientinoMap, colors: Sequence[str] | None) -> tuple[str, ...]:
    if colors is None:
        return grid_map.colors
    cols = tuple(colors)
    for c in cols:
        grid_map.color_of(c)
    if not cols or len(set(cols)) != len(cols):
        raise ConfigError(f"expected distinct colours, at least one, actually: {list(cols)}")
    return cols


@dataclass(frozen=True)
class MotionTable:
    """The arithmetic of a robot on a map, precomputed once; read by both environments.

    :class:`SapientinoCase` and the batched :class:`~ldlf.rl.envs.SapientinoVectorEnv`
    step from the same table, which is what keeps their trajectories bit-identical.

    Attributes:
        num_headings: the number of headings ``360 / turn_deg``.
        cos: ``cos θ_k`` of every heading index ``k`` (in the model's frame).
        sin: ``sin θ_k`` (in the model's frame: y down for the discrete model, up for the
            continuous one).
        move_x: image-frame x displacement at heading ``k``: of a forward step (discrete)
            or per unit of speed (continuous).
        move_y: the same for y (image frame, y down).
        speeds: the reachable speeds, ascending (``(0.0,)`` for the discrete model).
        rest_speed: the index of speed 0 in ``speeds``.
        start_cell: the map's start cell ``(column, row)``.
        start_heading: the heading index of the map's start.
        empty_cells: ``(column, row)`` of every empty cell (for random starts).

    Example:
        >>> t = MotionTable.of(resolve_map(None), make_dynamics("discrete"))
        >>> t.num_headings, t.move_x[0], t.move_y[1], t.speeds
        (4, 1.0, 1.0, (0.0,))
    """

    num_headings: int
    cos: tuple[float, ...]
    sin: tuple[float, ...]
    move_x: tuple[float, ...]
    move_y: tuple[float, ...]
    speeds: tuple[float, ...]
    rest_speed: int
    start_cell: tuple[int, int]
    start_heading: int
    empty_cells: tuple[tuple[int, int], ...]

    @classmethod
    def of(cls, m: SapientinoMap, d: Dynamics) -> MotionTable:
        """The table of dynamics ``d`` on map ``m``."""
        cos, sin = d.tables()
        if isinstance(d, ContinuousDynamics):
            speeds, rest = d.speed_levels()
            move_x, move_y = cos, tuple(-s for s in sin)
        else:
            speeds, rest = (0.0,), 0
            move_x = tuple(d.step * c for c in cos)
            move_y = tuple(d.step * s for s in sin)
        if m.start is None:
            raise ConfigError("expected a map with a start cell, actually: none")
        empty = tuple(
            (c, r) for r in range(m.height) for c in range(m.width) if m.cells[r, c] == EMPTY
        )
        return cls(
            d.num_headings,
            cos,
            sin,
            move_x,
            move_y,
            speeds,
            rest,
            m.start,
            d.heading_index(*m.heading),
            empty,
        )


class SapientinoCase(gym.Env[np.ndarray, np.int64]):
    """The SapientinoCase grid world (raw, reward-free; see the module docstring).

    Args:
        map_file: a map file path, a parsed :class:`~ldlf.rl.envs.maps.SapientinoMap`, or None
            for the built-in two-colour map.
        colors: the goal's colour order; default the map legend order.
        dynamics: ``"discrete"`` (the paper's 5-action model, 4-dim observation),
            ``"continuous"`` (gym-sapientino's 6-action model, 7-dim observation) or a
            :class:`~ldlf.rl.envs.dynamics.DiscreteDynamics` / ``ContinuousDynamics`` with
            custom parameters.
        render_mode: None, ``"rgb_array"`` or ``"ansi"``.
        cell_pixels: cell side in pixels for ``"rgb_array"``; scaled down so that a frame
            is at most 4096 pixels on its longer side (big maps get smaller cells).
        max_episode_steps: episodes are truncated after this many steps (None: never), so
            a directly built environment is bounded like the registered id.

    ``reset`` options: ``{"random_start": True}`` starts on a uniformly random empty cell
    with a random axis heading (drawn from the seeded ``np_random``); by default the robot
    starts on the map's start cell and heading.
    """

    metadata = {"render_modes": ["rgb_array", "ansi"], "render_fps": 8}

    def __init__(
        self,
        map_file: str | Path | SapientinoMap | None = None,
        colors: Sequence[str] | None = None,
        *,
        dynamics: str | Dynamics = "discrete",
        render_mode: str | None = None,
        cell_pixels: int = 24,
        max_episode_steps: int | None = MAX_EPISODE_STEPS,
    ) -> None:
        """Build the environment (see the class docstring)."""
        limit: object = max_episode_steps  # checked as given, whatever its type
        if limit is not None and (
            isinstance(limit, bool) or not isinstance(limit, numbers.Integral) or int(limit) < 1
        ):
            raise ConfigError(
                f"expected max_episode_steps >= 1 or None, actually: {max_episode_steps!r}"
            )
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self._elapsed = 0
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(
                f"expected render_mode in {self.metadata['render_modes']} or "
                f"None, actually: {render_mode!r}"
            )
        self.map = resolve_map(map_file)
        self.colors: tuple[str, ...] = _goal_colors(self.map, colors)
        self.dynamics: Dynamics = make_dynamics(dynamics)
        self.render_mode = render_mode
        self.cell_pixels = int(cell_pixels)
        self._continuous = isinstance(self.dynamics, ContinuousDynamics)
        m, d = self.map, self.dynamics
        self._w, self._h = m.width, m.height
        self._blocked = [bool(v == WALL) for v in m.cells.ravel()]
        self._color_name: list[str | None] = [
            None if v in (EMPTY, WALL) else m.colors[int(v)] for v in m.cells.ravel()
        ]
        #: the precomputed motion (public: the batched environment steps from it too)
        self.motion = t = MotionTable.of(m, d)
        self._start = t.start_cell
        # the step reads these as plain attributes (one lookup, not two)
        self._n, self._cos, self._sin, self._k0 = t.num_headings, t.cos, t.sin, t.start_heading
        self._mx, self._my, self._levels, self._v0 = t.move_x, t.move_y, t.speeds, t.rest_speed
        if self._continuous:
            vmax = max(abs(v) for v in self._levels)
            low = [-0.5, -0.5, -1.0, -1.0, -vmax, -vmax, 0.0]
            high = [self._w - 0.5, self._h - 0.5, 1.0, 1.0, vmax, vmax, 1.0]
        else:
            low = [-0.5, -0.5, -1.0, -1.0]
            high = [self._w - 0.5, self._h - 0.5, 1.0, 1.0]
        # four headings and whole-cell steps keep every coordinate an integer: a grid
        # (one-hot encoded by the networks); other dynamics are continuous
        integer = (
            isinstance(d, DiscreteDynamics) and t.num_headings == 4 and float(d.step).is_integer()
        )
        box = GridBox if integer else spaces.Box
        self.observation_space = box(
            np.array(low, dtype=np.float32), np.array(high, dtype=np.float32), dtype=np.float32
        )
        self.action_space = spaces.Discrete(d.num_actions)
        self._empty_cells = t.empty_cells
        self._background: np.ndarray | None = None
        self._set_state(*self._start, self._k0)

    @property
    def goal_formula(self) -> str:
        """:func:`order_formula` of :attr:`colors`."""
        return order_formula(self.colors)

    @property
    def position(self) -> tuple[float, float]:
        """The robot position ``(x, y)`` in cell units."""
        return self._x, self._y

    @property
    def cell(self) -> tuple[int, int]:
        """The robot's cell ``(column, row)``."""
        return self._c, self._r

    @property
    def heading_index(self) -> int:
        """Index ``k`` of the heading, ``θ = k · turn_deg``."""
        return self._k

    @property
    def speed(self) -> float:
        """Current speed in cells per step (always 0 for the discrete model)."""
        return self._levels[self._vi]

    def _set_state(self, x: float, y: float, k: int) -> None:
        self._x, self._y, self._k, self._vi = float(x), float(y), int(k), self._v0
        self._c, self._r = math.floor(x + 0.5), math.floor(y + 0.5)
        self._beep = False

    def _obs(self) -> np.ndarray:
        k = self._k
        if self._continuous:
            v = self._levels[self._vi]
            c, s = self._cos[k], self._sin[k]
            return np.array(
                (self._x, self._y, c, s, v * c, v * s, 1.0 if self._beep else 0.0), dtype=np.float32
            )
        return np.array((self._x, self._y, self._cos[k], self._sin[k]), dtype=np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Put the robot on its start cell (or a random one, see the class docstring)."""
        super().reset(seed=seed)
        if options and options.get("random_start"):
            c, r = self._empty_cells[int(self.np_random.integers(len(self._empty_cells)))]
            k = int(self.np_random.integers(4)) * (self._n // 4)
            self._set_state(c, r, k)
        else:
            self._set_state(*self._start, self._k0)
        self._elapsed = 0
        return self._obs(), {"beep_color": None}

    def _try_move(self, dx: float, dy: float) -> bool:
        nx, ny = self._x + dx, self._y + dy
        c, r = math.floor(nx + 0.5), math.floor(ny + 0.5)
        if 0 <= c < self._w and 0 <= r < self._h and not self._blocked[r * self._w + c]:
            self._x, self._y, self._c, self._r = nx, ny, c, r
            return True
        return False

    def step(self, action: np.int64 | int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply ``action``; reward 0, never terminated, truncated at ``max_episode_steps``."""
        a = discrete_action(action, self.dynamics.num_actions)
        beep = False
        if self._continuous:
            if a == _C_LEFT:
                self._k = (self._k + 1) % self._n
            elif a == _C_RIGHT:
                self._k = (self._k - 1) % self._n
            elif a == _C_FORWARD:
                self._vi = min(self._vi + 1, len(self._levels) - 1)
            elif a == _C_BACKWARD:
                self._vi = max(self._vi - 1, 0)
            elif a == _C_BEEP:
                beep = True
            elif a != _C_NOOP:
                raise ValueError(f"expected an action in 0..5, actually: {action!r}")
            v = self._levels[self._vi]
            if v != 0.0 and not self._try_move(v * self._mx[self._k], v * self._my[self._k]):
                self._vi = self._v0
        elif a == _D_FORWARD:
            self._try_move(self._mx[self._k], self._my[self._k])
        elif a == _D_LEFT:
            self._k = (self._k + 1) % self._n
        elif a == _D_RIGHT:
            self._k = (self._k - 1) % self._n
        elif a == _D_BEEP:
            beep = True
        elif a != _D_NOOP:
            raise ValueError(f"expected an action in 0..4, actually: {action!r}")
        self._beep = beep
        color = self._color_name[self._r * self._w + self._c] if beep else None
        self._elapsed += 1
        limit = self.max_episode_steps
        truncated = limit is not None and self._elapsed >= limit
        return self._obs(), 0.0, False, truncated, {"beep_color": color}

    def render(self) -> np.ndarray | str | None:
        """An RGB ``uint8`` image, a text picture, or None, according to ``render_mode``."""
        if self.render_mode is None:
            return None
        hx, hy = self._cos[self._k], self.dynamics.y_sign * self._sin[self._k]
        if self.render_mode == "ansi":
            return render_ansi(self.map, self._x, self._y, hx, hy)
        p = frame_cell_pixels(self.map, self.cell_pixels)
        if self._background is None:
            self._background = map_image(self.map, p)
        return render_rgb(self.map, self._x, self._y, hx, hy, p, background=self._background)


def registered_sapientino(**kwargs: Any) -> SapientinoCase:
    """The entry point of ``ldlf/SapientinoCase-v0``: gymnasium's ``TimeLimit`` owns the limit.

    ``gymnasium.make`` wraps the environment in a ``TimeLimit`` of the registered 400 steps
    or of its own ``max_episode_steps`` argument; the environment's own limit is therefore
    off unless ``max_episode_steps`` is given here explicitly, so that
    ``gymnasium.make(ENV_ID, max_episode_steps=1000)`` really runs 1000 steps.
    """
    kwargs.setdefault("max_episode_steps", None)
    return SapientinoCase(**kwargs)
