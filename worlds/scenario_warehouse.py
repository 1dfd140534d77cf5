"""Reading the ``warehouse:`` generator block of a scenario file, and running the generator.

Every count and length is bounded (see :mod:`worlds.limits`), and the number of shelf units is
checked before any is made, so no setting asks the generator for more than the world holds.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from worlds.limits import (
    MAX_BLOCKS,
    MAX_OBSTACLES,
    MAX_ROWS_PER_BLOCK,
    MAX_SEED,
    MAX_SHELVES_PER_ROW,
    MAX_STATIONS_PER_KIND,
    MAX_WAREHOUSE_LENGTH_M,
    MIN_SIZE_M,
)
from worlds.scenario import STATION_KINDS, ShelfSize, WallSpec, WarehouseSpec
from worlds.scenario_fields import Bound, Fields
from worlds.scenario_shapes import HEIGHT, parse_point
from worlds.warehouse import generate_warehouse, warehouse_extent
from worlds.yaml_lines import KeyPath

if TYPE_CHECKING:
    from worlds.scenario import Floor, StaticObstacle, Station

_KEYS = (
    "blocks", "rows_per_block", "shelves_per_row", "shelf", "aisle", "cross_aisle",
    "origin", "walls", "stations", "seed",
)  # fmt: skip
#: A length of the layout: shelf length and depth, aisle widths, wall thickness.
_LENGTH = Bound(MIN_SIZE_M, MAX_WAREHOUSE_LENGTH_M)
_COUNTS = {"rows_per_block": MAX_ROWS_PER_BLOCK, "shelves_per_row": MAX_SHELVES_PER_ROW}


def parse_warehouse(
    f: Fields, value: object, floor: Floor, seed: int
) -> tuple[list[StaticObstacle], list[Station]]:
    """What the ``warehouse:`` block generates, or nothing if it does not fit the floor."""
    p: KeyPath = ("warehouse",)
    spec = _spec(f, value)
    if spec is None or not _fits(f, spec, floor):
        return [], []
    try:
        obs, sts = generate_warehouse(spec, floor, spec.seed if spec.seed is not None else seed)
    except ValueError as exc:
        f.add(p, str(exc))
        return [], []
    return list(obs), list(sts)


def _fits(f: Fields, spec: WarehouseSpec, floor: Floor) -> bool:
    """Whether the layout can be generated: few enough units, inside the walls and floor."""
    p: KeyPath = ("warehouse",)
    units = spec.blocks[0] * spec.blocks[1] * spec.rows_per_block * spec.shelves_per_row
    if units > MAX_OBSTACLES:
        f.add(p, f"the layout has {units:,} shelf units; at most {MAX_OBSTACLES:,} are supported")
        return False
    wall = spec.walls.thickness if spec.walls is not None else 0.0
    inside = [i for i in (0, 1) if spec.origin[i] < wall]
    for i in inside:
        f.add((*p, "origin", i), f"must be >= {wall:g} (inside the walls), got {spec.origin[i]:g}")
    if inside:
        return False
    extent = warehouse_extent(spec)
    if extent[0] > floor.size[0] or extent[1] > floor.size[1]:
        f.add(
            p,
            f"the layout reaches ({extent[0]:.2f}, {extent[1]:.2f}) m, beyond the floor "
            f"{floor.size[0]:g} x {floor.size[1]:g} m",
        )
        return False
    return True


def _spec(f: Fields, value: object) -> WarehouseSpec | None:
    """The generator settings of the ``warehouse:`` block; None if any is wrong."""
    p: KeyPath = ("warehouse",)
    m = f.mapping(p, value, _KEYS)
    if m is None:
        return None
    before = len(f.problems)
    kw: dict[str, object] = {}
    if "blocks" in m:
        kw["blocks"] = _blocks(f, (*p, "blocks"), m["blocks"])
    for key, hi in _COUNTS.items():
        if key in m:
            kw[key] = f.integer((*p, key), m[key], 1, hi)
    for key in ("aisle", "cross_aisle"):
        if key in m:
            kw[key] = f.number((*p, key), m[key], _LENGTH.low, _LENGTH.high)
    if "origin" in m:
        kw["origin"] = parse_point(f, (*p, "origin"), m["origin"])
    if "seed" in m:
        kw["seed"] = f.integer((*p, "seed"), m["seed"], 0, MAX_SEED)
    if "shelf" in m:
        dims = _sizes(f, (*p, "shelf"), m["shelf"], {"length": _LENGTH, "depth": _LENGTH})
        kw["shelf"] = None if dims is None else ShelfSize(**dims)
    if "walls" in m:
        kw["walls"] = _walls(f, (*p, "walls"), m["walls"])
    if "stations" in m:
        kw["stations"] = _station_counts(f, (*p, "stations"), m["stations"])
    if len(f.problems) > before or any(v is None for k, v in kw.items() if k != "walls"):
        return None
    return WarehouseSpec(**kw)  # type: ignore[arg-type]


def _blocks(f: Fields, path: KeyPath, value: object) -> tuple[int, int] | None:
    """The warehouse's ``[columns, rows]`` of shelf blocks."""
    items = f.sequence(path, value)
    if items is None:
        return None
    if len(items) != 2:
        f.add(path, f"expected [columns, rows], got {len(items)} numbers")
        return None
    b = [f.integer((*path, i), v, 1, MAX_BLOCKS) for i, v in enumerate(items)]
    if b[0] is None or b[1] is None:
        return None
    return (b[0], b[1])


def _sizes(
    f: Fields, path: KeyPath, value: object, lengths: dict[str, Bound]
) -> dict[str, float] | None:
    """A mapping of the keys of ``lengths`` and ``height`` to sizes in metres, each optional."""
    bounds = {**lengths, "height": HEIGHT}
    m = f.mapping(path, value, tuple(bounds))
    if m is None:
        return None
    dims = {k: f.number((*path, k), m[k], b.low, b.high) for k, b in bounds.items() if k in m}
    if None in dims.values():
        return None
    return {k: v for k, v in dims.items() if v is not None}


def _walls(f: Fields, path: KeyPath, value: object) -> WallSpec | None:
    """The warehouse's fence: true, false (None, no walls) or its thickness and height."""
    if value is False:
        return None
    if value is True:
        return WallSpec()
    dims = _sizes(f, path, value, {"thickness": _LENGTH})
    return None if dims is None else WallSpec(**dims)


def _station_counts(f: Fields, path: KeyPath, value: object) -> dict[str, int] | None:
    """How many stations of each kind the warehouse generator places."""
    m = f.mapping(path, value, STATION_KINDS)
    if m is None:
        return None
    counts = {k: f.integer((*path, k), v, 0, MAX_STATIONS_PER_KIND) for k, v in m.items()}
    return {k: v for k, v in counts.items() if v is not None}
