"""Map loaders: MovingAI .map/.scen and ASCII layouts, orientation, round trips, errors."""

from __future__ import annotations

import math
import re
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from worlds.errors import AisleError, MapError
from worlds.grid import OccupancyGrid
from worlds.mapfiles import (
    ScenarioEntry,
    load_ascii,
    load_map,
    load_movingai,
    load_scen,
    to_movingai_text,
)

DATA = Path(__file__).parent / "data"

#: name -> (width, height, blocked cells), the blocked count taken from the files by hand.
WAREHOUSE_MAPS = {
    "warehouse-10-20-10-2-1.map": (161, 63, 4444),
    "warehouse-10-20-10-2-2.map": (170, 84, 4504),
    "warehouse-20-40-10-2-1.map": (321, 123, 16884),
    "warehouse-20-40-10-2-2.map": (340, 164, 17004),
}

#: scenario file -> (map, number of entries, first entry, last entry)
WAREHOUSE_SCENS = {
    "warehouse-10-20-10-2-1-random-1.scen": (
        "warehouse-10-20-10-2-1.map",
        1000,
        ScenarioEntry(40, "warehouse-10-20-10-2-1.map", 161, 63, (143, 57), (10, 16), 160.52691193),
        ScenarioEntry(13, "warehouse-10-20-10-2-1.map", 161, 63, (139, 1), (139, 53), 52.0),
    ),
    "warehouse-10-20-10-2-1-even-1.scen": (
        "warehouse-10-20-10-2-1.map",
        450,
        ScenarioEntry(23, "warehouse-10-20-10-2-1.map", 161, 63, (69, 39), (139, 11), 95.65685425),
        ScenarioEntry(16, "warehouse-10-20-10-2-1.map", 161, 63, (120, 1), (156, 42), 64.6984848),
    ),
    "warehouse-10-20-10-2-2-random-1.scen": (
        "warehouse-10-20-10-2-2.map",
        1000,
        ScenarioEntry(9, "warehouse-10-20-10-2-2.map", 170, 84, (151, 21), (145, 57), 38.48528137),
        ScenarioEntry(40, "warehouse-10-20-10-2-2.map", 170, 84, (2, 63), (162, 56), 162.89949493),
    ),
    "warehouse-20-40-10-2-1-random-1.scen": (
        "warehouse-20-40-10-2-1.map",
        1000,
        ScenarioEntry(38, "warehouse-20-40-10-2-1.map", 321, 123, (71, 70), (199, 94), 152.0),
        ScenarioEntry(7, "warehouse-20-40-10-2-1.map", 321, 123, (25, 46), (37, 70), 28.97056274),
    ),
    "warehouse-20-40-10-2-2-random-1.scen": (
        "warehouse-20-40-10-2-2.map",
        1000,
        ScenarioEntry(
            39, "warehouse-20-40-10-2-2.map", 340, 164, (61, 147), (103, 26), 158.89949493
        ),
        ScenarioEntry(
            20, "warehouse-20-40-10-2-2.map", 340, 164, (206, 159), (219, 90), 80.82842712
        ),
    ),
}


def write(path: Path, content: str | bytes) -> Path:
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_bytes(content.encode("utf-8"))
    return path


def file_rows(path: Path) -> list[str]:
    """The map rows of a MovingAI file, read without the loader (top row first)."""
    lines = path.read_bytes().decode("ascii").split("\n")
    assert lines[3] == "map"
    height = int(lines[1].split()[1])
    return lines[4 : 4 + height]


# --------------------------------------------------------------------------- real maps


@pytest.mark.parametrize("name", sorted(WAREHOUSE_MAPS))
def test_warehouse_map_size_and_counts(name: str) -> None:
    width, height, blocked = WAREHOUSE_MAPS[name]
    path = DATA / name
    grid = load_movingai(path)
    assert (grid.width, grid.height) == (width, height)
    assert grid.occupied.shape == (height, width)
    assert grid.name == name.removesuffix(".map")
    assert grid.resolution == 1.0
    rows = file_rows(path)
    counts = Counter("".join(rows))
    assert set(counts) == {".", "T"}
    assert counts["T"] == blocked
    assert counts["."] == width * height - blocked
    assert int(grid.occupied.sum()) == blocked
    assert int((~grid.occupied).sum()) == counts["."]


@pytest.mark.parametrize("name", sorted(WAREHOUSE_MAPS))
def test_warehouse_map_cells_match_the_file(name: str) -> None:
    path = DATA / name
    grid = load_movingai(path)
    rows = file_rows(path)
    top_first = np.array([[ch == "T" for ch in row] for row in rows])
    # File row r is iy = height - 1 - r; file column c is ix = c.
    for r in (0, 1, len(rows) // 2, len(rows) - 1):
        iy = grid.height - 1 - r
        assert grid.occupied[iy].tolist() == top_first[r].tolist()
    assert np.array_equal(grid.occupied, top_first[::-1])


@pytest.mark.parametrize("name", sorted(WAREHOUSE_MAPS))
def test_warehouse_map_round_trip_text(name: str) -> None:
    path = DATA / name
    # The writer uses '@' for every blocked cell; otherwise the text is the file's own.
    expected = path.read_text(encoding="ascii").replace("T", "@")
    assert to_movingai_text(load_movingai(path)) == expected
    assert to_movingai_text(load_map(path)) == expected


@pytest.mark.parametrize("scen", sorted(WAREHOUSE_SCENS))
def test_warehouse_scenarios(scen: str) -> None:
    map_name, count, first, last = WAREHOUSE_SCENS[scen]
    entries = load_scen(DATA / scen)
    assert len(entries) == count
    assert entries[0] == first
    assert entries[-1] == last
    grid = load_movingai(DATA / map_name)
    for e in entries:
        assert e.map_name == map_name
        assert (e.width, e.height) == (grid.width, grid.height)
        # Scenario coordinates count from the top-left like the map rows.
        assert grid.is_free(grid.from_top_left(*e.start)), e
        assert grid.is_free(grid.from_top_left(*e.goal)), e
        # MovingAI buckets are floor(optimal / 4); the length is at least the octile distance.
        assert e.bucket == math.floor(e.optimal_length / 4)
        dx, dy = abs(e.start[0] - e.goal[0]), abs(e.start[1] - e.goal[1])
        octile = max(dx, dy) + (math.sqrt(2) - 1) * min(dx, dy)
        assert e.optimal_length >= octile - 1e-6


def test_scen_line_count_matches_the_file() -> None:
    for scen in WAREHOUSE_SCENS:
        lines = (DATA / scen).read_text(encoding="ascii").splitlines()
        data_lines = [ln for ln in lines if ln and not ln.startswith("version")]
        assert len(load_scen(DATA / scen)) == len(data_lines)
        assert all(len(ln.split("\t")) == 9 for ln in data_lines)


# --------------------------------------------------------------------------- small files


def test_movingai_orientation(tmp_path: Path) -> None:
    path = write(
        tmp_path / "tiny.map",
        "type octile\nheight 3\nwidth 4\nmap\n@...\n..T.\n...W\n",
    )
    g = load_movingai(path, resolution=0.25)
    assert (g.width, g.height, g.resolution, g.name) == (4, 3, 0.25, "tiny")
    # The top row of the file is iy = height - 1.
    assert g.occupied.tolist() == [
        [False, False, False, True],  # iy = 0: last file row "...W"
        [False, False, True, False],  # iy = 1: "..T."
        [True, False, False, False],  # iy = 2: first file row "@..."
    ]
    assert not g.is_free((0, 2))
    assert not g.is_free((2, 1))
    assert not g.is_free((3, 0))
    assert g.is_free((0, 0))
    assert g.is_free((3, 2))
    assert g.from_top_left(0, 0) == (0, 2)
    assert not g.is_free(g.from_top_left(0, 0))
    assert not g.is_free(g.from_top_left(3, 2))


def test_movingai_terrain_letters(tmp_path: Path) -> None:
    path = write(tmp_path / "t.map", "type octile\nheight 1\nwidth 7\nmap\n.GS@OTW\n")
    assert load_movingai(path).occupied.tolist() == [[False] * 3 + [True] * 4]


def test_movingai_crlf_and_trailing_blank_lines(tmp_path: Path) -> None:
    crlf = write(tmp_path / "crlf.map", "type octile\r\nheight 2\r\nwidth 2\r\nmap\r\n.@\r\n..\r\n")
    assert load_movingai(crlf).occupied.tolist() == [[False, False], [False, True]]
    trailing = write(tmp_path / "trail.map", "type octile\nheight 2\nwidth 2\nmap\n.@\n..\n\n\n")
    assert load_movingai(trailing).occupied.tolist() == [[False, False], [False, True]]


def test_ascii_loader(tmp_path: Path) -> None:
    path = write(tmp_path / "layout.txt", "#..@\n.#..\n....\n")
    g = load_ascii(path, resolution=0.5)
    assert (g.width, g.height, g.resolution, g.name) == (4, 3, 0.5, "layout")
    assert g.occupied.tolist() == [
        [False, False, False, False],
        [False, True, False, False],
        [True, False, False, True],
    ]
    assert load_map(path).occupied.tolist() == g.occupied.tolist()


def test_ascii_loader_ignores_trailing_whitespace_and_blank_lines(tmp_path: Path) -> None:
    path = write(tmp_path / "ws.txt", "#.  \r\n..\t\n\n   \n")
    assert load_ascii(path).occupied.tolist() == [[False, False], [True, False]]


def test_load_map_dispatches_on_the_header(tmp_path: Path) -> None:
    movingai = write(tmp_path / "m.map", "type octile\nheight 1\nwidth 2\nmap\nT.\n")
    ascii_map = write(tmp_path / "a.txt", "#.\n")
    assert load_map(movingai, resolution=2.0).occupied.tolist() == [[True, False]]
    assert load_map(movingai, resolution=2.0).resolution == 2.0
    assert load_map(ascii_map).occupied.tolist() == [[True, False]]
    # 'T' is a MovingAI letter only.
    with pytest.raises(MapError):
        load_map(write(tmp_path / "b.txt", "T.\n"))


def test_to_movingai_text_exact() -> None:
    occ = np.array([[True, False, False], [False, False, True]])  # iy = 0, iy = 1
    text = to_movingai_text(OccupancyGrid(occ))
    assert text == "type octile\nheight 2\nwidth 3\nmap\n..@\n@..\n"


@settings(derandomize=True, max_examples=60, deadline=None)
@given(
    h=st.integers(1, 12),
    w=st.integers(1, 12),
    bits=st.lists(st.booleans(), min_size=144, max_size=144),
)
def test_movingai_round_trip(h: int, w: int, bits: list[bool]) -> None:
    occ = np.array(bits[: h * w]).reshape(h, w)
    grid = OccupancyGrid(occ)
    text = to_movingai_text(grid)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "rt.map"
        path.write_text(text, encoding="utf-8")
        back = load_movingai(path)
        assert back.occupied.tolist() == occ.tolist()
        assert load_map(path).occupied.tolist() == occ.tolist()
        assert to_movingai_text(back) == text


def test_load_scen_parses_entries(tmp_path: Path) -> None:
    path = write(
        tmp_path / "s.scen",
        "version 1\n"
        "0\tm.map\t8\t4\t1\t2\t3\t0\t2.82842712\n"
        "\n"
        "3\tmy map.map\t8\t4\t7\t3\t0\t0\t12.5\n",
    )
    assert load_scen(path) == [
        ScenarioEntry(0, "m.map", 8, 4, (1, 2), (3, 0), 2.82842712),
        ScenarioEntry(3, "my map.map", 8, 4, (7, 3), (0, 0), 12.5),
    ]
    spaces = write(tmp_path / "sp.scen", "1 m.map 8 4 1 2 3 0 4.0\n")
    assert load_scen(spaces) == [ScenarioEntry(1, "m.map", 8, 4, (1, 2), (3, 0), 4.0)]


# --------------------------------------------------------------------------- errors


LOADERS = {
    "load_movingai": load_movingai,
    "load_ascii": load_ascii,
    "load_map": load_map,
    "load_scen": load_scen,
}


def map_error(loader, path: Path) -> str:
    with pytest.raises(MapError) as info:
        loader(path)
    assert isinstance(info.value, AisleError)
    message = str(info.value)
    assert "\n" not in message
    return message


def names_line(message: str, path: Path, line: int) -> bool:
    return message.startswith(f"{path}:{line}: ")


@pytest.mark.parametrize("loader", sorted(LOADERS))
def test_missing_file(tmp_path: Path, loader: str) -> None:
    path = tmp_path / "nope.map"
    message = map_error(LOADERS[loader], path)
    assert message.startswith(f"{path}: ")
    assert "no such" in message


@pytest.mark.parametrize("loader", sorted(LOADERS))
def test_directory(tmp_path: Path, loader: str) -> None:
    message = map_error(LOADERS[loader], tmp_path)
    assert message.startswith(f"{tmp_path}: ")
    assert "directory" in message


@pytest.mark.parametrize(
    ("loader", "content", "line"),
    [
        ("load_movingai", b"type octile\nheight 1\nwidth 2\nmap\n.\xff\n", 5),
        ("load_map", b"type octile\nheight 1\nwidth 2\nmap\n.\xff\n", 5),
        ("load_ascii", b"..\n..\n\x89PNG\x00\x00\n", 3),
        ("load_map", b"\x89PNG\r\n\x1a\n\x00\x00", 1),
        ("load_scen", b"version 1\n0\tm.map\t2\t2\t0\t0\t1\t1\t1.41\n\xfe\xff\n", 3),
    ],
    ids=["movingai-row", "map-row", "ascii-row", "map-png-header", "scen-line"],
)
def test_non_utf8_file_names_file_and_line(
    tmp_path: Path, loader: str, content: bytes, line: int
) -> None:
    path = write(tmp_path / "binary.map", content)
    message = map_error(LOADERS[loader], path)
    assert names_line(message, path, line), message


@pytest.mark.parametrize(
    ("text", "line", "fragment"),
    [
        ("height 1\nwidth 1\nmap\n.\n", 1, "type"),
        ("octile\nheight 1\nwidth 1\nmap\n.\n", 1, "type"),
        ("type octile\n", 2, "height"),
        ("type octile\nwidth 1\nheight 1\nmap\n.\n", 2, "height"),
        ("type octile\nheight one\nwidth 1\nmap\n.\n", 2, "'one'"),
        ("type octile\nheight 0\nwidth 1\nmap\n", 2, "at least 1"),
        ("type octile\nheight -2\nwidth 1\nmap\n", 2, "at least 1"),
        ("type octile\nheight 1 2\nwidth 1\nmap\n.\n", 2, "height"),
        ("type octile\nheight 1\n", 3, "width"),
        ("type octile\nheight 1\nwidth x\nmap\n.\n", 3, "'x'"),
        ("type octile\nheight 1\nwidth 0\nmap\n", 3, "at least 1"),
        ("type octile\nheight 1\nwidth 1\n", 4, "map"),
        ("type octile\nheight 1\nwidth 1\nmaps\n.\n", 4, "map"),
    ],
)
def test_bad_movingai_header(tmp_path: Path, text: str, line: int, fragment: str) -> None:
    path = write(tmp_path / "bad.map", text)
    message = map_error(load_movingai, path)
    assert names_line(message, path, line), message
    assert fragment in message


def test_wrong_width(tmp_path: Path) -> None:
    path = write(tmp_path / "w.map", "type octile\nheight 2\nwidth 3\nmap\n..\n..\n")
    message = map_error(load_movingai, path)
    assert names_line(message, path, 5), message
    assert "width 3" in message


def test_wrong_height_too_few_rows(tmp_path: Path) -> None:
    path = write(tmp_path / "h.map", "type octile\nheight 3\nwidth 2\nmap\n..\n..\n")
    message = map_error(load_movingai, path)
    assert "height 3" in message
    assert re.match(rf"{re.escape(str(path))}:\d+: ", message), message


def test_wrong_height_too_many_rows(tmp_path: Path) -> None:
    # The header says 2 rows, the file has 3: the third row must not be dropped silently.
    path = write(tmp_path / "h.map", "type octile\nheight 2\nwidth 2\nmap\n..\n..\n@@\n")
    message = map_error(load_movingai, path)
    assert names_line(message, path, 7), message


@pytest.mark.parametrize(
    ("loader", "text", "line", "fragment"),
    [
        ("load_movingai", "type octile\nheight 3\nwidth 3\nmap\n...\n..\n...\n", 6, "2 cells"),
        ("load_movingai", "type octile\nheight 3\nwidth 3\nmap\n...\n...\n....\n", 7, "4 cells"),
        ("load_ascii", "...\n...\n.\n", 3, "1 cells"),
        ("load_ascii", "..\n\n..\n", 2, "0 cells"),
        ("load_map", "#..\n#...\n", 2, "4 cells"),
    ],
)
def test_ragged_rows(tmp_path: Path, loader: str, text: str, line: int, fragment: str) -> None:
    path = write(tmp_path / "ragged.map", text)
    message = map_error(LOADERS[loader], path)
    assert names_line(message, path, line), message
    assert fragment in message


@pytest.mark.parametrize(
    ("loader", "text", "line", "fragment"),
    [
        ("load_movingai", "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", 6, "'x' in column 1"),
        ("load_movingai", "type octile\nheight 1\nwidth 3\nmap\n.. \n", 5, "' ' in column 2"),
        ("load_movingai", "type octile\nheight 1\nwidth 2\nmap\n.#\n", 5, "'#' in column 1"),
        ("load_ascii", "...\n..T\n", 2, "'T' in column 2"),
        ("load_ascii", "?..\n", 1, "'?' in column 0"),
        ("load_map", "..\n.\u00e9\n", 2, "'\u00e9' in column 1"),
    ],
)
def test_unknown_characters(
    tmp_path: Path, loader: str, text: str, line: int, fragment: str
) -> None:
    path = write(tmp_path / "chars.map", text)
    message = map_error(LOADERS[loader], path)
    assert names_line(message, path, line), message
    assert fragment in message


@pytest.mark.parametrize("loader", ["load_movingai", "load_ascii", "load_map"])
@pytest.mark.parametrize("text", ["", "\n", "\n\n  \n"])
def test_empty_map_file(tmp_path: Path, loader: str, text: str) -> None:
    path = write(tmp_path / "empty.map", text)
    message = map_error(LOADERS[loader], path)
    assert names_line(message, path, 1), message


@pytest.mark.parametrize(
    ("text", "line", "fragment"),
    [
        ("version 1\n0\tm.map\t8\t4\t1\t2\t3\t0\n", 2, "got 8"),
        ("version 1\n0\tm.map\t8\t4\t1\t2\t3\t0\t1.0\t9\n", 2, "got 10"),
        ("0\tm.map\t8\t4\t1\t2\t3\t0\t1.0\n0\tm.map\t8\t4\t1\tb\t3\t0\t1.0\n", 2, "malformed"),
        ("version 1\n\n0\tm.map\t8\t4\t1.5\t2\t3\t0\t1.0\n", 3, "malformed"),
        ("version 1\nx\tm.map\t8\t4\t1\t2\t3\t0\t1.0\n", 2, "malformed"),
        ("version 1\n0\tm.map\t8\t4\t1\t2\t3\t0\tfar\n", 2, "malformed"),
        ("version 1\n0 m.map 8 4\n", 2, "got 4"),
    ],
)
def test_malformed_scen_line(tmp_path: Path, text: str, line: int, fragment: str) -> None:
    path = write(tmp_path / "bad.scen", text)
    message = map_error(load_scen, path)
    assert names_line(message, path, line), message
    assert fragment in message
