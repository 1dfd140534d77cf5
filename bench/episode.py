"""Benchmark whole episodes: real-time factor, overhead over bare physics, logging share.

Run as ``python bench/episode.py [--large-time S] [--json PATH]``. For ``warehouse_small``
(to its end) and ``warehouse_large`` (the first ``--large-time`` sim seconds) it runs the
full stack (lidar through rayTestBatch, global and local planning, FCL checks every tick,
the MCAP log), then, in the same process, steps a bare PyBullet world of the same bodies
for the same number of physics steps, and an episode without a log. It prints each figure
and ratio and never fails on timing.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from timing import environment, gc_paused, progress, save_json

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from robots.spec import get_spec
from runner.env.movers import Movers
from runner.episode import EpisodeOptions, EpisodeResult, run_episode
from runner.scenarios import load, resolve
from runner.sim import Sim

#: The issue's targets: real-time factors, episode over bare stepping, logging share.
TARGETS = {"warehouse_small": 50.0, "warehouse_large": 10.0}
MAX_OVER_BARE = 3.0
MAX_LOGGING = 0.10


@dataclass
class Row:
    """One scenario's figures."""

    scenario: str
    robots: int
    sim_s: float
    ticks: int
    physics_steps: int
    wall_s: float
    realtime: float
    target_realtime: float
    bare_s: float
    over_bare: float
    unlogged_wall_s: float
    logging_share: float
    messages: int
    arrived: int
    collisions: int
    stages_ms_per_tick: dict[str, float] = field(default_factory=dict)


def bare_stepping(name: str, steps: int) -> float:
    """Wall time of ``steps`` physics steps of the same bodies, with nothing else running.

    The bodies keep their contacts: a kinematic episode steps no physics at all, so this is
    what stepping PyBullet at the episode's physics rate would cost, the peer to beat."""
    world = load(resolve(name))
    settings = world.scenario.episode
    with Sim(world, physics_dt=settings.physics_dt) as sim:
        for robot in world.scenario.robots:
            sim.add_robot(robot.id, get_spec(robot.spec), robot.start)
        movers = Movers(world.scenario.moving)
        for ob in world.scenario.moving:
            sim.add_moving(ob, movers.poses()[ob.name])
        with gc_paused():
            t0 = time.perf_counter()
            sim.step(steps)
            return time.perf_counter() - t0


def episode(name: str, max_time: float | None, out: Path | None) -> EpisodeResult:
    """One full episode of a shipped scenario."""
    path = resolve(name)
    world = load(path)
    return run_episode(world, EpisodeOptions(max_time=max_time), out, path.read_text())


def measure(name: str, max_time: float | None, folder: Path) -> Row:
    """The full episode, then bare stepping and the unlogged episode for the ratios."""
    progress(f"{name}: full episode with log")
    result = episode(name, max_time, folder / f"{name}.mcap")
    progress(f"{name}: bare stepping, {result.physics_steps} steps")
    bare = bare_stepping(name, result.physics_steps)
    progress(f"{name}: episode without log")
    unlogged = episode(name, max_time, None)
    stages = asdict(result.stages)
    return Row(
        scenario=name,
        robots=len(result.robots),
        sim_s=result.sim_time,
        ticks=result.ticks,
        physics_steps=result.physics_steps,
        wall_s=result.wall_s,
        realtime=result.sim_time / result.wall_s,
        target_realtime=TARGETS.get(name, float("nan")),
        bare_s=bare,
        over_bare=result.wall_s / bare,
        unlogged_wall_s=unlogged.wall_s,
        logging_share=result.stages.logging / result.wall_s,
        messages=result.messages,
        arrived=result.fleet.arrived,
        collisions=result.fleet.collisions,
        stages_ms_per_tick={k: 1e3 * v / max(result.ticks, 1) for k, v in stages.items()},
    )


def report(rows: list[Row]) -> str:
    """The table and the stage breakdown."""
    lines = [
        "Episode benchmark (full stack: rayTestBatch lidar, A* + APF, FCL each tick, MCAP log)",
        f"{'scenario':16} {'robots':>6} {'sim s':>7} {'wall s':>7} {'x real':>7} {'target':>7}"
        f" {'bare s':>7} {'/bare':>6} {'(<=3)':>5} {'log %':>6} {'(<=10)':>6} {'msgs':>8}"
        f" {'arrived':>8} {'coll':>5}",
    ]
    for r in rows:
        lines.append(
            f"{r.scenario:16} {r.robots:6d} {r.sim_s:7.1f} {r.wall_s:7.2f} {r.realtime:7.1f}"
            f" {r.target_realtime:7.0f} {r.bare_s:7.2f} {r.over_bare:6.2f}"
            f" {'ok' if r.over_bare <= MAX_OVER_BARE else 'over':>5}"
            f" {100 * r.logging_share:6.1f} {'ok' if r.logging_share <= MAX_LOGGING else 'over':>6}"
            f" {r.messages:8d} {r.arrived:4d}/{r.robots:<3d} {r.collisions:5d}"
        )
    lines.append("")
    lines.append("wall time per control tick (ms) by stage")
    stages = list(rows[0].stages_ms_per_tick) if rows else []
    lines.append(f"{'scenario':16} " + " ".join(f"{s:>9}" for s in stages))
    for r in rows:
        lines.append(
            f"{r.scenario:16} " + " ".join(f"{r.stages_ms_per_tick[s]:9.3f}" for s in stages)
        )
    lines.append("")
    lines.append(
        "x real: sim time over wall time. /bare: episode wall time over stepping the same "
        "bodies\nin bare PyBullet for the same number of physics steps. log %: share of the "
        "episode spent\nbuilding and writing log messages. Without a log the episodes took "
        + ", ".join(f"{r.scenario} {r.unlogged_wall_s:.2f} s" for r in rows)
        + "."
    )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print (and optionally save) its figures."""
    parser = argparse.ArgumentParser(description="Benchmark whole Aisle episodes.")
    parser.add_argument(
        "--large-time", type=float, default=120.0, help="sim seconds of warehouse_large (120)"
    )
    parser.add_argument("--json", type=Path, help="also write the figures as JSON here")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        rows = [
            measure("warehouse_small", None, Path(tmp)),
            measure("warehouse_large", args.large_time, Path(tmp)),
        ]
    print(report(rows))
    env = environment(["pybullet", "python-fcl", "mcap", "numpy"])
    save_json(args.json, {"environment": env, "rows": [asdict(r) for r in rows]})
    return 0


if __name__ == "__main__":
    sys.exit(main())
