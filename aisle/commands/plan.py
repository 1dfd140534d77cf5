"""`aisle plan`: run global planners on a map file and print or save what they found."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from aisle.arg_types import InRange, check_writable, param_assignment, writing, xy_cells
from aisle.reports.plan_report import PathFigures, PlanReport, report
from analysis.text_table import render_table
from planners.grid_search import warm_up
from planners.registry import SearchPlanner, make_planner, planner_names, planner_params
from worlds.errors import AisleError
from worlds.grid import OccupancyGrid
from worlds.limits import MAX_MAP_RESOLUTION_M, MAX_ROBOT_RADIUS_M, MIN_RESOLUTION_M
from worlds.mapfiles import load_map


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle plan` and its flags."""
    p = sub.add_parser(
        "plan",
        help="plan on a grid map with one or more global planners",
        description="Plan from --start to --goal on a MovingAI .map or ASCII layout. X,Y are the "
        "map's own coordinates: column and row counted from the top-left.",
    )
    p.add_argument("map", type=Path, help="MovingAI .map file or ASCII layout ('.' free, '#'/'@')")
    p.add_argument(
        "--start",
        type=xy_cells,
        required=True,
        metavar="X,Y",
        help="start cell, 0 <= X < width and 0 <= Y < height",
    )
    p.add_argument(
        "--goal",
        type=xy_cells,
        required=True,
        metavar="X,Y",
        help="goal cell, on the map like --start",
    )
    p.add_argument(
        "--planner",
        action="append",
        metavar="NAME",
        help="planner to run (repeat for several; default: all). See `aisle planners`.",
    )
    p.add_argument(
        "--param",
        type=param_assignment,
        action="append",
        metavar="NAME=VALUE",
        help="a planner parameter, e.g. --param turn_cost=0.5 for astar-turn-cost, given to "
        "each chosen planner that has it; VALUE is YAML; repeatable",
    )
    p.add_argument("--smooth", action="store_true", help="also report line-of-sight shortcuts")
    p.add_argument(
        "--resolution",
        type=InRange(MIN_RESOLUTION_M, MAX_MAP_RESOLUTION_M),
        default=1.0,
        metavar="M",
        help=f"metres per cell, {MIN_RESOLUTION_M:g} to {MAX_MAP_RESOLUTION_M:g} (default 1)",
    )
    p.add_argument(
        "--radius",
        type=InRange(0.0, MAX_ROBOT_RADIUS_M),
        default=0.0,
        metavar="M",
        help=f"robot radius in metres, 0 to {MAX_ROBOT_RADIUS_M:g}: inflate obstacles by it "
        "(default 0)",
    )
    p.add_argument("--plot", type=Path, metavar="PNG", help="draw map, expansions and paths")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(func=run)


def _figures_json(fig: PathFigures | None) -> dict[str, Any]:
    if fig is None:
        return {"length_m": None, "turns": None, "smoothness": None}
    return {"length_m": fig.length_m, "turns": fig.turns, "smoothness": fig.smoothness}


def _as_json(grid: OccupancyGrid, rep: PlanReport) -> dict[str, Any]:
    r = rep.result
    row: dict[str, Any] = {"planner": r.planner, "status": r.status.value}
    row.update(_figures_json(rep.figures))
    row.update(
        {
            "cost": r.cost if r.ok else None,
            "expansions": r.expansions,
            "time_ms": r.time_s * 1e3,
            "path": [list(grid.to_top_left((int(x), int(y)))) for x, y in r.cells],
        }
    )
    if rep.smoothed_cells is not None:
        row["smoothed"] = _figures_json(rep.smoothed)
        row["smoothed"]["path"] = [
            list(grid.to_top_left((int(x), int(y)))) for x, y in rep.smoothed_cells
        ]
    return row


def _fmt(value: float | int | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def _table(reports: list[PlanReport], smooth: bool) -> str:
    head = ["planner", "status", "length (m)", "turns", "expansions", "time (ms)"]
    if smooth:
        head += ["shortcut (m)", "shortcut turns"]
    rows: list[list[str]] = []
    for rep in reports:
        r, fig = rep.result, rep.figures
        row = [
            r.planner,
            r.status.value,
            _fmt(fig and fig.length_m, ".2f"),
            _fmt(fig and fig.turns, "d"),
            str(r.expansions),
            f"{r.time_s * 1e3:.2f}",
        ]
        if smooth:
            sm = rep.smoothed
            row += [_fmt(sm and sm.length_m, ".2f"), _fmt(sm and sm.turns, "d")]
        rows.append(row)
    return render_table(head, rows, left=2)


def _planners(names: list[str], params: dict[str, object]) -> list[SearchPlanner]:
    """Each named planner with the ``--param`` values it has; a parameter none has is an
    error naming it."""
    planners = [make_planner(name) for name in names]
    taken = {name: planner_params(name) for name in names}
    for key in params:
        if not any(key in keys for keys in taken.values()):
            raise AisleError(
                f"--param {key}: none of the chosen planners has it ({', '.join(names)})"
            )
    return [
        make_planner(p.name, **{k: v for k, v in params.items() if k in taken[p.name]})
        for p in planners
    ]


def run(args: argparse.Namespace) -> int:
    """Plan with each requested planner; 0 when all found a path, 1 otherwise."""
    names = args.planner or planner_names()
    planners = _planners(names, dict(args.param or ()))
    grid = load_map(args.map, args.resolution)
    if args.plot is not None:
        check_writable(args.plot, "--plot")
    for flag, (x, y) in (("--start", args.start), ("--goal", args.goal)):
        if not (0 <= x < grid.width and 0 <= y < grid.height):
            raise AisleError(
                f"{flag} {x},{y} is off the map {args.map} "
                f"(x in 0..{grid.width - 1}, y in 0..{grid.height - 1})"
            )
    inflated = grid.inflated(args.radius)
    start = grid.from_top_left(*args.start)
    goal = grid.from_top_left(*args.goal)
    warm_up()
    reports = [report(inflated, p.plan(inflated, start, goal), args.smooth) for p in planners]
    if args.plot is not None:
        from aisle.reports.plan_plot import plot_plans  # matplotlib only when a plot is asked for

        with writing(args.plot, "--plot"):
            out = plot_plans(grid, inflated, start, goal, reports, args.plot)
    if args.json:
        json.dump([_as_json(grid, rep) for rep in reports], sys.stdout, indent=2)
        print()
    else:
        print(
            f"{args.map}: {grid.width} x {grid.height} cells at {grid.resolution:g} m, "
            f"robot radius {args.radius:g} m; start {args.start[0]},{args.start[1]} "
            f"-> goal {args.goal[0]},{args.goal[1]}"
        )
        print(_table(reports, args.smooth))
        if args.plot is not None:
            print(f"plot written to {out}")
    return 0 if all(rep.result.ok for rep in reports) else 1
