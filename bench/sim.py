"""Simulation benchmark: PyBullet physics steps and batched lidar scans on warehouse_large.

Run as ``python bench/sim.py [--repeats N] [--steps N] [--json PATH]``. It loads the shipped
``warehouse_large`` scenario (50 diffbots, three people and a forklift) into ``runner.sim.Sim``
and prints the median time of a physics step in both drive modes, of a kinematic tick (every
robot and moving obstacle teleported), of one batched lidar scan of all robots with several
``numThreads`` settings and beam counts, and of the contact query; the pure-geometry
``LidarModel`` scanning the same robots is timed alongside for scale. It never fails on timing.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from timing import environment, grouped_lines, progress, save_json, time_it

from robots.kinematics import Command
from robots.spec import SPECS, LidarSpec
from runner import scenarios
from runner.env.backends import lidar_for
from runner.sim import RAY_BATCH, Sim
from worlds.routes import route_pose
from worlds.scenario import Pose2D
from worlds.world import World

SCENARIO = "warehouse_large"
THREADS = (1, 2, 0)  # numThreads for rayTestBatch; 0 lets Bullet choose
WIDE_BEAMS = 360  # a dense lidar, to see the per-ray cost beside the fixed one


@dataclass
class Row:
    """One line of the results table: the median of one measurement."""

    section: str
    what: str
    runs: int
    calls_per_run: int
    median_ms: float
    min_ms: float
    rays: int | None = None
    note: str = ""

    @property
    def us_per_ray(self) -> float | None:
        """Median microseconds per ray, for scans."""
        return None if not self.rays else self.median_ms * 1e3 / self.rays


@dataclass
class Report:
    """Everything the benchmark measured, as written to ``--json``."""

    environment: dict[str, str]
    layout: dict[str, Any]
    setup_s: dict[str, float] = field(default_factory=dict)
    rows: list[Row] = field(default_factory=list)


def populate(sim: Sim, world: World) -> None:
    """Every robot at its start pose and every moving obstacle where it is at t = 0."""
    for robot in world.scenario.robots:
        sim.add_robot(robot.id, SPECS[robot.spec], robot.start)
    for ob in world.scenario.moving:
        sim.add_moving(ob, route_pose(ob, 0.0))


def add(report: Report, row: Row) -> None:
    """Record a row and say so on stderr."""
    report.rows.append(row)
    progress(f"{row.section}: {row.what} {row.median_ms:.4f} ms")


def bench_steps(report: Report, world: World, args: argparse.Namespace) -> None:
    """Bare physics steps, all bodies loaded, in each drive mode."""
    for drive in ("kinematic", "wheels"):
        with Sim(world, drive=drive) as sim:
            populate(sim, world)
            sim.step(240)  # let wheeled robots settle on the floor
            median, best = time_it(lambda s=sim: s.step(args.steps), args.repeats, 1)
            note = "no gravity, no floor contact" if drive == "kinematic" else "gravity, braked"
            add(
                report,
                Row("step", f"{drive} stepSimulation", args.repeats, args.steps,
                    median / args.steps, best / args.steps, None, note),
            )  # fmt: skip


def bench_kinematic(report: Report, world: World, sim: Sim, args: argparse.Namespace) -> None:
    """One kinematic tick: teleport every robot and moving obstacle, then the contact query."""
    robots, moving = world.scenario.robots, world.scenario.moving
    clock = iter(range(1 << 62))

    def tick() -> None:
        t = 0.05 * next(clock)
        nudge = 0.01 * math.sin(t)
        for robot in robots:
            start = robot.start
            pose = Pose2D(start.x + nudge, start.y, start.yaw)
            sim.set_robot_pose(robot.id, pose, Command(0.5, 0.1))
        for ob in moving:
            sim.set_moving_pose(ob.name, route_pose(ob, t))

    median, best = time_it(tick, args.repeats * 5, 1)
    add(
        report,
        Row("kinematic", "set every pose", args.repeats * 5, 1, median, best, None,
            f"{len(robots)} set_robot_pose + {len(moving)} set_moving_pose"),
    )  # fmt: skip
    median, best = time_it(sim.contact_pairs, args.repeats * 5, 1)
    add(report, Row("kinematic", "contact_pairs", args.repeats * 5, 1, median, best))


def bench_scans(report: Report, world: World, sim: Sim, args: argparse.Namespace) -> None:
    """One batched scan of every robot, per thread setting and beam count; the 2-D model."""
    robots = world.scenario.robots
    ids = [r.id for r in robots]
    poses = [r.start for r in robots]
    specs = [SPECS[r.spec] for r in robots]
    wide = [dataclasses.replace(s, lidar=LidarSpec(WIDE_BEAMS, s.lidar.range)) for s in specs]
    for label, chosen in (("spec beams", specs), (f"{WIDE_BEAMS} beams", wide)):
        rays = sum(s.lidar.beams for s in chosen)
        batches = math.ceil(rays / RAY_BATCH)
        for threads in THREADS:
            median, best = time_it(
                lambda c=chosen, n=threads: sim.scan(ids, c, poses, num_threads=n),
                args.repeats * 5,
                1,
            )
            add(
                report,
                Row("scan", f"{label}, numThreads={threads}", args.repeats * 5, 1, median, best,
                    rays, f"{len(ids)} robots in {batches} rayTestBatch call(s)"),
            )  # fmt: skip
    model = lidar_for(world)
    discs = [(p.x, p.y, s.radius) for p, s in zip(poses, specs, strict=True)]
    discs += [(m.x, m.y, 0.5) for m in (route_pose(ob, 0.0) for ob in world.scenario.moving)]

    def model_scan() -> None:
        for i, (pose, spec) in enumerate(zip(poses, specs, strict=True)):
            model.scan(pose, spec.lidar, extra_circles=discs[:i] + discs[i + 1 :])

    median, best = time_it(model_scan, args.repeats, 1)
    rays = sum(s.lidar.beams for s in specs)
    add(
        report,
        Row("scan", "2-D LidarModel, spec beams", args.repeats, 1, median, best, rays,
            "robots.lidar, one numpy scan per robot, robots and moving obstacles as circles"),
    )  # fmt: skip


def run(args: argparse.Namespace) -> Report:
    """Load the scenario, then time steps, ticks and scans."""
    progress(f"loading {SCENARIO}")
    start = time.perf_counter()
    world = scenarios.load(SCENARIO)
    load_s = time.perf_counter() - start
    mesh = world.static_mesh
    report = Report(
        environment(["numpy", "pybullet"]),
        {
            "scenario": SCENARIO,
            "robots": len(world.scenario.robots),
            "moving": len(world.scenario.moving),
            "static_obstacles": len(world.scenario.obstacles),
            "mesh_triangles": 0 if mesh is None else len(mesh.faces),
            "physics_dt_s": 1.0 / 240.0,
        },
    )
    report.setup_s["load_world"] = load_s
    start = time.perf_counter()
    with Sim(world) as sim:
        populate(sim, world)
        report.setup_s["sim_with_every_body"] = time.perf_counter() - start
        progress("timing kinematic ticks")
        bench_kinematic(report, world, sim, args)
        progress("timing scans")
        bench_scans(report, world, sim, args)
    progress("timing physics steps")
    bench_steps(report, world, args)
    return report


def render(report: Report) -> str:
    """The human-readable report."""
    env, lay = report.environment, report.layout
    lines = [
        f"Simulation benchmark  python {env['python']}  numpy {env['numpy']}"
        f"  pybullet {env['pybullet']}",
        f"CPU: {env['cpu']} ({env['cpus']} logical)",
        f"World: {lay['scenario']}, {lay['robots']} robots, {lay['moving']} moving obstacles,"
        f" {lay['static_obstacles']} static obstacles as one mesh of {lay['mesh_triangles']}"
        f" triangles; physics step {lay['physics_dt_s']:.5f} s",
        f"Setup: load world {report.setup_s['load_world']:.3f} s, Sim with every body"
        f" {report.setup_s['sim_with_every_body']:.3f} s",
        "",
    ]
    header = f"{'section':<11}{'what':<32}{'runs':>6}{'median ms':>12}{'min ms':>10}{'us/ray':>9}"
    lines += grouped_lines(
        header,
        report.rows,
        lambda row: row.section,
        lambda row: (
            f"{row.section:<11}{row.what:<32}{row.runs:>6}{row.median_ms:>12.4f}"
            f"{row.min_ms:>10.4f}{'' if row.us_per_ray is None else f'{row.us_per_ray:.3f}':>9}"
        ),
    )
    lines += ["", "median ms is per call: per physics step, per tick for all robots, per scan."]
    lines += [f"  {r.section} {r.what}: {r.note}" for r in report.rows if r.note]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Parse options, run, print, and optionally write JSON."""
    parser = argparse.ArgumentParser(description="Benchmark runner.sim on warehouse_large.")
    parser.add_argument("--repeats", type=int, default=21, help="timed runs (21; x5 for fast)")
    parser.add_argument("--steps", type=int, default=100, help="physics steps per run (100)")
    parser.add_argument("--json", type=Path, help="also write the results as JSON here")
    args = parser.parse_args(argv)
    if args.repeats < 1 or args.steps < 1:
        parser.error("--repeats and --steps must be >= 1")
    report = run(args)
    print(render(report))
    data = asdict(report)
    for row, raw in zip(report.rows, data["rows"], strict=True):
        raw["us_per_ray"] = row.us_per_ray
    save_json(args.json, data)
    return 0


if __name__ == "__main__":
    sys.exit(main())
