"""``results.csv`` and ``results.parquet``, rewritten from the journal with pyarrow: one
typed table, so the CSV and the Parquet file hold the same columns and values."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import fields
from pathlib import Path
from types import UnionType
from typing import get_args

import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from planners.episode_metrics import FleetMetrics
from runner.sweep.rows import OUTCOME_COLUMNS, Row, columns

CSV_NAME = "results.csv"
PARQUET_NAME = "results.parquet"

_FIXED: dict[str, pa.DataType] = {
    "id": pa.string(),
    "scenario": pa.string(),
    "seed": pa.int64(),
    "status": pa.string(),
    "error": pa.string(),
    **dict.fromkeys(OUTCOME_COLUMNS, pa.int64()),
    "sim_time_s": pa.float64(),
    "wall_s": pa.float64(),
    "log": pa.string(),
}


def _fleet_type(annotation: object) -> pa.DataType:
    """The column type of a FleetMetrics field (its annotation, a string or a type)."""
    text = str(annotation)
    if isinstance(annotation, UnionType):
        text = " ".join(t.__name__ for t in get_args(annotation))
    return pa.int64() if text.startswith("int") else pa.float64()


def _fleet_types() -> dict[str, pa.DataType]:
    """Each fleet metric's column type: whole numbers as int64, the rest as float64."""
    return {f.name: _fleet_type(f.type) for f in fields(FleetMetrics)}


def _grid_column(values: list[object]) -> tuple[pa.DataType, list[object]]:
    """A grid key's column: its values' common type, or their JSON text when they mix types
    or are lists and mappings."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return pa.bool_(), values
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in present)
    if present and numbers and all(isinstance(v, int) for v in present):
        return pa.int64(), values
    if present and numbers:
        return pa.float64(), [None if v is None else float(v) for v in values]  # type: ignore[arg-type]
    if all(isinstance(v, str) for v in present):
        return pa.string(), values
    return pa.string(), [None if v is None else json.dumps(v) for v in values]


def results_table(rows: Sequence[Row], grid_keys: tuple[str, ...]) -> pa.Table:
    """The rows as one typed table, a column per grid key and per metric."""
    types = {**_FIXED, **_fleet_types()}
    arrays: dict[str, pa.Array] = {}
    for name in columns(grid_keys):
        values = [row.get(name) for row in rows]
        if name in grid_keys:
            kind, values = _grid_column(values)
        else:
            kind = types[name]
        arrays[name] = pa.array(values, type=kind)
    return pa.table(arrays)


def write_results(rows: Sequence[Row], grid_keys: tuple[str, ...], out_dir: Path) -> pa.Table:
    """Write results.csv and results.parquet (each to a temporary name first, then renamed,
    so a reader never sees half a file); return the table."""
    table = results_table(rows, grid_keys)
    csv_path, parquet_path = out_dir / CSV_NAME, out_dir / PARQUET_NAME
    pa_csv.write_csv(table, _temporary(csv_path))
    pq.write_table(table, _temporary(parquet_path))
    os.replace(_temporary(csv_path), csv_path)
    os.replace(_temporary(parquet_path), parquet_path)
    return table


def _temporary(path: Path) -> Path:
    """The name a results file is written under before it replaces the old one."""
    return path.with_name(path.name + ".tmp")
