"""Pure-NumPy raster drawing and a minimal PNG writer (zlib only, no imaging dependency).

Images are ``uint8`` arrays of shape ``(height, width, 3)`` (RGB).  The primitives draw in
place with pixel coordinates ``(x, y)``, x to the right and y downwards, and clip to the
image.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np

__all__ = ["encode_png", "write_png", "fill_rect", "fill_disc", "draw_segment"]

RGB = tuple[int, int, int]


def _chunk(kind: bytes, data: bytes) -> bytes:
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))


def encode_png(image: np.ndarray) -> bytes:
    r"""Encode an image as PNG bytes (8-bit grey, RGB or RGBA, no interlacing).

    Args:
        image: ``(h, w)`` grey, ``(h, w, 3)`` RGB or ``(h, w, 4)`` RGBA ``uint8`` array.

    Returns:
        The PNG file contents.

    Raises:
        ValueError: the array has the wrong dtype or shape.

    Example:
        >>> encode_png(np.zeros((2, 3, 3), dtype=np.uint8))[:8]
        b'\x89PNG\r\n\x1a\n'
    """
    if image.dtype != np.uint8:
        raise ValueError(f"expected a uint8 image, actually: {image.dtype}")
    if image.ndim == 2:
        image = image[:, :, None]
    if image.ndim != 3 or image.shape[2] not in (1, 3, 4) or 0 in image.shape[:2]:
        raise ValueError(f"expected shape (h, w), (h, w, 3) or (h, w, 4), actually: {image.shape}")
    h, w, channels = image.shape
    color_type = {1: 0, 3: 2, 4: 6}[channels]
    # every scanline starts with filter byte 0 (no filter)
    raw = np.zeros((h, 1 + w * channels), dtype=np.uint8)
    raw[:, 1:] = image.reshape(h, w * channels)
    header = struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + _chunk(b"IHDR", header)
        + _chunk(b"IDAT", zlib.compress(raw.tobytes(), 9))
        + _chunk(b"IEND", b"")
    )


def write_png(path: str | Path, image: np.ndarray) -> None:
    """Write ``image`` (see :func:`encode_png`) to ``path`` as a PNG file."""
    Path(path).write_bytes(encode_png(image))


def fill_rect(image: np.ndarray, x0: int, y0: int, x1: int, y1: int, color: RGB) -> None:
    """Fill the pixels ``x0 <= x < x1``, ``y0 <= y < y1`` with ``color``."""
    h, w = image.shape[:2]
    image[max(y0, 0) : min(y1, h), max(x0, 0) : min(x1, w)] = color


def fill_disc(image: np.ndarray, cx: float, cy: float, radius: float, color: RGB) -> None:
    """Fill the pixels whose centres lie within ``radius`` of ``(cx, cy)``."""
    h, w = image.shape[:2]
    x0, x1 = max(int(cx - radius), 0), min(int(cx + radius) + 2, w)
    y0, y1 = max(int(cy - radius), 0), min(int(cy + radius) + 2, h)
    if x0 >= x1 or y0 >= y1:
        return
    ys, xs = np.mgrid[y0:y1, x0:x1]
    mask = (xs + 0.5 - cx) ** 2 + (ys + 0.5 - cy) ** 2 <= radius * radius
    image[y0:y1, x0:x1][mask] = color


def draw_segment(
    image: np.ndarray, ax: float, ay: float, bx: float, by: float, width: float, color: RGB
) -> None:
    """Draw the segment from ``(ax, ay)`` to ``(bx, by)`` with round caps, ``width`` thick."""
    h, w = image.shape[:2]
    r = width / 2
    x0, x1 = max(int(min(ax, bx) - r), 0), min(int(max(ax, bx) + r) + 2, w)
    y0, y1 = max(int(min(ay, by) - r), 0), min(int(max(ay, by) + r) + 2, h)
    if x0 >= x1 or y0 >= y1:
        return
    ys, xs = np.mgrid[y0:y1, x0:x1]
    px, py = xs + 0.5 - ax, ys + 0.5 - ay
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = np.clip((px * dx + py * dy) / length2, 0.0, 1.0) if length2 > 0 else 0.0
    mask = (px - t * dx) ** 2 + (py - t * dy) ** 2 <= r * r
    image[y0:y1, x0:x1][mask] = color
