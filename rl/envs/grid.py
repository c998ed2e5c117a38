"""Grid worlds for options: free cells, moves, rooms and hallways of a parsed map.

Maps are written in the project's one map format (:mod:`ldlf.rl.envs.maps`: a legend,
``---``, then the grid with ``#`` for walls and ``.`` for empty cells), and parsed by its
parser, so errors are :class:`~ldlf.rl.envs.maps.MapError` with file, line and column.
Cells are ``(x, y)`` = ``(column, row)``, row 0 at the top, as everywhere in the project.
For the options' grid worlds the colour named ``goal`` (any legend letter, e.g.
``g = goal``) marks the goal cell and the start cell is optional (episodes then start
anywhere).  Free cells are numbered in row-major order; a cell's number is its state.

A *hallway* is a free cell squeezed between two walls on opposite sides (left/right or
up/down); the *rooms* are the connected components of the remaining free cells.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ldlf.rl.envs.maps import WALL, MapError, SapientinoMap, load_map, parse_map

__all__ = ["ACTION_NAMES", "GOAL_COLOR", "MOVES", "Cell", "GridLayout", "parse_grid"]

#: Primitive moves in action order, as ``(dx, dy)`` with y down: up, down, left, right.
MOVES: tuple[tuple[int, int], ...] = ((0, -1), (0, 1), (-1, 0), (1, 0))
ACTION_NAMES: tuple[str, ...] = ("up", "down", "left", "right")
#: the legend colour whose cell is the goal
GOAL_COLOR = "goal"

Cell = tuple[int, int]


@dataclass(frozen=True, eq=False)
class GridLayout:
    r"""A parsed grid map.

    Attributes:
        walls: Boolean array ``walls[y, x]``.
        cells: Free cells ``(x, y)`` in row-major order; a cell's position is its state.
        goal: The cell of the ``goal`` colour, if any.
        start: The map's start cell, if any.

    Example:
        >>> layout = parse_grid("g = goal\n---\n#.g\n#..\n")
        >>> layout.cells, layout.goal, layout.start, layout.num_states
        (((1, 0), (2, 0), (1, 1), (2, 1)), (2, 0), None, 4)
    """

    walls: np.ndarray
    cells: tuple[Cell, ...]
    goal: Cell | None
    start: Cell | None

    @property
    def height(self) -> int:
        """Number of rows."""
        return int(self.walls.shape[0])

    @property
    def width(self) -> int:
        """Number of columns."""
        return int(self.walls.shape[1])

    @classmethod
    def from_map(cls, grid_map: SapientinoMap, grid_lines: list[str] | None = None) -> GridLayout:
        """The layout of a parsed map (colour cells are free; the ``goal`` colour is the goal).

        Args:
            grid_map: the parsed map.
            grid_lines: the map's text lines, to locate errors (line and column).

        Raises:
            MapError: the ``goal`` colour has more than one cell, or there is no free cell.
        """
        walls = np.asarray(grid_map.cells == WALL)
        walls.setflags(write=False)
        cells = tuple(
            (x, y) for y in range(grid_map.height) for x in range(grid_map.width) if not walls[y, x]
        )
        where = grid_map.filename
        if not cells:
            raise MapError("expected at least one free cell, found none", filename=where)
        goal = None
        if GOAL_COLOR in grid_map.colors:
            code = grid_map.colors.index(GOAL_COLOR)
            found = [(int(x), int(y)) for y, x in np.argwhere(grid_map.cells == code)]
            if len(found) > 1:
                x, y = found[1]
                line, text = 0, ""
                if grid_lines is not None:
                    first = [i for i, t in enumerate(grid_lines) if t.strip() == "---"][0] + 1
                    line, text = first + y + 1, grid_lines[first + y]
                raise MapError(
                    f"expected one {GOAL_COLOR!r} cell, found {len(found)}: {found}",
                    line=line,
                    column=x + 1 if line else 0,
                    source_line=text,
                    filename=where,
                )
            goal = found[0]
        return cls(walls, cells, goal, grid_map.start)

    @property
    def num_states(self) -> int:
        """Number of free cells."""
        return len(self.cells)

    def is_free(self, cell: Cell) -> bool:
        """Whether ``cell`` is inside the map and not a wall."""
        x, y = cell
        return 0 <= x < self.width and 0 <= y < self.height and not bool(self.walls[y, x])

    def state_of(self, cell: Cell) -> int:
        """State index of a free cell.

        Raises:
            ValueError: If the cell is a wall or outside the map.
        """
        cell = (int(cell[0]), int(cell[1]))
        if not self.is_free(cell):
            raise ValueError(f"expected a free cell of the map, actually: {cell}")
        return self._index()[cell]

    def _index(self) -> dict[Cell, int]:
        cached = self.__dict__.get("_index_cache")
        if cached is None:
            cached = {cell: i for i, cell in enumerate(self.cells)}
            object.__setattr__(self, "_index_cache", cached)
        return cached

    def neighbour_table(self) -> np.ndarray:
        """Deterministic successor ``next[s, a]`` (bumping into a wall leaves you in place)."""
        table = np.empty((self.num_states, len(MOVES)), dtype=np.int64)
        index = self._index()
        for s, (x, y) in enumerate(self.cells):
            for a, (dx, dy) in enumerate(MOVES):
                target = (x + dx, y + dy)
                table[s, a] = index[target] if self.is_free(target) else s
        return table

    def hallways(self) -> tuple[int, ...]:
        """State indices of hallway cells (free, walled on two opposite sides)."""
        out = []
        for s, (x, y) in enumerate(self.cells):
            horizontal = not self.is_free((x - 1, y)) and not self.is_free((x + 1, y))
            vertical = not self.is_free((x, y - 1)) and not self.is_free((x, y + 1))
            if horizontal or vertical:
                out.append(s)
        return tuple(out)

    def rooms(self) -> tuple[frozenset[int], ...]:
        """Connected components (4-neighbourhood) of the free cells minus the hallways."""
        blocked = set(self.hallways())
        table = self.neighbour_table()
        seen: set[int] = set()
        rooms: list[frozenset[int]] = []
        for s in range(self.num_states):
            if s in seen or s in blocked:
                continue
            stack, component = [s], set()
            seen.add(s)
            while stack:
                x = stack.pop()
                component.add(x)
                for y in table[x]:
                    y = int(y)
                    if y not in seen and y not in blocked:
                        seen.add(y)
                        stack.append(y)
            rooms.append(frozenset(component))
        return tuple(rooms)

    def room_hallways(self, room: frozenset[int]) -> tuple[int, ...]:
        """Hallways adjacent to a room, in increasing state order."""
        table = self.neighbour_table()
        halls = set(self.hallways())
        return tuple(sorted({int(y) for x in room for y in table[x] if int(y) in halls}))

    def render(self, values: np.ndarray | None = None) -> np.ndarray:
        """Values laid out on the grid (NaN on walls), for plotting.

        Args:
            values: Per-state values; zeros when omitted.

        Returns:
            A float array of shape ``(height, width)``.
        """
        out = np.full(self.walls.shape, np.nan)
        vals = np.zeros(self.num_states) if values is None else np.asarray(values, dtype=float)
        if vals.shape != (self.num_states,):
            raise ValueError(f"expected {self.num_states} values, actually: {vals.shape}")
        for s, (x, y) in enumerate(self.cells):
            out[y, x] = vals[s]
        return out


def parse_grid(source: str | Path | SapientinoMap, filename: str | None = None) -> GridLayout:
    """The layout of a map text, a map file (a :class:`~pathlib.Path`) or a parsed map.

    The start cell is optional; the ``goal`` colour marks the goal (see the module
    docstring).

    Raises:
        MapError: the text is not a valid map (with its line and column).
        OSError: the file cannot be read.
    """
    if isinstance(source, SapientinoMap):
        return GridLayout.from_map(source)
    if isinstance(source, Path):
        grid_map = load_map(source, require_start=False)
        text = source.read_text(encoding="utf-8")
    else:
        grid_map = parse_map(source, filename, require_start=False)
        text = source
    return GridLayout.from_map(grid_map, text.splitlines())
