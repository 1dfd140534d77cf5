"""A sweep's rows read back from its folder alone: ``results.parquet``, or the journal
``rows.jsonl`` when it is newer (a sweep killed before it wrote its results).

The column layout is the sweep's (docs/sweeps.md): ``id``, ``scenario``, one column per
grid key, then ``seed`` and the results; so the grid keys are the columns between
``scenario`` and ``seed``. The journal is read by runner.sweep.journal, which imports
nothing of the episode loop; the results file's name is checked against runner.sweep's by
a test (runner.sweep.results reaches the episode loop, which the analysis does not import).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from runner.sweep.journal import JOURNAL_NAME, read_rows
from worlds.errors import AisleError

RESULTS_NAME = "results.parquet"

Row = dict[str, Any]


class SweepResultsError(AisleError):
    """A folder with no sweep results to read."""


@dataclass(frozen=True)
class SweepTable:
    """A sweep's rows (one per episode), its grid keys and the file they were read from."""

    folder: Path
    source: Path
    grid_keys: tuple[str, ...]
    rows: tuple[Row, ...]


def grid_keys_of(names: list[str]) -> tuple[str, ...]:
    """The grid keys of a row's column names: those between ``scenario`` and ``seed``."""
    if "scenario" not in names or "seed" not in names:
        return ()
    return tuple(names[names.index("scenario") + 1 : names.index("seed")])


def _sort_key(value: object) -> tuple[int, float, str]:
    """Numbers before text, numbers by value, the rest by their JSON."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return (0, float(value), "")
    return (1, 0.0, value if isinstance(value, str) else json.dumps(value, default=str))


def _from_journal(folder: Path, path: Path) -> SweepTable:
    """The journal as a table, in the order of scenario, grid values and seed (the journal
    holds rows in the order episodes ended)."""
    rows = list(read_rows(path).values())
    keys = grid_keys_of(list(rows[0])) if rows else ()
    order = ("scenario", *keys, "seed")
    rows.sort(key=lambda r: [_sort_key(r.get(k)) for k in order])
    return SweepTable(folder, path, keys, tuple(rows))


def _from_parquet(folder: Path, path: Path) -> SweepTable:
    """results.parquet as a table, in the sweep's order."""
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException) as exc:
        raise SweepResultsError(f"--report {folder}: cannot read {path.name} ({exc})") from None
    return SweepTable(folder, path, grid_keys_of(table.schema.names), tuple(table.to_pylist()))


def read_sweep(folder: Path) -> SweepTable:
    """A sweep folder's rows: results.parquet, or rows.jsonl when that is newer or alone;
    a SweepResultsError when the folder holds neither."""
    if not folder.is_dir():
        raise SweepResultsError(f"--report {folder}: no such folder")
    parquet, journal = folder / RESULTS_NAME, folder / JOURNAL_NAME
    if parquet.is_file() and (
        not journal.is_file() or journal.stat().st_mtime <= parquet.stat().st_mtime
    ):
        return _from_parquet(folder, parquet)
    if journal.is_file():
        return _from_journal(folder, journal)
    raise SweepResultsError(
        f"--report {folder}: no {RESULTS_NAME} or {JOURNAL_NAME} here (not a sweep's --out folder)"
    )
