"""The SapientinoCase map format: parsing, the shipped maps, and located errors."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np
import pytest

from ldlf.errors import LdlfError
from ldlf.rl.envs.maps import (
    DEFAULT_MAP_TEXT,
    EMPTY,
    WALL,
    MapError,
    SapientinoMap,
    load_map,
    parse_map,
)

MAPS = Path(__file__).resolve().parents[3] / "examples" / "maps"
SHIPPED = {
    "one_color.txt": ("red",),
    "two_colors.txt": ("red", "green"),
    "two_colors_wall.txt": ("red", "green"),
    "two_colors_start.txt": ("red", "green"),
    "three_colors.txt": ("red", "green", "blue"),
    "four_colors.txt": ("red", "green", "blue", "yellow"),
    "five_colors.txt": ("red", "green", "blue", "yellow", "purple"),
}


def _reachable(m: SapientinoMap) -> set[tuple[int, int]]:
    seen = {m.start}
    todo = deque([m.start])
    while todo:
        c, r = todo.popleft()
        for nc, nr in ((c + 1, r), (c - 1, r), (c, r + 1), (c, r - 1)):
            if (
                0 <= nc < m.width
                and 0 <= nr < m.height
                and m.cells[nr, nc] != WALL
                and (nc, nr) not in seen
            ):
                seen.add((nc, nr))
                todo.append((nc, nr))
    return seen


def test_parse_small_map() -> None:
    m = parse_map("; a comment\nr = red\nb = blue #102030  ; trailing comment\n---\n#r.\n vb\n\n\n")
    assert m.colors == ("red", "blue")
    assert m.letters == ("r", "b")
    assert m.rgb[1] == (0x10, 0x20, 0x30)
    assert (m.width, m.height) == (3, 2)
    assert m.start == (1, 1) and m.heading == (0, 1)
    expected = np.array([[WALL, 0, EMPTY], [EMPTY, EMPTY, 1]])
    np.testing.assert_array_equal(m.cells, expected)
    assert not m.cells.flags.writeable
    assert m.filename is None


@pytest.mark.parametrize(
    "char,heading", [("S", (1, 0)), (">", (1, 0)), ("v", (0, 1)), ("<", (-1, 0)), ("^", (0, -1))]
)
def test_start_headings(char: str, heading: tuple[int, int]) -> None:
    assert parse_map(f"---\n.{char}\n").heading == heading


def test_to_text_round_trip() -> None:
    for name in SHIPPED:
        m = load_map(MAPS / name)
        again = parse_map(m.to_text())
        np.testing.assert_array_equal(again.cells, m.cells)
        assert (again.colors, again.letters, again.rgb, again.start, again.heading) == (
            m.colors,
            m.letters,
            m.rgb,
            m.start,
            m.heading,
        )


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_maps(name: str) -> None:
    m = load_map(MAPS / name)
    assert m.colors == SHIPPED[name]
    assert m.filename == str(MAPS / name)
    # every coloured cell can be reached by a grid robot from the start
    reach = _reachable(m)
    for r in range(m.height):
        for c in range(m.width):
            if m.cells[r, c] >= 0:
                assert (c, r) in reach, (name, c, r)


def test_shipped_variants_of_the_two_colour_map() -> None:
    base = load_map(MAPS / "two_colors.txt")
    default = parse_map(DEFAULT_MAP_TEXT)
    np.testing.assert_array_equal(base.cells, default.cells)
    assert (base.start, base.heading) == (default.start, default.heading)
    wall = load_map(MAPS / "two_colors_wall.txt")
    assert (wall.cells == WALL).sum() > 0 and (base.cells == WALL).sum() == 0
    np.testing.assert_array_equal(np.where(wall.cells == WALL, EMPTY, wall.cells), base.cells)
    start = load_map(MAPS / "two_colors_start.txt")
    np.testing.assert_array_equal(start.cells, base.cells)
    assert start.start != base.start
    hard = [load_map(MAPS / n) for n in ("four_colors.txt", "five_colors.txt")]
    assert all((h.cells == WALL).sum() >= 15 for h in hard)


# (map text, expected line, expected column, a fragment of the message)
BAD_MAPS = [
    ("r = red\n..r\n", 3, 1, "'---'"),
    ("", 1, 1, "'---'"),
    ("r = red\n---\n", 3, 1, "grid rows"),
    ("R = red\n---\nS\n", 1, 1, "lower-case colour letter"),
    ("v = violet\n---\nS\n", 1, 1, "other than 'v'"),
    ("  r : red\n---\nS\n", 1, 5, "'='"),
    ("r =\n---\nS\n", 1, 4, "colour name"),
    ("r = 9lives\n---\nS\n", 1, 5, "colour name"),
    ("r = end\n---\nSr\n", 1, 5, "keyword"),
    ("r = red #12345\n---\nSr\n", 1, 9, "#rrggbb"),
    ("r = red\nr = rose\n---\nSr\n", 2, 1, "letter once"),
    ("r = red\ng = red\n---\nSrg\n", 2, 5, "name once"),
    ("r = red\n---\nS.r\n.x.\n", 4, 2, "declared in the legend (r)"),
    ("r = red\n---\nS.r\n.?.\n", 4, 2, "cell character"),
    ("r = red\n---\nS.r\n..\n", 4, 3, "width 3"),
    ("r = red\n---\nS.r\n....\n", 4, 4, "width 3"),
    ("r = red\n---\nS.r\n\n...\n", 4, 1, "use '.'"),
    ("r = red\n---\n..r\n...\n", 3, 1, "start cell"),
    ("r = red\n---\nS.r\n..<\n", 4, 3, "exactly one start"),
    ("r = red\ng = green\n---\nS.r\n", 2, 1, "'green'"),
    ("r = red\n---\nS\tr\n", 3, 2, "cell character"),
]


@pytest.mark.parametrize("text,line,column,fragment", BAD_MAPS)
def test_map_errors(text: str, line: int, column: int, fragment: str) -> None:
    with pytest.raises(MapError) as info:
        parse_map(text, filename="bad.txt")
    err = info.value
    assert (err.line, err.column) == (line, column), str(err)
    assert fragment in err.message
    assert err.message.startswith("expected")
    assert str(err).startswith(f"bad.txt:{line}:{column}:")
    assert isinstance(err, ValueError) and isinstance(err, LdlfError)


def test_load_map_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "broken.txt"
    path.write_text("r = red\n---\nS.r\n.Q.\n", encoding="utf-8")
    with pytest.raises(MapError) as info:
        load_map(path)
    assert info.value.filename == str(path)
    assert str(info.value).startswith(f"{path}:4:2:")
    assert ".Q." in str(info.value)  # the excerpt with a caret


def test_color_of() -> None:
    m = parse_map(DEFAULT_MAP_TEXT)
    assert m.color_of("green") == 1
    with pytest.raises(ValueError, match="expected one of"):
        m.color_of("blue")


def test_start_cell_optional_only_when_asked() -> None:
    from ldlf.rl.envs.maps import MapError, parse_map
    from ldlf.rl.envs.sapientino import SapientinoCase

    m = parse_map("r = red\n---\n..r\n", require_start=False)
    assert m.start is None
    with pytest.raises(MapError, match="expected a start cell"):
        parse_map("r = red\n---\n..r\n")
    with pytest.raises(ValueError, match="expected a map with a start cell"):
        SapientinoCase(m)


def test_a_map_that_is_not_utf8_is_a_located_map_error(tmp_path: Path) -> None:
    path = tmp_path / "latin1.txt"
    path.write_bytes(b"r = red\n---\nS.r\n" + b"r\xe9d.\n")
    with pytest.raises(MapError) as info:
        load_map(path)
    err = info.value
    assert (err.filename, err.line, err.column) == (str(path), 4, 2)
    assert err.message.startswith("expected UTF-8 text, found the byte 0xe9")


def test_a_byte_order_mark_is_dropped(tmp_path: Path) -> None:
    path = tmp_path / "bom.txt"
    path.write_bytes(b"\xef\xbb\xbfr = red\n---\nS.r\n")
    assert load_map(path).colors == ("red",)
    assert parse_map("\ufeffr = red\n---\nS.r\n").colors == ("red",)


def test_map_lines_are_counted_like_the_parser(tmp_path: Path) -> None:
    # a form feed or U+2028 inside a line does not start a new one: U+2028 is a bad cell
    with pytest.raises(MapError) as info:
        parse_map("r = red\x0c\n---\nS.r\u2028\n.Q.\n")
    assert (info.value.line, info.value.column) == (3, 4)
