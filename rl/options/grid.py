"""Text grid maps: parsing, free cells, rooms and hallways.

A map is a block of text with ``#`` for walls, ``.`` for empty cells, ``G`` for the goal
and ``S`` for the start.  Cells outside the text count as walls.  A *hallway* is a free
cell squeezed between two walls on opposite sides (left/right or up/down); the *rooms*
are the connected components of the remaining free cells.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ACTION_NAMES", "MOVES", "GridLayout", "parse_grid_map"]

#: Primitive moves in action order: up, down, left, right.
MOVES: tuple[tuple[int, int], ...] = ((-1, 0), (1, 0), (0, -1), (0, 1))
ACTION_NAMES: tuple[str, ...] = ("up", "down", "left", "right")

_ALLOWED = set("#.GS")

Cell = tuple[int, int]


@dataclass(frozen=True, eq=False)
class GridLayout:
    """A parsed grid map.

    Attributes:
        walls: Boolean array ``walls[row, col]``.
        cells: Free cells in row-major order; a cell's position is its state index.
        goal: The ``G`` cell, if any.
        start: The ``S`` cell, if any.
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

    @property
    def n_states(self) -> int:
        """Number of free cells."""
        return len(self.cells)

    def is_free(self, cell: Cell) -> bool:
        """Whether ``cell`` is inside the map and not a wall."""
        r, c = cell
        return 0 <= r < self.height and 0 <= c < self.width and not bool(self.walls[r, c])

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
        table = np.empty((self.n_states, len(MOVES)), dtype=np.int64)
        index = self._index()
        for s, (r, c) in enumerate(self.cells):
            for a, (dr, dc) in enumerate(MOVES):
                target = (r + dr, c + dc)
                table[s, a] = index[target] if self.is_free(target) else s
        return table

    def hallways(self) -> tuple[int, ...]:
        """State indices of hallway cells (free, walled on two opposite sides)."""
        out = []
        for s, (r, c) in enumerate(self.cells):
            horizontal = not self.is_free((r, c - 1)) and not self.is_free((r, c + 1))
            vertical = not self.is_free((r - 1, c)) and not self.is_free((r + 1, c))
            if horizontal or vertical:
                out.append(s)
        return tuple(out)

    def rooms(self) -> tuple[frozenset[int], ...]:
        """Connected components (4-neighbourhood) of the free cells minus the hallways."""
        blocked = set(self.hallways())
        table = self.neighbour_table()
        seen: set[int] = set()
        rooms: list[frozenset[int]] = []
        for s in range(self.n_states):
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
        vals = np.zeros(self.n_states) if values is None else np.asarray(values, dtype=float)
        if vals.shape != (self.n_states,):
            raise ValueError(f"expected {self.n_states} values, actually: {vals.shape}")
        for s, (r, c) in enumerate(self.cells):
            out[r, c] = vals[s]
        return out


def parse_grid_map(text: str) -> GridLayout:
    """Parses a text map.

    Args:
        text: Rows of ``#``, ``.``, ``G`` and ``S``; blank leading/trailing lines and
            surrounding whitespace of each row are ignored.

    Returns:
        The layout.

    Raises:
        ValueError: On unknown characters, ragged rows, repeated ``G``/``S`` or an empty map.
    """
    rows = [line.strip() for line in text.strip().splitlines() if line.strip()]
    if not rows:
        raise ValueError("expected a non-empty map, actually: no rows")
    widths = {len(row) for row in rows}
    if len(widths) != 1:
        raise ValueError(f"expected rows of equal length, actually: lengths {sorted(widths)}")
    walls = np.zeros((len(rows), len(rows[0])), dtype=bool)
    cells: list[Cell] = []
    marks: dict[str, list[Cell]] = {"G": [], "S": []}
    for r, row in enumerate(rows):
        for c, ch in enumerate(row):
            if ch not in _ALLOWED:
                raise ValueError(
                    f"expected one of '#', '.', 'G', 'S', actually: {ch!r} at {(r, c)}"
                )
            if ch == "#":
                walls[r, c] = True
                continue
            cells.append((r, c))
            if ch in marks:
                marks[ch].append((r, c))
    for ch, found in marks.items():
        if len(found) > 1:
            raise ValueError(f"expected at most one {ch!r}, actually: {len(found)} at {found}")
    if not cells:
        raise ValueError("expected at least one free cell, actually: none")
    walls.setflags(write=False)
    goal = marks["G"][0] if marks["G"] else None
    start = marks["S"][0] if marks["S"] else None
    return GridLayout(walls, tuple(cells), goal, start)
