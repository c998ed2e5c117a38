"""Pictures of a SapientinoCase state: an RGB image (pure NumPy) and a text picture.

Positions are in cell units with cell ``(c, r)`` centred on ``(c, r)``; the image shows
cell ``(c, r)`` as the pixels ``[c·P, (c+1)·P) × [r·P, (r+1)·P)`` for ``P`` pixels per cell.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.envs.maps import EMPTY, WALL, SapientinoMap
from ldlf.rl.render import draw_segment, fill_disc

__all__ = ["render_rgb", "render_ansi", "map_image", "frame_cell_pixels", "MAX_FRAME_SIDE"]

_BACKGROUND = (245, 245, 240)
_WALL = (55, 55, 65)
_GRID = (205, 205, 200)
_ROBOT = (25, 25, 25)
_HEADING = (255, 255, 255)
_TRAIL = (90, 90, 200)
#: the longest side of a rendered frame, in pixels (see :func:`frame_cell_pixels`)
MAX_FRAME_SIDE = 4096


def frame_cell_pixels(grid_map: SapientinoMap, cell_pixels: int) -> int:
    r"""The cell side actually drawn: ``cell_pixels``, scaled down for big maps.

    A frame is at most :data:`MAX_FRAME_SIDE` pixels on its longer side (48 MiB of RGB), so a
    1000×1000 map is drawn with 4-pixel cells instead of a 1.7 GB frame; maps longer than
    that many cells get one pixel per cell (no grid lines below 4 pixels).

    Example:
        >>> from ldlf.rl.envs.maps import parse_map
        >>> big = parse_map("r = red\n---\nSr" + "." * 1998 + "\n")
        >>> frame_cell_pixels(big, 24)
        2
    """
    side = max(grid_map.height, grid_map.width, 1)
    return max(1, min(int(cell_pixels), MAX_FRAME_SIDE // side))


def map_image(grid_map: SapientinoMap, cell_pixels: int) -> np.ndarray:
    """The map alone: empty cells, walls, coloured cells and thin grid lines.

    Args:
        grid_map: the map.
        cell_pixels: side of a cell in pixels (>= 1; grid lines from 4 on).  The
            environments pass :func:`frame_cell_pixels`, which caps the frame's size.

    Returns:
        ``(height·P, width·P, 3)`` uint8 image.
    """
    if cell_pixels < 1:
        raise ConfigError(f"expected cell_pixels >= 1, actually: {cell_pixels}")
    p = cell_pixels
    # one colour per cell code (EMPTY, WALL, then the colours), looked up for all cells at
    # once and blown up to p×p pixels: linear in the frame, no Python loop over cells
    palette = np.array([_BACKGROUND, _WALL, *grid_map.rgb], dtype=np.uint8).reshape(-1, 3)
    cells = grid_map.cells.astype(np.intp)
    index = np.where(cells == EMPTY, 0, np.where(cells == WALL, 1, cells + 2))
    img = np.repeat(np.repeat(palette[index], p, axis=0), p, axis=1)
    if p >= 4:
        img[::p, :] = _GRID
        img[:, ::p] = _GRID
        img[-1, :] = _GRID
        img[:, -1] = _GRID
    return img


def render_rgb(
    grid_map: SapientinoMap,
    x: float,
    y: float,
    hx: float,
    hy: float,
    cell_pixels: int = 24,
    trail: Sequence[tuple[float, float]] = (),
    marks: Sequence[tuple[float, float]] = (),
    background: np.ndarray | None = None,
) -> np.ndarray:
    """Draw the map with the robot at ``(x, y)`` heading along ``(hx, hy)`` (image frame).

    Args:
        grid_map: the map.
        x: robot position, column units.
        y: robot position, row units.
        hx: heading direction, x component (image frame, y down).
        hy: heading direction, y component (image frame, y down).
        cell_pixels: side of a cell in pixels (the environments pass
            :func:`frame_cell_pixels`, so a frame is at most :data:`MAX_FRAME_SIDE` pixels wide).
        trail: earlier positions ``(x, y)``, drawn as a polyline under the robot.
        marks: positions ``(x, y)`` marked with rings (e.g. beeps), under the robot.
        background: a cached :func:`map_image` of the same map and cell size.

    Returns:
        ``(height·P, width·P, 3)`` uint8 image.
    """
    p = cell_pixels
    img = map_image(grid_map, p) if background is None else background.copy()
    pts = [((tx + 0.5) * p, (ty + 0.5) * p) for tx, ty in trail]
    for (ax, ay), (bx, by) in zip(pts, pts[1:], strict=False):
        draw_segment(img, ax, ay, bx, by, max(p / 8, 1.5), _TRAIL)
    for mx, my in marks:
        fill_disc(img, (mx + 0.5) * p, (my + 0.5) * p, 0.22 * p, _ROBOT)
        fill_disc(img, (mx + 0.5) * p, (my + 0.5) * p, 0.14 * p, _HEADING)
    cx, cy = (x + 0.5) * p, (y + 0.5) * p
    width = max(p / 8, 1.5)
    # a dark nose beyond the body and a white stripe inside it show the heading
    draw_segment(img, cx, cy, cx + 0.47 * p * hx, cy + 0.47 * p * hy, width, _ROBOT)
    fill_disc(img, cx, cy, 0.32 * p, _ROBOT)
    draw_segment(img, cx, cy, cx + 0.26 * p * hx, cy + 0.26 * p * hy, width, _HEADING)
    return img


def render_ansi(grid_map: SapientinoMap, x: float, y: float, hx: float, hy: float) -> str:
    """A text picture: the map's characters with the robot as an arrow ``> v < ^``.

    The arrow shows the axis direction nearest to the heading ``(hx, hy)`` (image frame).
    A final line gives the exact position and heading.
    """
    col, row = int(np.floor(x + 0.5)), int(np.floor(y + 0.5))
    horizontal = ">" if hx >= 0 else "<"
    arrow = horizontal if abs(hx) >= abs(hy) else ("v" if hy > 0 else "^")
    lines = []
    for r in range(grid_map.height):
        chars = []
        for c in range(grid_map.width):
            code = int(grid_map.cells[r, c])
            if (c, r) == (col, row):
                chars.append(arrow)
            elif code == WALL:
                chars.append("#")
            elif code == EMPTY:
                chars.append(".")
            else:
                chars.append(grid_map.letters[code])
        lines.append("".join(chars))
    lines.append(f"x={x:.2f} y={y:.2f} heading=({hx:+.2f}, {hy:+.2f})")
    return "\n".join(lines) + "\n"
