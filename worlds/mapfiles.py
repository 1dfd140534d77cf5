"""Loaders for grid map files: MovingAI ``.map``/``.scen`` and plain ASCII layouts.

Both formats count rows from the top; the loaded grid flips them so that y points up (see
:mod:`worlds.grid`). Every problem raises :class:`MapError` naming the file and line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from worlds.errors import MapError
from worlds.grid import OccupancyGrid
from worlds.limits import MAX_GRID_CELLS

#: MovingAI terrain: '.', 'G' and 'S' are passable for a ground robot; '@', 'O', 'T', 'W' not.
MOVINGAI_FREE = frozenset(".GS")
MOVINGAI_BLOCKED = frozenset("@OTW")
#: Plain ASCII layouts: '.' free, '#' or '@' blocked.
ASCII_FREE = frozenset(".")
ASCII_BLOCKED = frozenset("#@")


@dataclass(frozen=True)
class ScenarioEntry:
    """One line of a MovingAI ``.scen`` file: a start/goal pair and its optimal length."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float


def _read_text(path: Path, kind: str = "map") -> list[str]:
    """The file's lines, split on newlines only; unreadable files raise MapError."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise MapError(f"{path}: no such {kind} file") from None
    except IsADirectoryError:
        raise MapError(f"{path}: is a directory, not a {kind} file") from None
    except OSError as exc:
        raise MapError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise MapError(
            f"{path}:{line}: not a text {kind} file (byte {exc.start} is not UTF-8)"
        ) from None
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return [line.rstrip("\r") for line in lines]


def _rows_to_grid(
    path: Path,
    rows: list[str],
    first_line: int,
    free: frozenset[str],
    blocked: frozenset[str],
    resolution: float,
) -> OccupancyGrid:
    width = len(rows[0])
    occ = np.zeros((len(rows), width), dtype=bool)
    for r, row in enumerate(rows):
        line_no = first_line + r
        if len(row) != width:
            raise MapError(
                f"{path}:{line_no}: row has {len(row)} cells, expected {width} like the first row"
            )
        for c, ch in enumerate(row):
            if ch in blocked:
                occ[r, c] = True
            elif ch not in free:
                allowed = "".join(sorted(free | blocked))
                raise MapError(
                    f"{path}:{line_no}: unknown cell {ch!r} in column {c} (allowed: {allowed})"
                )
    return OccupancyGrid(np.flipud(occ), resolution, name=path.stem)


def _header_int(path: Path, lines: list[str], index: int, key: str) -> int:
    if index >= len(lines):
        raise MapError(f"{path}:{index + 1}: missing '{key}' header line")
    parts = lines[index].split()
    if len(parts) != 2 or parts[0] != key:
        raise MapError(f"{path}:{index + 1}: expected '{key} N', got {lines[index]!r}")
    try:
        value = int(parts[1])
    except ValueError:
        line = index + 1
        raise MapError(f"{path}:{line}: '{key}' must be an integer, got {parts[1]!r}") from None
    if value < 1:
        raise MapError(f"{path}:{index + 1}: '{key}' must be at least 1, got {value}")
    if value > MAX_GRID_CELLS:
        raise MapError(
            f"{path}:{index + 1}: '{key}' must be at most {MAX_GRID_CELLS:,}, got {value}"
        )
    return value


def _check_cells(path: Path, line: int, height: int, width: int) -> None:
    """Refuse a map of more cells than one grid may hold."""
    if height * width > MAX_GRID_CELLS:
        raise MapError(
            f"{path}:{line}: {width} x {height} makes {height * width:,} cells; "
            f"at most {MAX_GRID_CELLS:,}"
        )


def load_movingai(path: str | Path, resolution: float = 1.0) -> OccupancyGrid:
    """Load a MovingAI ``.map`` file (``type octile`` header, then ``map`` and the rows)."""
    path = Path(path)
    lines = _read_text(path)
    if not lines or not lines[0].startswith("type"):
        raise MapError(f"{path}:1: expected a MovingAI header starting with 'type'")
    height = _header_int(path, lines, 1, "height")
    width = _header_int(path, lines, 2, "width")
    _check_cells(path, 3, height, width)
    if len(lines) < 4 or lines[3].strip() != "map":
        raise MapError(f"{path}:4: expected the line 'map'")
    rows = lines[4 : 4 + height]
    if len(rows) != height:
        raise MapError(
            f"{path}:{4 + len(rows) + 1}: header says height {height} but the file ends "
            f"after {len(rows)} rows"
        )
    for extra, line in enumerate(lines[4 + height :], start=5 + height):
        if line.strip():
            raise MapError(f"{path}:{extra}: more rows than the header's height {height}")
    if len(rows[0]) != width:
        raise MapError(f"{path}:5: header says width {width} but the row has {len(rows[0])} cells")
    return _rows_to_grid(path, rows, 5, MOVINGAI_FREE, MOVINGAI_BLOCKED, resolution)


def load_ascii(path: str | Path, resolution: float = 1.0) -> OccupancyGrid:
    """Load a plain ASCII layout: one row per line, '.' free, '#' or '@' blocked."""
    path = Path(path)
    lines = [line.rstrip() for line in _read_text(path)]
    while lines and not lines[-1]:
        lines.pop()
    if not lines or not lines[0]:
        raise MapError(f"{path}:1: empty map file")
    _check_cells(path, 1, len(lines), len(lines[0]))
    return _rows_to_grid(path, lines, 1, ASCII_FREE, ASCII_BLOCKED, resolution)


def load_map(path: str | Path, resolution: float = 1.0) -> OccupancyGrid:
    """Load a MovingAI map or an ASCII layout, telling them apart by the 'type' header."""
    path = Path(path)
    lines = _read_text(path)
    if lines and lines[0].startswith("type"):
        return load_movingai(path, resolution)
    return load_ascii(path, resolution)


def load_scen(path: str | Path) -> list[ScenarioEntry]:
    """Read a MovingAI ``.scen`` file (the ``version`` header is optional)."""
    path = Path(path)
    entries: list[ScenarioEntry] = []
    for number, line in enumerate(_read_text(path, "scenario"), start=1):
        if not line.strip() or line.startswith("version"):
            continue
        entries.append(_scen_entry(f"{path}:{number}", line))
    return entries


def _scen_entry(where: str, line: str) -> ScenarioEntry:
    """One ``.scen`` line; every number whole where it should be, and within the map."""
    parts = line.split("\t") if "\t" in line else line.split()
    if len(parts) != 9:
        raise MapError(f"{where}: expected 9 columns, got {len(parts)}")
    try:
        b, w, h, sx, sy, gx, gy = (int(parts[i]) for i in (0, 2, 3, 4, 5, 6, 7))
        opt = float(parts[8])
    except ValueError:
        raise MapError(f"{where}: malformed number in {line!r}") from None
    if b < 0:
        raise MapError(f"{where}: bucket must be >= 0, got {b}")
    if min(w, h) < 1 or w * h > MAX_GRID_CELLS:
        raise MapError(f"{where}: a {w} x {h} map; it must have 1..{MAX_GRID_CELLS:,} cells")
    for what, (x, y) in (("start", (sx, sy)), ("goal", (gx, gy))):
        if not (0 <= x < w and 0 <= y < h):
            raise MapError(f"{where}: {what} {x},{y} is off the {w} x {h} map")
    # A path visits each cell at most once, each step at most a diagonal long.
    if not (math.isfinite(opt) and 0 <= opt <= w * h * math.sqrt(2)):
        raise MapError(
            f"{where}: optimal length must be 0..{w * h * math.sqrt(2):g}, got {parts[8]}"
        )
    return ScenarioEntry(b, parts[1], w, h, (sx, sy), (gx, gy), opt)


def to_movingai_text(grid: OccupancyGrid) -> str:
    """Render a grid in MovingAI ``.map`` format ('@' blocked, '.' free)."""
    rows = np.flipud(grid.occupied)
    body = "\n".join("".join("@" if b else "." for b in row) for row in rows)
    return f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap\n{body}\n"
