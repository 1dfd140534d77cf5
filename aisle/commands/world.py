"""`aisle world FILE`: what a scenario holds, in a few lines, and a top-down picture."""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

from aisle.arg_types import check_writable, writing
from robots.spec import get_spec
from runner.scenarios import load, resolve
from worlds.world import World

#: Robots listed one per line before the summary folds the rest into a count.
MAX_LISTED = 8


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle world`."""
    p = sub.add_parser(
        "world",
        help="summarise a scenario and draw it",
        description="Load a scenario (a file or a shipped name), print what it holds and "
        "optionally draw obstacles, inflated grid, robots, goals, stations and routes.",
    )
    p.add_argument("file", type=Path, metavar="FILE", help="scenario YAML or shipped name")
    p.add_argument("--plot", type=Path, metavar="PNG", help="write a top-down picture")
    p.set_defaults(func=run)


def _counts(items: Counter[str]) -> str:
    return ", ".join(f"{n} {k}" for k, n in sorted(items.items(), key=lambda kv: -kv[1]))


def summary(world: World, source: Path) -> list[str]:
    """Lines describing the world for a person."""
    sc = world.scenario
    g = world.grid
    area = sc.floor.size[0] * sc.floor.size[1]
    free = world.free_area_m2()
    lines = [
        f"{sc.name} ({source}), seed {sc.seed}",
        f"floor      {sc.floor.size[0]:g} x {sc.floor.size[1]:g} m, grid {g.width} x "
        f"{g.height} cells at {g.resolution:g} m",
        f"obstacles  {len(sc.obstacles)}"
        + (f" ({_counts(Counter(o.kind for o in sc.obstacles))})" if sc.obstacles else ""),
        f"free area  {free:.1f} of {area:.1f} m2 ({100 * free / area:.0f} %)",
    ]
    for spec_name in sorted({r.spec for r in sc.robots}):
        spec = get_spec(spec_name)
        inflated = world.inflated_grid(spec.radius)
        cells = int((~inflated.occupied).sum())
        lines.append(
            f"           {cells * g.resolution**2:.1f} m2 reachable by a {spec_name} centre "
            f"(radius {spec.radius:g} m)"
        )
    lines.append(
        f"stations   {len(sc.stations)}"
        + (f" ({_counts(Counter(s.kind for s in sc.stations))})" if sc.stations else "")
    )
    lines.append(f"robots     {len(sc.robots)}")
    for r in sc.robots[:MAX_LISTED]:
        tasks = " -> ".join(t if isinstance(t, str) else f"({t[0]:g}, {t[1]:g})" for t in r.tasks)
        lines.append(f"  {r.id:8s} {r.spec:8s} ({r.start.x:g}, {r.start.y:g}) -> {tasks}")
    if len(sc.robots) > MAX_LISTED:
        lines.append(f"  ... and {len(sc.robots) - MAX_LISTED} more")
    lines.append(f"moving     {len(sc.moving)}")
    for m in sc.moving:
        lines.append(
            f"  {m.name:8s} {m.kind:8s} {len(m.waypoints)} waypoints, {m.speed:g} m/s, {m.mode}"
        )
    ep = sc.episode
    lines.append(
        f"episode    physics {ep.physics_dt * 1e3:.2f} ms, control {ep.control_rate:g} Hz, "
        f"max {ep.max_time:g} s"
    )
    lines.append(f"planner    {sc.planner.global_planner} / {sc.planner.local_planner}")
    return lines


def run(args: argparse.Namespace) -> int:
    """Print the summary; draw the picture when asked."""
    source = resolve(args.file)
    if args.plot is not None:
        check_writable(args.plot, "--plot")
    world = load(source)
    for line in summary(world, source):
        print(line)
    if args.plot is not None:
        from aisle.reports.world_plot import plot_world  # matplotlib only when asked for

        radius = max((get_spec(r.spec).radius for r in world.scenario.robots), default=0.0)
        radii = {r.id: get_spec(r.spec).radius for r in world.scenario.robots}
        with writing(args.plot, "--plot"):
            out = plot_world(
                world.scenario, world.grid, world.inflated_grid(radius), args.plot, radii
            )
        print(f"plot written to {out}")
    return 0
