"""Grid A* benchmark: ``astar-improved`` side by side with pyastar2d and a plain Python A*,
and the (cell, heading) planners beside ``astar-improved`` (solve time ratios, turn totals).

Run as ``python bench/astar.py [--repeats N] [--sizes 30,256,1024] [--json PATH]``. It measures
and prints (median solve time, expansions, expansions/s, path cost, ratio to pyastar2d), checks
that our cost equals the optimal octile cost of the plain Python A*, and reports the numba
compile cost and the peak memory of one 1024x1024 search, each from a fresh subprocess.
"""

from __future__ import annotations

import argparse
import heapq
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyastar2d
from timing import environment, gc_paused, progress, save_json
from turn_planners import (
    TurnRow,
    TurnTotals,
    render_rows,
    render_totals,
    time_turn_planners,
    turn_totals,
)

from planners.grid_search import warm_up
from planners.registry import make_planner
from worlds.grid import Cell, OccupancyGrid
from worlds.layouts import WarehouseGridSpec, random_grid, warehouse_grid

SQRT2 = math.sqrt(2.0)
OURS = "astar-improved"
PYASTAR = "pyastar2d"
PLAIN = "plain-python"
RANDOM_MAX_SIZE = 64
RANDOM_DENSITY = 0.2
RANDOM_BASE_SEED = 0
LARGE_CELLS = 256 * 256
MEMORY_SIZE = 1024
COST_TOL = 1e-6


@dataclass(frozen=True)
class Case:
    """One benchmark problem: a grid and a corner-to-corner query."""

    name: str
    grid: OccupancyGrid
    start: Cell
    goal: Cell
    seed: int | None = None

    @property
    def cells(self) -> int:
        """Number of grid cells."""
        return self.grid.width * self.grid.height


@dataclass
class Row:
    """One line of the results table: a peer's medians on one grid."""

    grid: str
    peer: str
    runs: int
    median_ms: float
    min_ms: float
    expansions: int | None
    expansions_per_s: float | None
    cost: float
    ratio_to_pyastar2d: float | None = None


@dataclass
class PyastarInfo:
    """What pyastar2d's own answer looks like, measured on the path it returns."""

    grid: str
    path_cells: int
    chebyshev_cost: int
    octile_length: float
    corner_cuts: int
    core_median_ms: float


@dataclass
class OptimalityCheck:
    """Our cost against the plain Python A* (same problem, optimal octile cost)."""

    grid: str
    ours: float
    plain_python: float
    abs_diff: float
    ok: bool


@dataclass
class CompileCost:
    """Numba JIT cost of ``warm_up()`` in a fresh process, cold and from the disk cache."""

    cold_import_s: float
    cold_warm_up_s: float
    cached_import_s: float
    cached_warm_up_s: float
    cache_files: int


@dataclass
class MemoryCost:
    """Peak-RSS growth of one search on a 1024x1024 warehouse, measured in a fresh process.

    ``peak_*`` is the process's own high-water mark (``VmHWM``), reset just before the search
    when ``peak_reset``. ``maxrss_*`` is ``ru_maxrss`` as reported: on Linux it also carries
    the parent's peak across fork and exec, which can hide the search entirely.
    """

    size: int
    warm_up_s: float
    peak_reset: bool
    peak_warm_mb: float
    peak_before_mb: float
    peak_after_mb: float
    search_mb: float
    maxrss_before_mb: float
    maxrss_after_mb: float
    expansions: int


@dataclass
class Report:
    """Everything the benchmark measured, as written to ``--json``."""

    environment: dict[str, str]
    grids: list[dict[str, Any]] = field(default_factory=list)
    rows: list[Row] = field(default_factory=list)
    pyastar2d: list[PyastarInfo] = field(default_factory=list)
    checks: list[OptimalityCheck] = field(default_factory=list)
    compile: CompileCost | None = None
    memory: MemoryCost | None = None
    turn_rows: list[TurnRow] = field(default_factory=list)
    turn_totals: list[TurnTotals] = field(default_factory=list)


# --------------------------------------------------------------------------- problems


def random_case(size: int, density: float, base_seed: int) -> Case:
    """The first seed from ``base_seed`` whose random grid joins the two corners."""
    start, goal = (0, 0), (size - 1, size - 1)
    for seed in range(base_seed, base_seed + 1000):
        grid = random_grid(size, size, density, np.random.default_rng(seed), (start, goal))
        if math.isfinite(python_astar(grid.occupied, start, goal).cost):
            return Case(f"random-{size}", grid, start, goal, seed)
    raise RuntimeError(f"no seed in [{base_seed}, {base_seed + 1000}) gives a solvable grid")


def build_cases(sizes: list[int]) -> list[Case]:
    """A random field for the small size, warehouses for the others; corner to corner."""
    cases = []
    for size in sizes:
        if size <= RANDOM_MAX_SIZE:
            cases.append(random_case(size, RANDOM_DENSITY, RANDOM_BASE_SEED))
        else:
            grid = warehouse_grid(WarehouseGridSpec(size, size))
            cases.append(Case(f"warehouse-{size}", grid, (0, 0), (size - 1, size - 1)))
    return cases


# --------------------------------------------------------------------------- plain Python A*


@dataclass(frozen=True)
class PlainResult:
    """Cost (inf when unreachable), closed-node count and path of the plain Python A*."""

    cost: float
    expansions: int
    path: list[Cell]


def python_astar(occupied: np.ndarray, start: Cell, goal: Cell) -> PlainResult:
    """Textbook heapq A*: 8-connected, no corner cutting, octile heuristic, lazy deletion.

    It solves exactly our problem (diagonal steps cost sqrt 2 and need both orthogonal
    neighbours free), so its cost is the optimal octile cost ours must match.
    """
    height, width = occupied.shape
    stride = width + 2
    n = (height + 2) * stride
    blocked = [True] * n
    for y, row in enumerate(occupied.tolist()):
        base = (y + 1) * stride + 1
        blocked[base : base + width] = row
    moves = (
        (1, 1.0, 0, 0),
        (-1, 1.0, 0, 0),
        (stride, 1.0, 0, 0),
        (-stride, 1.0, 0, 0),
        (stride + 1, SQRT2, 1, stride),
        (-stride + 1, SQRT2, 1, -stride),
        (stride - 1, SQRT2, -1, stride),
        (-stride - 1, SQRT2, -1, -stride),
    )
    gx, gy = goal
    src = (start[1] + 1) * stride + start[0] + 1
    dst = (gy + 1) * stride + gx + 1
    g = [math.inf] * n
    parent = [-1] * n
    closed = bytearray(n)
    g[src] = 0.0
    dx, dy = abs(start[0] - gx), abs(start[1] - gy)
    h0 = dx + dy + (SQRT2 - 2.0) * min(dx, dy)
    heap: list[tuple[float, float, int]] = [(h0, h0, src)]
    push, pop = heapq.heappush, heapq.heappop
    expansions = 0
    while heap:
        _, _, node = pop(heap)
        if closed[node]:
            continue
        closed[node] = 1
        expansions += 1
        if node == dst:
            break
        gn = g[node]
        for off, step, side_a, side_b in moves:
            nb = node + off
            if blocked[nb] or closed[nb]:
                continue
            if side_a and (blocked[node + side_a] or blocked[node + side_b]):
                continue
            cand = gn + step
            if cand >= g[nb]:
                continue
            g[nb] = cand
            parent[nb] = node
            ny, nx = divmod(nb, stride)
            dx, dy = abs(nx - 1 - gx), abs(ny - 1 - gy)
            h = dx + dy + (SQRT2 - 2.0) * (dx if dx < dy else dy)
            push(heap, (cand + h, h, nb))
    if not closed[dst]:
        return PlainResult(math.inf, expansions, [])
    path = []
    node = dst
    while node != -1:
        y, x = divmod(node, stride)
        path.append((x - 1, y - 1))
        node = parent[node]
    return PlainResult(g[dst], expansions, path[::-1])


# --------------------------------------------------------------------------- pyastar2d


def pyastar_weights(grid: OccupancyGrid) -> np.ndarray:
    """pyastar2d's input: float32 cost of entering a cell, 1 on free and inf on blocked."""
    return np.where(grid.occupied, np.inf, 1.0).astype(np.float32)


def octile_length(cells: np.ndarray) -> float:
    """Length of a cell path with unit orthogonal and sqrt 2 diagonal steps."""
    steps = np.abs(np.diff(cells.astype(np.int64), axis=0))
    diagonal = np.count_nonzero((steps[:, 0] == 1) & (steps[:, 1] == 1))
    return float(len(steps) - diagonal) + SQRT2 * diagonal


def corner_cuts(cells_rc: np.ndarray, occupied: np.ndarray) -> int:
    """Diagonal steps of a ``(row, col)`` path that pass a blocked orthogonal neighbour."""
    a, b = cells_rc[:-1].astype(np.int64), cells_rc[1:].astype(np.int64)
    diagonal = (a[:, 0] != b[:, 0]) & (a[:, 1] != b[:, 1])
    side_1 = occupied[a[:, 0], b[:, 1]]
    side_2 = occupied[b[:, 0], a[:, 1]]
    return int(np.count_nonzero(diagonal & (side_1 | side_2)))


# --------------------------------------------------------------------------- timing


def median_ms(samples: list[float]) -> float:
    """Median of samples in seconds, in milliseconds."""
    return statistics.median(samples) * 1e3


def time_call(fn: Callable[[], object]) -> float:
    """Wall time of one call in seconds, with the collector paused."""
    with gc_paused():
        t0 = time.perf_counter()
        fn()
        return time.perf_counter() - t0


def make_row(
    case: Case, peer: str, samples: list[float], expansions: int | None, cost: float
) -> Row:
    """Summarise one peer's samples on one grid."""
    med = statistics.median(samples)
    rate = expansions / med if expansions is not None and med > 0 else None
    return Row(
        grid=case.name,
        peer=peer,
        runs=len(samples),
        median_ms=med * 1e3,
        min_ms=min(samples) * 1e3,
        expansions=expansions,
        expansions_per_s=rate,
        cost=cost,
    )


def time_ours_and_pyastar(
    case: Case, weights: np.ndarray, repeats: int
) -> tuple[list[float], list[float], list[float]]:
    """Interleave ours, ``astar_path()`` and pyastar2d's bare C call, so drift hits all alike."""
    planner = make_planner(OURS)
    h, w = weights.shape
    flat = weights.flatten()
    rc_start, rc_goal = rc(case.start), rc(case.goal)
    src, dst = rc_start[0] * w + rc_start[1], rc_goal[0] * w + rc_goal[1]

    def run_pyastar() -> object:
        return pyastar2d.astar_path(weights, rc_start, rc_goal, allow_diagonal=True)

    def run_core() -> object:
        return pyastar2d.astar.astar(flat, h, w, src, dst, True, 0)

    # One untimed call each: first-touch page faults and lazy set-up stay out of the medians.
    planner.plan(case.grid, case.start, case.goal)
    run_pyastar()
    run_core()
    ours: list[float] = []
    pyastar: list[float] = []
    core: list[float] = []
    for _ in range(repeats):
        with gc_paused():
            ours.append(planner.plan(case.grid, case.start, case.goal).time_s)
        pyastar.append(time_call(run_pyastar))
        core.append(time_call(run_core))
    return ours, pyastar, core


def time_plain(case: Case, runs: int) -> tuple[list[float], PlainResult]:
    """Time the plain Python A* ``runs`` times; return the samples and its last answer."""
    samples: list[float] = []
    result = PlainResult(math.inf, 0, [])
    for _ in range(runs):
        with gc_paused():
            t0 = time.perf_counter()
            result = python_astar(case.grid.occupied, case.start, case.goal)
            samples.append(time.perf_counter() - t0)
    return samples, result


def rc(cell: Cell) -> tuple[int, int]:
    """Our ``(ix, iy)`` cell as pyastar2d's ``(row, col)`` index."""
    return (cell[1], cell[0])


def bench_case(case: Case, repeats: int, slow_repeats: int, report: Report) -> None:
    """Time all three peers on one grid and record rows, pyastar2d facts and the cost check."""
    grid = case.grid
    weights = pyastar_weights(grid)
    ours = make_planner(OURS).plan(grid, case.start, case.goal)
    path_rc = pyastar2d.astar_path(weights, rc(case.start), rc(case.goal), allow_diagonal=True)

    progress(f"{case.name}: {OURS} and {PYASTAR}, {repeats} interleaved runs")
    ours_s, pyastar_s, core_s = time_ours_and_pyastar(case, weights, repeats)
    plain_runs = repeats if case.cells <= LARGE_CELLS else max(1, min(slow_repeats, repeats))
    progress(f"{case.name}: {PLAIN}, {plain_runs} run(s)")
    plain_s, plain = time_plain(case, plain_runs)

    if path_rc is None:
        py_cost, cheb, cuts = math.inf, -1, 0
    else:
        py_cost = octile_length(path_rc) * grid.resolution
        cheb, cuts = len(path_rc) - 1, corner_cuts(path_rc, grid.occupied)
    plain_cost = plain.cost * grid.resolution
    rows = [
        make_row(case, OURS, ours_s, ours.expansions, ours.cost),
        make_row(case, PYASTAR, pyastar_s, None, py_cost),
        make_row(case, PLAIN, plain_s, plain.expansions, plain_cost),
    ]
    base = rows[1].median_ms
    for row in rows:
        row.ratio_to_pyastar2d = row.median_ms / base if base > 0 else None
    report.rows.extend(rows)
    report.pyastar2d.append(
        PyastarInfo(
            case.name,
            0 if path_rc is None else len(path_rc),
            cheb,
            py_cost,
            cuts,
            median_ms(core_s),
        )
    )
    diff = abs(ours.cost - plain_cost) if math.isfinite(plain_cost) else math.inf
    ok = diff <= COST_TOL or (math.isinf(ours.cost) and math.isinf(plain_cost))
    report.checks.append(OptimalityCheck(case.name, ours.cost, plain_cost, diff, ok))
    report.grids.append(
        {
            "name": case.name,
            "width": grid.width,
            "height": grid.height,
            "blocked_fraction": float(grid.occupied.mean()),
            "start": list(case.start),
            "goal": list(case.goal),
            "seed": case.seed,
        }
    )
    progress(
        f"{case.name}: ours {rows[0].median_ms:.3f} ms, pyastar2d {rows[1].median_ms:.3f} ms, "
        f"plain {rows[2].median_ms:.1f} ms"
    )
    progress(f"{case.name}: turn planners beside {OURS}, {repeats} interleaved runs")
    report.turn_rows.extend(time_turn_planners(case.name, grid, case.start, case.goal, repeats))


# --------------------------------------------------------------------------- subprocesses

_COMPILE_CHILD = """
import json, time
t0 = time.perf_counter()
import planners.grid_search as gs
t1 = time.perf_counter()
gs.warm_up()
t2 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "warm_up_s": t2 - t1}))
"""

_MEMORY_CHILD = """
import gc, json, resource, sys, time
from planners.grid_search import warm_up
from planners.registry import make_planner
from worlds.layouts import WarehouseGridSpec, warehouse_grid

def maxrss_kb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

def peak_kb():  # VmHWM: this process's own peak, unlike ru_maxrss (see MemoryCost)
    try:
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmHWM:"))
    except (OSError, StopIteration):
        return maxrss_kb()

n = int(sys.argv[1])
grid = warehouse_grid(WarehouseGridSpec(n, n))
planner = make_planner("astar-improved")
t0 = time.perf_counter()
warm_up()
warm_up_s = time.perf_counter() - t0
gc.collect()
peak_warm = peak_kb()
try:  # "5" resets the peak to the current RSS, so no earlier peak can mask the search
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    reset = True
except OSError:
    reset = False
before, maxrss_before = peak_kb(), maxrss_kb()
result = planner.plan(grid, (0, 0), (n - 1, n - 1))
after, maxrss_after = peak_kb(), maxrss_kb()
print(json.dumps({"warm_up_s": warm_up_s, "reset": reset, "peak_warm_kb": peak_warm,
                  "before_kb": before, "after_kb": after, "maxrss_before_kb": maxrss_before,
                  "maxrss_after_kb": maxrss_after, "expansions": result.expansions}))
"""


def run_child(code: str, args: list[str], env: dict[str, str] | None = None) -> dict[str, Any]:
    """Run a snippet in a fresh interpreter and parse the JSON line it prints."""
    out = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, env=env
    )
    if out.returncode != 0:
        raise RuntimeError(f"benchmark subprocess failed ({out.returncode}):\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def measure_compile(cache: str) -> CompileCost:
    """Time ``warm_up()`` in a fresh process against the empty numba cache ``cache``, then again."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    progress("JIT: cold compile in a fresh process (empty NUMBA_CACHE_DIR)")
    cold = run_child(_COMPILE_CHILD, [], env)
    files = sum(len(names) for _, _, names in os.walk(cache))
    progress("JIT: second fresh process, same cache dir")
    cached = run_child(_COMPILE_CHILD, [], env)
    return CompileCost(
        cold["import_s"], cold["warm_up_s"], cached["import_s"], cached["warm_up_s"], files
    )


def measure_memory(size: int, cache: str) -> MemoryCost:
    """Peak RSS before and after one ``size`` x ``size`` warehouse search in a fresh process.

    The kernel loads from the warm cache ``cache``: a compile in the same process would leave
    freed, still-resident heap that the search reuses unseen. A fixed glibc mmap threshold
    keeps every large array on fresh pages for the same reason.
    """
    progress(f"memory: one {size}x{size} search in a fresh process")
    env = {**os.environ, "NUMBA_CACHE_DIR": cache, "MALLOC_MMAP_THRESHOLD_": "131072"}
    data = run_child(_MEMORY_CHILD, [str(size)], env)
    mb = 1.0 / 1024.0  # VmHWM and ru_maxrss are in KiB on Linux
    return MemoryCost(
        size=size,
        warm_up_s=data["warm_up_s"],
        peak_reset=bool(data["reset"]),
        peak_warm_mb=data["peak_warm_kb"] * mb,
        peak_before_mb=data["before_kb"] * mb,
        peak_after_mb=data["after_kb"] * mb,
        search_mb=(data["after_kb"] - data["before_kb"]) * mb,
        maxrss_before_mb=data["maxrss_before_kb"] * mb,
        maxrss_after_mb=data["maxrss_after_kb"] * mb,
        expansions=data["expansions"],
    )


# --------------------------------------------------------------------------- output


def fmt_int(value: int | None) -> str:
    """Thousands-separated integer, '-' when unknown."""
    if value is None:
        return "-"
    return f"{value:,}"


def fmt_rate(value: float | None) -> str:
    """Expansions per second in millions, '-' when unknown."""
    if value is None:
        return "-"
    return f"{value / 1e6:.2f}M"


def render(report: Report) -> str:
    """The human-readable report: table first, then checks, notes, compile and memory."""
    env = report.environment
    lines = [
        f"Grid A* benchmark  python {env['python']}  numpy {env['numpy']}  numba {env['numba']}"
        f"  pyastar2d {env['pyastar2d']}",
        f"CPU: {env['cpu']} ({env['cpus']} logical)",
        "",
    ]
    header = (
        f"{'grid':<16}{'peer':<15}{'runs':>5}{'median ms':>12}{'expansions':>14}"
        f"{'exp/s':>10}{'cost':>12}{'vs pyastar2d':>14}"
    )
    lines += [header, "-" * len(header)]
    last_grid = None
    for row in report.rows:
        if last_grid is not None and row.grid != last_grid:
            lines.append("")
        last_grid = row.grid
        ratio = "-" if row.ratio_to_pyastar2d is None else f"{row.ratio_to_pyastar2d:.2f}x"
        lines.append(
            f"{row.grid:<16}{row.peer:<15}{row.runs:>5}{row.median_ms:>12.3f}"
            f"{fmt_int(row.expansions):>14}{fmt_rate(row.expansions_per_s):>10}"
            f"{row.cost:>12.4f}{ratio:>14}"
        )
    lines += [
        "",
        "median ms: astar-improved = PlanResult.time_s (solve only); pyastar2d = one astar_path()",
        "call; plain-python = the whole function. vs pyastar2d = median / pyastar2d median.",
        "pyastar2d solves an easier problem: a diagonal step costs 1 (Chebyshev metric, heuristic",
        "max(|di|,|dj|)) and it may cut corners; its cost column is the octile length of the path",
        "it returns, for information only (not optimal for our metric, maybe through corners).",
        "pyastar2d reports no expansion count, so its expansions and exp/s show '-'.",
        "",
        "Optimality (ours vs plain Python A*, same 8-connected no-corner-cutting octile problem):",
    ]
    for c in report.checks:
        verdict = "OK" if c.ok else "MISMATCH"
        lines.append(
            f"  {c.grid:<16} ours {c.ours:.9f}  plain {c.plain_python:.9f}"
            f"  |diff| {c.abs_diff:.2e}  {verdict} (tol {COST_TOL:g})"
        )
    lines += ["", "The (cell, heading) planners on the same problems (vs improved: median ratio):"]
    lines += render_rows(report.turn_rows)
    lines += ["", *render_totals(report.turn_totals)]
    lines += ["", "pyastar2d paths:"]
    for p in report.pyastar2d:
        lines.append(
            f"  {p.grid:<16} {p.path_cells} cells, Chebyshev cost {p.chebyshev_cost}, octile"
            f" {p.octile_length:.4f}, corner cuts {p.corner_cuts}, C call alone"
            f" {p.core_median_ms:.3f} ms"
        )
    for g in report.grids:
        if g["seed"] is not None:
            lines.append(
                f"  ({g['name']}: density {RANDOM_DENSITY}, numpy default_rng seed {g['seed']},"
                f" {g['blocked_fraction']:.1%} blocked)"
            )
    if report.compile is not None:
        c = report.compile
        lines += [
            "",
            "JIT compile of the grid search (fresh process, warm_up()):",
            f"  {'cold (empty NUMBA_CACHE_DIR)':<30} warm_up {c.cold_warm_up_s * 1e3:9.1f} ms"
            f"   (import planners.grid_search {c.cold_import_s * 1e3:.1f} ms)",
            f"  {f'from disk cache ({c.cache_files} files)':<30} warm_up"
            f" {c.cached_warm_up_s * 1e3:9.1f} ms"
            f"   (import planners.grid_search {c.cached_import_s * 1e3:.1f} ms)",
        ]
    if report.memory is not None:
        m = report.memory
        reset = (
            f"reset to {m.peak_before_mb:.1f} MB via /proc/self/clear_refs"
            if m.peak_reset
            else "not resettable here, so an earlier larger peak may hide the search"
        )
        lines += [
            "",
            f"Peak memory of one {m.size}x{m.size} warehouse search ({m.expansions:,} expansions),"
            " fresh process:",
            f"  peak RSS (VmHWM) after grid + warm_up ({m.warm_up_s * 1e3:.0f} ms, cache dir"
            f" above) {m.peak_warm_mb:.1f} MB, {reset}",
            f"  peak RSS after search {m.peak_after_mb:.1f} MB: the search adds"
            f" +{m.search_mb:.1f} MB (target < 100 MB)",
            f"  ru_maxrss before/after search {m.maxrss_before_mb:.1f}/{m.maxrss_after_mb:.1f} MB"
            " (on Linux it inherits the parent's peak across exec, so it is not used)",
        ]
    return "\n".join(lines)


def parse_sizes(text: str) -> list[int]:
    """'30,256,1024' -> [30, 256, 1024]."""
    sizes = [int(part) for part in text.split(",") if part.strip()]
    if not sizes or min(sizes) < 2:
        raise argparse.ArgumentTypeError(f"sizes must be integers >= 2, got {text!r}")
    return sizes


def main(argv: list[str] | None = None) -> int:
    """Parse options, run every grid, then the subprocess measurements, and print."""
    parser = argparse.ArgumentParser(
        description="Benchmark the grid A* against pyastar2d and a plain Python A*."
    )
    parser.add_argument("--repeats", type=int, default=11, help="timed runs per peer (11)")
    parser.add_argument(
        "--slow-repeats",
        type=int,
        default=3,
        help=f"plain Python runs on grids above {LARGE_CELLS:,} cells (3)",
    )
    parser.add_argument(
        "--sizes",
        type=parse_sizes,
        default=[30, 256, 1024],
        help=f"square grid sizes (30,256,1024); up to {RANDOM_MAX_SIZE} random, else warehouse",
    )
    parser.add_argument("--json", type=Path, help="also write the results as JSON here")
    parser.add_argument(
        "--no-subprocess", action="store_true", help="skip the JIT and memory measurements"
    )
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")

    report = Report(environment(["numpy", "numba", "pyastar2d"]))
    progress("warming up the numba kernel")
    warm_up()
    cases = build_cases(args.sizes)
    for case in cases:
        bench_case(case, args.repeats, args.slow_repeats, report)
    progress("turn totals over seeded map families")
    report.turn_totals = turn_totals()
    if not args.no_subprocess:
        with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache:
            report.compile = measure_compile(cache)
            report.memory = measure_memory(MEMORY_SIZE, cache)
    print(render(report))
    save_json(args.json, asdict(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
