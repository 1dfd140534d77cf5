"""Shared helpers of the benchmark scripts: progress lines and timing without the collector."""

from __future__ import annotations

import gc
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path
from typing import TypeVar

T = TypeVar("T")


def progress(message: str) -> None:
    """Progress goes to stderr so stdout holds only the report."""
    print(f"[bench] {message}", file=sys.stderr, flush=True)


@contextmanager
def gc_paused() -> Iterator[None]:
    """Keep the cyclic collector out of timed regions, as timeit does."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def environment(packages: Sequence[str]) -> dict[str, str]:
    """Versions and machine, so numbers from different runs can be compared."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if "model name" in line)
    except (OSError, StopIteration):
        pass
    info = {"python": platform.python_version()}
    info.update({name: metadata.version(name) for name in packages})
    info.update({"cpu": cpu, "cpus": str(os.cpu_count())})
    return info


def save_json(path: Path | None, document: object) -> None:
    """Write a benchmark's figures as JSON when ``--json`` asked for it (folders are made)."""
    if path is None:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(document, indent=2) + "\n")
    progress(f"wrote {path}")


def grouped_lines(
    header: str, rows: Sequence[T], group: Callable[[T], object], line: Callable[[T], str]
) -> list[str]:
    """A report table: the header, a rule, then one line per row, with a blank line where
    ``group`` changes between neighbouring rows."""
    lines = [header, "-" * len(header)]
    last: object = None
    for k, row in enumerate(rows):
        if k and group(row) != last:
            lines.append("")
        last = group(row)
        lines.append(line(row))
    return lines


def time_it(fn: Callable[[], object], repeats: int, calls: int) -> tuple[float, float]:
    """Median and minimum milliseconds per call over ``repeats`` runs of ``calls`` calls."""
    fn()  # warm caches and lazy setup
    samples = []
    with gc_paused():
        for _ in range(repeats):
            start = time.perf_counter()
            for _ in range(calls):
                fn()
            samples.append((time.perf_counter() - start) / calls * 1e3)
    return statistics.median(samples), min(samples)
