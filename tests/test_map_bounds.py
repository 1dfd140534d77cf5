"""Numbers in map files: MovingAI headers, layout sizes and .scen columns are bounded, and a
bad one is one MapError naming the file and line (one line and exit 2 from `aisle plan`)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

import worlds.mapfiles
from aisle.cli import main
from worlds.errors import MapError
from worlds.limits import MAX_GRID_CELLS
from worlds.mapfiles import load_ascii, load_map, load_scen

HUGE = ("1e308", "nan", "inf", "-inf", "-1", "0", "1.5", "99999999999", "-1e308")


def _header(height: str, width: str) -> str:
    """A MovingAI map of one free cell under the given header numbers."""
    return f"type octile\nheight {height}\nwidth {width}\nmap\n.\n"


@pytest.mark.parametrize("text", HUGE)
def test_header_numbers_out_of_range(tmp_path, text):
    for height, width, line in ((text, "1", 2), ("1", text, 3)):
        path = tmp_path / "m.map"
        path.write_text(_header(height, width))
        with pytest.raises(MapError, match=rf"^{path}:{line}: '(height|width)' must be") as info:
            load_map(path)
        assert "\n" not in str(info.value)


def test_a_header_of_too_many_cells_is_refused_before_the_rows(tmp_path):
    path = tmp_path / "big.map"
    path.write_text(_header("10000", "10000"))
    with pytest.raises(MapError, match=rf"^{path}:3: 10000 x 10000 makes 100,000,000 cells"):
        load_map(path)


def test_a_layout_of_too_many_cells(tmp_path, monkeypatch):
    path = tmp_path / "layout.txt"
    path.write_text("....\n....\n....\n")
    assert load_ascii(path).occupied.shape == (3, 4)
    monkeypatch.setattr(worlds.mapfiles, "MAX_GRID_CELLS", 11)
    with pytest.raises(MapError, match=rf"^{path}:1: 4 x 3 makes 12 cells; at most 11$"):
        load_ascii(path)


@pytest.mark.parametrize(
    ("columns", "fragment"),
    [
        ("0 m.map 8 4 1 2 3 0 nan", "optimal length must be 0..45.2548, got nan"),
        ("0 m.map 8 4 1 2 3 0 inf", "optimal length must be"),
        ("0 m.map 8 4 1 2 3 0 1e308", "optimal length must be"),
        ("0 m.map 8 4 1 2 3 0 -1", "optimal length must be"),
        ("0 m.map 8 4 8 2 3 0 1.0", "start 8,2 is off the 8 x 4 map"),
        ("0 m.map 8 4 1 2 3 -1 1.0", "goal 3,-1 is off the 8 x 4 map"),
        ("-1 m.map 8 4 1 2 3 0 1.0", "bucket must be >= 0, got -1"),
        ("0 m.map 0 4 0 0 0 0 1.0", "a 0 x 4 map; it must have 1..40,000,000 cells"),
        (f"0 m.map {MAX_GRID_CELLS} 2 1 1 1 1 1.0", "it must have 1..40,000,000 cells"),
    ],
)
def test_scen_numbers_out_of_range(tmp_path, columns, fragment):
    path = tmp_path / "m.scen"
    path.write_text(f"version 1\n{columns}\n")
    with pytest.raises(MapError, match=rf"^{path}:2: ") as info:
        load_scen(path)
    assert fragment in str(info.value)


@given(st.one_of(st.integers(-(2**70), 2**70), st.floats()).map(str))
def test_any_header_number_loads_or_is_one_map_error(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("maps") / "m.map"
    path.write_text(_header(text, "1"))
    try:
        grid = load_map(path)
    except MapError as exc:
        assert str(exc).startswith(f"{path}:") and "\n" not in str(exc)
    else:
        assert text == "1" and grid.occupied.shape == (1, 1)


@pytest.mark.parametrize("text", ["1e308", "99999999999"])
def test_plan_on_a_map_with_a_huge_header_is_one_line(tmp_path, capsys, text):
    path = tmp_path / "huge.map"
    path.write_text(_header(text, "1"))
    assert main(["plan", str(path), "--start", "0,0", "--goal", "0,0"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert len(err.splitlines()) == 1 and err.startswith(f"aisle: error: {path}:2: 'height'")
