"""The journal ``rows.jsonl``: a row appended, flushed and synced as each episode ends, so a
sweep stopped by Ctrl-C or SIGKILL keeps every finished row; read back, the last row of an
id wins and a torn last line is skipped."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import IO, Any

#: One episode's row (as :data:`runner.sweep.rows.Row`); this module imports nothing of the
#: episode loop, so the analysis reads journals through it.
Row = dict[str, Any]

JOURNAL_NAME = "rows.jsonl"


class Journal:
    """``with Journal(path) as j: j.append(row)``: rows appended to the file, each synced."""

    def __init__(self, path: Path) -> None:
        """Nothing opened yet."""
        self.path = path
        self._file: IO[str] | None = None

    def __enter__(self) -> Journal:
        """Open the file for appending (made if missing)."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "a", encoding="utf-8")
        return self

    def append(self, row: Row) -> None:
        """Write one row as a line and make it durable before returning."""
        assert self._file is not None
        self._file.write(json.dumps(row, allow_nan=False, default=str) + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())

    def __exit__(self, *exc: object) -> None:
        """Close the file."""
        if self._file is not None:
            self._file.close()
            self._file = None


def read_rows(path: Path) -> dict[str, Row]:
    """Every row of the journal by id, the last of an id winning; lines that do not parse
    (the torn end of a killed sweep's write) are skipped."""
    rows: dict[str, Row] = {}
    if not path.exists():
        return rows
    with open(path, encoding="utf-8") as f:
        for line in f:
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(row, dict) and isinstance(row.get("id"), str):
                rows.pop(row["id"], None)
                rows[row["id"]] = row
    return rows
