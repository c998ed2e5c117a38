"""SapientinoCase grid maps: the text format, its parser and the parsed :class:`SapientinoMap`.

A map file has a *legend* and a *grid*, separated by a line holding only ``---``::

    ; two colours (seed paper, Fig. 6)      <- comment: ';' to end of line, legend only
    r = red                                 <- letter = colour name [#rrggbb]
    g = green #20a040
    ---
    #########
    #>..r...#
    #.....g.#
    #########

Legend lines are ``<letter> = <name>``: a lower-case letter, then a colour name that is a
formula atom (``[a-z_][a-z0-9_]*``, not a keyword such as ``true`` or ``end``), then
optionally a ``#rrggbb`` display colour.  The legend order is the default colour order of
the goal.  Grid characters, one per cell, row 0 at the top:

=============  =====================================================
``#``          full cell (wall): cannot be entered
``.`` or space empty cell
``a``-``z``    coloured cell (any letter but ``v``), declared in the legend
``S``          the start cell (empty), robot heading east
``>v<^``       the start cell with the robot heading east/south/west/north
=============  =====================================================

Every row must have the same width (use ``.`` rather than trailing spaces, which editors
strip), there must be exactly one start cell (at most one for grid worlds that draw their
start, ``require_start=False``), and every legend colour must appear in the grid.  Blank
lines after the grid are ignored.  Any violation raises :class:`MapError`, which carries
the file name, the 1-based line and column, and what was expected.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ldlf.errors import ConfigError, SourceError
from ldlf.printer import KEYWORDS
from ldlf.source import read_source, source_lines

__all__ = [
    "MapError",
    "SapientinoMap",
    "parse_map",
    "load_map",
    "EMPTY",
    "WALL",
    "HEADINGS",
    "DEFAULT_MAP_TEXT",
]

#: cell code of an empty cell in :attr:`SapientinoMap.cells`
EMPTY = -1
#: cell code of a wall; colours are coded by their legend index 0, 1, ...
WALL = -2
#: start characters and the heading they give, as a screen direction (dx, dy), y down
HEADINGS: dict[str, tuple[int, int]] = {
    "S": (1, 0),
    ">": (1, 0),
    "v": (0, 1),
    "<": (-1, 0),
    "^": (0, -1),
}
_SEPARATOR = "---"
_NAME = re.compile(r"[a-z_][a-z0-9_]*")
_HEX = re.compile(r"#[0-9a-fA-F]{6}")
_PALETTE: dict[str, tuple[int, int, int]] = {
    "red": (220, 40, 40),
    "green": (40, 170, 60),
    "blue": (40, 90, 220),
    "yellow": (235, 200, 30),
    "purple": (140, 60, 190),
    "orange": (245, 140, 20),
    "cyan": (30, 190, 200),
    "pink": (240, 120, 180),
    "brown": (140, 90, 40),
    "grey": (128, 128, 128),
    "gray": (128, 128, 128),
    "black": (30, 30, 30),
}

#: The built-in default map: the two-colour layout of ``examples/maps/two_colors.txt``.
DEFAULT_MAP_TEXT = """\
; Two colours (seed paper, Fig. 6): beep on red, then on green.
; The figure's layout is not in the paper's text: this grid is a reconstruction.
r = red
g = green
---
..........
.>........
..........
......g...
..........
..r.......
..........
"""


class MapError(SourceError):
    """A SapientinoCase map text that does not follow the map format.

    Attributes are those of :class:`ldlf.errors.SourceError`: ``message`` (what was expected
    and what was found), 1-based ``line`` and ``column``, ``source_line`` and ``filename``.
    """


@dataclass(frozen=True, eq=False)
class SapientinoMap:
    """A parsed map (immutable by convention; ``cells`` is made read-only).

    Attributes:
        cells: ``(height, width)`` int8 array: :data:`EMPTY`, :data:`WALL`, or the index of
            the cell's colour in :attr:`colors`.
        colors: colour names in legend order.
        letters: the legend letter of each colour, aligned with :attr:`colors`.
        rgb: display colour of each colour, aligned with :attr:`colors`.
        start: start cell as ``(x, y)`` = ``(column, row)``; None only for a map parsed with
            ``require_start=False`` that has none.
        heading: start heading as a screen direction ``(dx, dy)``, y pointing down.
        filename: the file the map was read from, or None for a string.
    """

    cells: np.ndarray
    colors: tuple[str, ...]
    letters: tuple[str, ...]
    rgb: tuple[tuple[int, int, int], ...]
    start: tuple[int, int] | None
    heading: tuple[int, int]
    filename: str | None = field(default=None)

    @property
    def height(self) -> int:
        """Number of rows."""
        return int(self.cells.shape[0])

    @property
    def width(self) -> int:
        """Number of columns."""
        return int(self.cells.shape[1])

    def color_of(self, name: str) -> int:
        """The legend index of colour ``name``.

        Raises:
            ValueError: the map has no such colour.
        """
        try:
            return self.colors.index(name)
        except ValueError:
            raise ConfigError(
                f"expected one of the map's colours {list(self.colors)}, actually: {name!r}"
            ) from None

    def to_text(self) -> str:
        """The map in the file format (legend, separator, grid); parses back to an equal map."""
        lines = []
        for letter, name, rgb in zip(self.letters, self.colors, self.rgb, strict=True):
            lines.append(f"{letter} = {name} #{rgb[0]:02x}{rgb[1]:02x}{rgb[2]:02x}")
        lines.append(_SEPARATOR)
        start_char = {v: k for k, v in HEADINGS.items() if k != "S"}[self.heading]
        for r in range(self.height):
            row = []
            for c in range(self.width):
                code = int(self.cells[r, c])
                if (c, r) == self.start:
                    row.append(start_char)
                else:
                    row.append(
                        "#" if code == WALL else "." if code == EMPTY else self.letters[code]
                    )
            lines.append("".join(row))
        return "\n".join(lines) + "\n"


def _err(msg: str, line_no: int, col: int, line: str, filename: str | None) -> MapError:
    return MapError(msg, line=line_no, column=col, source_line=line, filename=filename)


def _default_rgb(name: str) -> tuple[int, int, int]:
    """A display colour for ``name``: the palette's, else a stable colour derived from it."""
    if name in _PALETTE:
        return _PALETTE[name]
    h = 0
    for ch in name.encode():
        h = (h * 131 + ch) % 16777213
    return (60 + h % 180, 60 + (h // 180) % 180, 60 + (h // 32400) % 180)


def _parse_legend_line(
    line: str,
    line_no: int,
    filename: str | None,
) -> tuple[str, str, tuple[int, int, int]]:
    """Parse ``<letter> = <name> [#rrggbb]`` (comment already removed)."""
    pos = len(line) - len(line.lstrip())
    letter = line[pos]
    if not ("a" <= letter <= "z") or letter == "v":
        raise _err(
            "expected a lower-case colour letter other than 'v' (the south-facing "
            f"start) in a legend line '<letter> = <name>', found {letter!r}",
            line_no,
            pos + 1,
            line,
            filename,
        )
    pos += 1
    rest = line[pos:]
    eq = len(rest) - len(rest.lstrip())
    if not rest[eq:].startswith("="):
        found = rest[eq] if eq < len(rest) else "end of line"
        raise _err(
            f"expected '=' after the colour letter {letter!r}, found {found!r}",
            line_no,
            pos + eq + 1,
            line,
            filename,
        )
    pos += eq + 1
    rest = line[pos:]
    pos += len(rest) - len(rest.lstrip())
    m = _NAME.match(line, pos)
    if m is None:
        found = repr(line[pos]) if pos < len(line) else "end of line"
        raise _err(
            f"expected a colour name [a-z_][a-z0-9_]* after '=', found {found}",
            line_no,
            pos + 1,
            line,
            filename,
        )
    name = m.group()
    if name in KEYWORDS:
        raise _err(
            f"expected a colour name that is not a formula keyword, found {name!r}",
            line_no,
            pos + 1,
            line,
            filename,
        )
    pos = m.end()
    tail = line[pos:]
    pos += len(tail) - len(tail.lstrip())
    rgb = _default_rgb(name)
    if pos < len(line):
        h = _HEX.fullmatch(line[pos:].rstrip())
        if h is None:
            raise _err(
                f"expected an optional display colour '#rrggbb' after the name "
                f"{name!r}, found {line[pos:].rstrip()!r}",
                line_no,
                pos + 1,
                line,
                filename,
            )
        v = h.group()[1:]
        rgb = (int(v[0:2], 16), int(v[2:4], 16), int(v[4:6], 16))
    return letter, name, rgb


def parse_map(
    text: str, filename: str | None = None, *, require_start: bool = True
) -> SapientinoMap:
    r"""Parse a map text (see the module docstring for the format).

    Args:
        text: the map text.
        filename: the file it came from, used in error messages.
        require_start: whether a start cell is required (False: at most one, e.g. for the
            four-rooms grid of :mod:`ldlf.rl.options`, whose episodes start anywhere).

    Returns:
        The parsed map.

    Raises:
        MapError: the text is not a valid map; the error names the line and column.

    Example:
        >>> m = parse_map("r = red\n---\nS.r\n")
        >>> m.colors, m.start, m.width, m.height
        (('red',), (0, 0), 3, 1)
    """
    lines = source_lines(text.removeprefix("\ufeff"))
    letters: list[str] = []
    names: list[str] = []
    rgbs: list[tuple[int, int, int]] = []
    if not any(raw.strip() == _SEPARATOR for raw in lines):
        n = len(lines)
        raise _err(
            f"expected a line '{_SEPARATOR}' separating the legend from the grid, "
            "found end of file",
            n + 1 if n else 1,
            1,
            "",
            filename,
        )
    sep = 0
    for i, raw in enumerate(lines):
        line_no = i + 1
        if raw.strip() == _SEPARATOR:
            sep = i
            break
        body = raw.split(";", 1)[0].rstrip()
        if not body.strip():
            continue
        letter, name, rgb = _parse_legend_line(body, line_no, filename)
        col = body.index(letter) + 1
        if letter in letters:
            raise _err(
                f"expected each colour letter once, found {letter!r} again "
                f"(first declared as {names[letters.index(letter)]!r})",
                line_no,
                col,
                raw,
                filename,
            )
        if name in names:
            raise _err(
                f"expected each colour name once, found {name!r} again",
                line_no,
                body.index(name, col) + 1,
                raw,
                filename,
            )
        letters.append(letter)
        names.append(name)
        rgbs.append(rgb)
    rows = lines[sep + 1 :]
    while rows and not rows[-1].strip():
        rows.pop()
    if not rows:
        raise _err(
            f"expected grid rows after '{_SEPARATOR}', found end of file", sep + 2, 1, "", filename
        )
    width = len(rows[0])
    cells = np.full((len(rows), width), EMPTY, dtype=np.int8)
    start: tuple[int, int] | None = None
    heading = (1, 0)
    start_where = (0, 0)
    seen: set[int] = set()
    for r, row in enumerate(rows):
        line_no = sep + 2 + r
        for c, ch in enumerate(row):
            if c >= width:
                raise _err(
                    f"expected every grid row to have width {width} (the width of "
                    f"the first row), found a row of width {len(row)}",
                    line_no,
                    width + 1,
                    row,
                    filename,
                )
            if ch in ". ":
                continue
            if ch == "#":
                cells[r, c] = WALL
            elif ch in HEADINGS:
                if start is not None:
                    raise _err(
                        f"expected exactly one start cell (S > v < ^), found a "
                        f"second one (the first is at line {start_where[0]}, column "
                        f"{start_where[1]})",
                        line_no,
                        c + 1,
                        row,
                        filename,
                    )
                start, heading, start_where = (c, r), HEADINGS[ch], (line_no, c + 1)
            elif "a" <= ch <= "z":
                if ch not in letters:
                    raise _err(
                        f"expected a colour letter declared in the legend "
                        f"({''.join(letters) or 'none declared'}), found {ch!r}",
                        line_no,
                        c + 1,
                        row,
                        filename,
                    )
                cells[r, c] = letters.index(ch)
                seen.add(letters.index(ch))
            else:
                raise _err(
                    "expected a cell character: '#' wall, '.' or space empty, a "
                    f"legend letter, or a start S > v < ^; found {ch!r}",
                    line_no,
                    c + 1,
                    row,
                    filename,
                )
        if len(row) < width:
            hint = " (use '.' for empty cells: editors strip trailing spaces)"
            raise _err(
                f"expected every grid row to have width {width} (the width of the "
                f"first row), found a row of width {len(row)}{hint}",
                line_no,
                len(row) + 1,
                row,
                filename,
            )
    if start is None and require_start:
        raise _err(
            "expected a start cell (S, >, v, < or ^) in the grid, found none",
            sep + 2,
            1,
            rows[0],
            filename,
        )
    missing = [i for i in range(len(names)) if i not in seen]
    if missing:
        i = missing[0]
        raise _err(
            f"expected the colour {names[i]!r} (letter {letters[i]!r}) declared in "
            "the legend to appear in the grid, found no such cell",
            _legend_line(lines, letters[i]),
            1,
            "",
            filename,
        )
    cells.setflags(write=False)
    return SapientinoMap(
        cells=cells,
        colors=tuple(names),
        letters=tuple(letters),
        rgb=tuple(rgbs),
        start=start,
        heading=heading,
        filename=filename,
    )


def _legend_line(lines: list[str], letter: str) -> int:
    """1-based line number of the legend line declaring ``letter``."""
    for i, raw in enumerate(lines):
        if raw.split(";", 1)[0].strip().startswith(letter):
            return i + 1
    return 0  # pragma: no cover - only called for declared letters


def load_map(path: str | Path, *, require_start: bool = True) -> SapientinoMap:
    """Read and parse a map file.

    Args:
        path: the map file.
        require_start: see :func:`parse_map`.

    Returns:
        The parsed map, whose ``filename`` is ``str(path)``.

    Raises:
        MapError: the file is not a valid map, or not UTF-8 text (located at the first
            bad byte; a leading byte-order mark is dropped).
        OSError: the file cannot be read.
    """
    p = Path(path)
    return parse_map(read_source(p, MapError), filename=str(p), require_start=require_start)
