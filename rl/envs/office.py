"""The office world of the reward-machine papers: coffee, mail, the office and decorations.

A 12 x 9 grid of nine 3 x 3 rooms (Toro Icarte et al., ICML 2018 and JAIR 2022, Fig. 1):
the agent moves up, right, down or left; walls between rooms block moves except through the
doors.  Cells carry the papers' propositions, here named as atoms: the four corner rooms
``a``, ``b``, ``c``, ``d``, ``mail``, ``coffee`` (two machines), the ``office``, and six
``decoration`` cells (the papers' plants, which every task forbids stepping on).  The map,
the start cell and the moves are the papers' (read from their public code); this module is
our own implementation.

Coordinates: ``x`` the column 0..11 from the left, ``y`` the row 0..8 from the *bottom*
(the papers' convention: ``up`` increases ``y``); the agent starts at ``(2, 1)``.

The raw environment is reward-free and never ends (no step limit); the tasks are LTLf goals
over the atoms (``examples/office/*.ltlf``) added by the product-MDP wrapper with
:class:`OfficeLabeler`.  The registered id ``ldlf/OfficeWorld-v0`` adds the papers'
1000-step limit.  ``info["object"]`` is the atom of the cell entered (or occupied after
reset), None on plain cells; :class:`OfficeVectorEnv` reports ``info["object_index"]``, an
index into :data:`OFFICE_ATOMS` or -1, for :class:`~ldlf.rl.labelers.IndexLabeler`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ldlf.errors import ConfigError
from ldlf.rl.actions import discrete_action, discrete_actions
from ldlf.rl.spaces import GridBox

__all__ = [
    "OfficeWorld",
    "OfficeVectorEnv",
    "OfficeLabeler",
    "OFFICE_ATOMS",
    "OFFICE_OBJECTS",
    "OFFICE_START",
    "office_moves",
]

WIDTH, HEIGHT = 12, 9
#: the agent's start cell ``(x, y)``
OFFICE_START = (2, 1)
#: the atoms a cell can make true, in index order (``info["object_index"]``)
OFFICE_ATOMS = ("a", "b", "c", "d", "mail", "coffee", "office", "decoration")
#: the labelled cells ``(x, y) -> atom`` (the papers' map)
OFFICE_OBJECTS: dict[tuple[int, int], str] = {
    (1, 1): "a",
    (1, 7): "b",
    (10, 7): "c",
    (10, 1): "d",
    (7, 4): "mail",
    (8, 2): "coffee",
    (3, 6): "coffee",
    (4, 4): "office",
    (4, 1): "decoration",
    (7, 1): "decoration",
    (4, 7): "decoration",
    (7, 7): "decoration",
    (1, 4): "decoration",
    (10, 4): "decoration",
}
#: action -> (dx, dy): up, right, down, left
_MOVES = ((0, 1), (1, 0), (0, -1), (-1, 0))


def _open_edges() -> set[tuple[int, int, int, int]]:
    """Moves between neighbouring cells that no wall blocks, as ``(x, y, x2, y2)``."""
    edges = set()
    for x in range(WIDTH):
        for y in range(HEIGHT):
            for dx, dy in _MOVES:
                x2, y2 = x + dx, y + dy
                if 0 <= x2 < WIDTH and 0 <= y2 < HEIGHT and (x // 3, y // 3) == (x2 // 3, y2 // 3):
                    edges.add((x, y, x2, y2))  # inside a room
    doors = [((x, y), (x + 1, y)) for y in (1, 7) for x in (2, 5, 8)]  # east-west doors
    doors += [((x, 5), (x, 6)) for x in (1, 4, 7, 10)]  # north-south, upper row of rooms
    doors += [((x, 2), (x, 3)) for x in (1, 10)]  # north-south, lower row of rooms
    for (x, y), (x2, y2) in doors:
        edges.add((x, y, x2, y2))
        edges.add((x2, y2, x, y))
    return edges


def office_moves() -> np.ndarray:
    """The move table ``[cells, 4]``: the cell ``y * 12 + x`` reached by each action.

    Example:
        >>> t = office_moves()
        >>> int(t[1 * 12 + 2, 1]) == 1 * 12 + 3   # right from (2, 1) through the door
        True
        >>> int(t[1 * 12 + 2, 0]) == 2 * 12 + 2   # up, inside the room
        True
        >>> int(t[2 * 12 + 2, 0]) == 2 * 12 + 2   # up from (2, 2): the wall
        True
    """
    edges = _open_edges()
    table = np.zeros((WIDTH * HEIGHT, len(_MOVES)), dtype=np.int64)
    for x in range(WIDTH):
        for y in range(HEIGHT):
            for a, (dx, dy) in enumerate(_MOVES):
                ok = (x, y, x + dx, y + dy) in edges
                table[y * WIDTH + x, a] = (y + dy) * WIDTH + x + dx if ok else y * WIDTH + x
    table.flags.writeable = False
    return table


_TABLE = office_moves()
_OBJECT_INDEX = np.full(WIDTH * HEIGHT, -1, dtype=np.int16)
for (_x, _y), _atom in OFFICE_OBJECTS.items():
    _OBJECT_INDEX[_y * WIDTH + _x] = OFFICE_ATOMS.index(_atom)
_OBJECT_INDEX.flags.writeable = False
_START = OFFICE_START[1] * WIDTH + OFFICE_START[0]
_OBS_SPACE = GridBox(  # integer cells
    np.zeros(2, dtype=np.float32), np.array([WIDTH - 1, HEIGHT - 1], dtype=np.float32)
)


def _ansi(cell: int) -> str:
    rows = []
    for y in range(HEIGHT - 1, -1, -1):
        line = ""
        for x in range(WIDTH):
            if y * WIDTH + x == cell:
                ch = "@"
            else:
                atom = OFFICE_OBJECTS.get((x, y))
                ch = "." if atom is None else ("*" if atom == "decoration" else atom[0].upper())
            line += ch + ("|" if x % 3 == 2 and x < WIDTH - 1 else "")
        rows.append(line)
        if y % 3 == 0 and y:
            rows.append("-" * len(line))
    return "\n".join(rows) + "\n"


class OfficeWorld(gym.Env[np.ndarray, np.int64]):
    """The office world (raw, reward-free; see the module docstring).

    Observation ``(x, y)`` as float32; actions 0 up, 1 right, 2 down, 3 left.

    Args:
        render_mode: None or ``"ansi"`` (a text map: ``@`` the agent, ``*`` decorations,
            ``M``/``C``/``O`` mail, coffee, office, room letters).

    Example:
        >>> env = OfficeWorld()
        >>> obs, info = env.reset(seed=0)
        >>> obs.tolist(), info
        ([2.0, 1.0], {'object': None})
        >>> env.step(3)[0].tolist(), env.step(3)[4]   # left twice: to room a's cell (1, 1)
        ([1.0, 1.0], {'object': None})
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None) -> None:
        """Build the environment."""
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(
                f"expected render_mode in {self.metadata['render_modes']} or None, "
                f"actually: {render_mode!r}"
            )
        self.render_mode = render_mode
        self.observation_space = _OBS_SPACE
        self.action_space = spaces.Discrete(4)
        self._cell = _START

    @property
    def cell(self) -> tuple[int, int]:
        """The agent's cell ``(x, y)``."""
        return self._cell % WIDTH, self._cell // WIDTH

    def _obs(self) -> np.ndarray:
        return np.array((self._cell % WIDTH, self._cell // WIDTH), dtype=np.float32)

    def _info(self) -> dict[str, Any]:
        k = int(_OBJECT_INDEX[self._cell])
        return {"object": None if k < 0 else OFFICE_ATOMS[k]}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Put the agent on the start cell ``(2, 1)``."""
        super().reset(seed=seed)
        self._cell = _START
        return self._obs(), self._info()

    def step(self, action: np.int64 | int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Move (walls block); reward 0, never terminated or truncated."""
        a = discrete_action(action, 4)
        self._cell = int(_TABLE[self._cell, a])
        return self._obs(), 0.0, False, False, self._info()

    def render(self) -> str | None:
        """A text picture (``render_mode="ansi"``) or None."""
        return _ansi(self._cell) if self.render_mode == "ansi" else None


class OfficeLabeler:
    """Labels for the tasks: ``{atom}`` of the cell the agent is on (``info["object"]``).

    Example:
        >>> OfficeLabeler()(None, {"object": "coffee"}), OfficeLabeler()(None, {"object": None})
        ({'coffee'}, set())
    """

    def __call__(self, obs: Any, info: Mapping[str, Any]) -> set[str]:
        """The atoms true in the state that produced ``obs`` and ``info``."""
        atom = info.get("object")
        return set() if atom is None else {atom}


class OfficeVectorEnv(VectorEnv[np.ndarray, np.ndarray, np.ndarray]):
    """A batch of office worlds stepped with array gathers (identical to :class:`OfficeWorld`).

    ``info["object_index"]``: int16 ``[num_envs]``, the index in :data:`OFFICE_ATOMS` of the
    cell's atom or -1.  ``NEXT_STEP`` autoreset (the step after an episode's end resets that
    sub-environment and ignores its action), ``reset(options={"reset_mask": mask})``.

    Args:
        num_envs: the number of sub-environments (>= 1).
        max_episode_steps: truncate episodes after this many steps (None: no limit).

    Example:
        >>> from ldlf.rl.labelers import IndexLabeler
        >>> envs = OfficeVectorEnv(2)
        >>> obs, info = envs.reset(seed=0)
        >>> obs.tolist(), IndexLabeler("object_index", OFFICE_ATOMS)(obs, info).any()
        ([[2.0, 1.0], [2.0, 1.0]], np.False_)
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = None) -> None:
        """Build the batch (see the class docstring)."""
        if int(num_envs) < 1:
            raise ConfigError(f"expected num_envs >= 1, actually: {num_envs}")
        if max_episode_steps is not None and int(max_episode_steps) < 1:
            raise ConfigError(
                f"expected max_episode_steps >= 1 or None, actually: {max_episode_steps}"
            )
        self.num_envs = int(num_envs)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.single_observation_space = _OBS_SPACE
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = batch_space(_OBS_SPACE, self.num_envs)
        self.action_space = spaces.MultiDiscrete(np.full(self.num_envs, 4))
        self._cell = np.full(self.num_envs, _START, dtype=np.int64)
        self._t = np.zeros(self.num_envs, dtype=np.int64)
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)

    @property
    def cells(self) -> np.ndarray:
        """The flat cell index ``y * 12 + x`` of every agent (a copy)."""
        return self._cell.copy()

    def _obs(self) -> np.ndarray:
        return np.stack((self._cell % WIDTH, self._cell // WIDTH), axis=1).astype(np.float32)

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all (or the ``options["reset_mask"]``) sub-environments to the start cell."""
        super().reset(seed=seed[0] if isinstance(seed, list | tuple) and seed else None)
        mask = (options or {}).get("reset_mask")
        rows = np.ones(self.num_envs, dtype=bool) if mask is None else np.asarray(mask, bool)
        if rows.shape != (self.num_envs,):
            raise ValueError(
                f"expected reset_mask of shape ({self.num_envs},), actually: {rows.shape}"
            )
        self._cell[rows] = _START
        self._t[rows] = 0
        self._needs_reset[rows] = False
        return self._obs(), {"object_index": _OBJECT_INDEX[self._cell]}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every sub-environment (see the class docstring for autoreset)."""
        a = discrete_actions(actions, self.num_envs, 4)
        self._cell = _TABLE[self._cell, a]
        self._t += 1
        if self.max_episode_steps is not None:
            truncated = self._t >= self.max_episode_steps
        else:
            truncated = np.zeros(self.num_envs, dtype=bool)
        if self._needs_reset.any():
            done = self._needs_reset
            self._cell[done] = _START
            self._t[done] = 0
            truncated[done] = False
        self._needs_reset = truncated.copy()
        n = self.num_envs
        info = {"object_index": _OBJECT_INDEX[self._cell]}
        return self._obs(), np.zeros(n), np.zeros(n, dtype=bool), truncated, info
