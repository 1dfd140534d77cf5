"""Collision benchmark: ``CollisionScene`` side by side with raw python-fcl and PyBullet.

Run as ``python bench/collision.py [--repeats N] [--robots 50] [--shelves 200] [--json PATH]``.
One seeded warehouse of box shelves with robots (upright cylinders) in free space, in one
process. It measures and prints the median time of (a) every robot's distance to the nearest
obstacle with that point, (b) the robot-vs-obstacle broadphase collision and (c) moving every
robot, each against its peers, with ratios ours / peer, and checks that the answers agree.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import fcl
import numpy as np
import pybullet as pb
from timing import environment, grouped_lines, progress, save_json, time_it

from worlds.collision import CollisionScene
from worlds.scenario import BoxShape, Pose2D, RobotFootprint, StaticObstacle
from worlds.static_scene import StaticScene

ROBOT = RobotFootprint(0.3, 0.4)
FLOOR = (60.0, 40.0)
CLEARANCE = 0.05  # robots start at least this far from shelves and from each other
SEED = 7
FAR = 1000.0  # PyBullet's maxDistance when every pair must report
WRONG_M = 0.001  # a distance further than this from ours counts as a wrong answer


@dataclass
class Row:
    """One line of the results table: a peer's median on one query."""

    query: str
    peer: str
    runs: int
    calls_per_run: int
    median_ms: float
    min_ms: float
    ratio: float | None = None  # ours / this peer, on ours' rows
    note: str = ""


@dataclass
class Agreement:
    """How far a peer's answers are from ours on the same query."""

    query: str
    peer: str
    max_abs_distance_m: float
    max_point_m: float | None
    answered: int
    note: str = ""


@dataclass
class Report:
    """Everything the benchmark measured, as written to ``--json``."""

    environment: dict[str, str]
    layout: dict[str, Any]
    rows: list[Row] = field(default_factory=list)
    agreement: list[Agreement] = field(default_factory=list)


# --------------------------------------------------------------------------- the layout


def shelf_layout(n: int, seed: int) -> list[StaticObstacle]:
    """``n`` shelf boxes in rows along x with seeded lengths, gaps and a few turned units."""
    rng = np.random.default_rng(seed)
    per_row = 20
    rows = math.ceil(n / per_row)
    pitch_y = (FLOOR[1] - 4.0) / rows
    shelves = []
    for i in range(n):
        row, col = divmod(i, per_row)
        length = float(rng.uniform(1.6, 2.4))
        depth = float(rng.uniform(0.8, 1.0))
        x = 2.0 + (col + 0.5) * (FLOOR[0] - 4.0) / per_row + float(rng.uniform(-0.2, 0.2))
        y = 2.0 + (row + 0.5) * pitch_y + float(rng.uniform(-0.1, 0.1))
        yaw = float(rng.choice([0.0, 0.0, 0.0, math.pi / 2, 0.3]))
        shelves.append(
            StaticObstacle(f"shelf_{i}", BoxShape((length, depth, 2.0)), Pose2D(x, y, yaw))
        )
    return shelves


def robot_positions(scene: CollisionScene, n: int, seed: int) -> np.ndarray:
    """``n`` seeded robot centres in free space, clear of shelves and of each other."""
    rng = np.random.default_rng(seed + 1)
    placed: list[np.ndarray] = []
    r = ROBOT.radius
    while len(placed) < n:
        p = rng.uniform((r, r), (FLOOR[0] - r, FLOOR[1] - r))
        if scene.static.nearest_static(r, ROBOT.height, p).distance < CLEARANCE:
            continue
        if any(np.hypot(*(p - q)) < 2 * r + CLEARANCE for q in placed):
            continue
        placed.append(p)
    return np.array(placed)


# --------------------------------------------------------------------------- raw python-fcl


@dataclass
class RawFcl:
    """The same world written directly with python-fcl, as a user would without Aisle."""

    static: fcl.DynamicAABBTreeCollisionManager
    dynamic: fcl.DynamicAABBTreeCollisionManager
    robots: list[fcl.CollisionObject]
    geoms: list[fcl.Cylinder]
    keep: list[fcl.CollisionObject]


def build_raw(shelves: list[StaticObstacle], xy: np.ndarray) -> RawFcl:
    """Static boxes in one manager, robot cylinders in another."""
    objects = []
    for ob in shelves:
        sx, sy, sz = ob.shape.size
        c, s = math.cos(ob.pose.yaw), math.sin(ob.pose.yaw)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        tf = fcl.Transform(rot, np.array([ob.pose.x, ob.pose.y, sz / 2]))
        objects.append(fcl.CollisionObject(fcl.Box(sx, sy, sz), tf))
    static = fcl.DynamicAABBTreeCollisionManager()
    static.registerObjects(objects)
    static.setup()
    geoms = [fcl.Cylinder(ROBOT.radius, ROBOT.height) for _ in xy]
    robots = [
        fcl.CollisionObject(g, fcl.Transform(np.array([x, y, ROBOT.height / 2])))
        for g, (x, y) in zip(geoms, xy, strict=True)
    ]
    dynamic = fcl.DynamicAABBTreeCollisionManager()
    dynamic.registerObjects(robots)
    dynamic.setup()
    return RawFcl(static, dynamic, robots, geoms, objects)


def raw_distances(raw: RawFcl) -> tuple[list[float], list[np.ndarray]]:
    """Per robot: ``manager.distance(obj, DistanceData, defaultDistanceCallback)``."""
    request = fcl.DistanceRequest(enable_nearest_points=True)
    distances, points = [], []
    for obj, geom in zip(raw.robots, raw.geoms, strict=True):
        data = fcl.DistanceData(request, fcl.DistanceResult())
        raw.static.distance(obj, data, fcl.defaultDistanceCallback)
        res = data.result
        distances.append(res.min_distance)
        points.append(res.nearest_points[1] if res.o1 is geom else res.nearest_points[0])
    return distances, points


def raw_contacts(raw: RawFcl) -> list[fcl.Contact]:
    """One manager-vs-manager ``collide`` with the default callback."""
    data = fcl.CollisionData(fcl.CollisionRequest(num_max_contacts=1 << 20), fcl.CollisionResult())
    raw.static.collide(raw.dynamic, data, fcl.defaultCollisionCallback)
    return data.result.contacts


def raw_move(raw: RawFcl, xyz: np.ndarray) -> None:
    """Move every robot with ``setTranslation`` and refit the dynamic manager."""
    for obj, p in zip(raw.robots, xyz, strict=True):
        obj.setTranslation(p)
    raw.dynamic.update()


# --------------------------------------------------------------------------- PyBullet


@dataclass
class Bullet:
    """A DIRECT PyBullet client with the shelves as separate bodies and as one merged body."""

    client: int
    robots: list[int]
    shelves: list[int]
    merged: int


def quaternion_z(yaw: float) -> list[float]:
    """PyBullet's (x, y, z, w) quaternion of a turn about z."""
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


def build_bullet(shelves: list[StaticObstacle], xy: np.ndarray) -> Bullet:
    """Fixed box bodies, one compound body of all boxes, and robot cylinder bodies."""
    client = pb.connect(pb.DIRECT)
    ids = []
    for ob in shelves:
        half = [v / 2 for v in ob.shape.size]
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        ids.append(
            pb.createMultiBody(
                0,
                shape,
                basePosition=[ob.pose.x, ob.pose.y, half[2]],
                baseOrientation=quaternion_z(ob.pose.yaw),
                physicsClientId=client,
            )
        )
    compound = pb.createCollisionShapeArray(
        [pb.GEOM_BOX] * len(shelves),
        halfExtents=[[v / 2 for v in ob.shape.size] for ob in shelves],
        collisionFramePositions=[[ob.pose.x, ob.pose.y, ob.shape.size[2] / 2] for ob in shelves],
        collisionFrameOrientations=[quaternion_z(ob.pose.yaw) for ob in shelves],
        physicsClientId=client,
    )
    merged = pb.createMultiBody(0, compound, basePosition=[0, 0, 0], physicsClientId=client)
    cyl = pb.createCollisionShape(
        pb.GEOM_CYLINDER, radius=ROBOT.radius, height=ROBOT.height, physicsClientId=client
    )
    robots = [
        pb.createMultiBody(0, cyl, basePosition=[x, y, ROBOT.height / 2], physicsClientId=client)
        for x, y in xy
    ]
    return Bullet(client, robots, ids, merged)


def bullet_nearest(
    points_of: Callable[[int], list], robots: list[int]
) -> tuple[list[float], list[tuple[float, float]]]:
    """Per robot: the closest of the contact points ``points_of(robot)`` returns."""
    distances, points = [], []
    for r in robots:
        best = min(points_of(r), key=lambda c: c[8], default=None)
        if best is None:
            distances.append(math.inf)
            points.append((math.nan, math.nan))
        else:
            distances.append(best[8])
            points.append(best[6][:2])
    return distances, points


def bullet_per_body(b: Bullet) -> tuple[list[float], list[tuple[float, float]]]:
    """``getClosestPoints`` of each robot against each of the shelf bodies."""
    client, shelves, far = b.client, b.shelves, FAR

    def points_of(r: int) -> list:
        out = []
        for s in shelves:
            out.extend(pb.getClosestPoints(r, s, far, physicsClientId=client))
        return out

    return bullet_nearest(points_of, b.robots)


def bullet_merged(b: Bullet) -> tuple[list[float], list]:
    """``getClosestPoints`` of each robot against the one compound body holding every shelf."""
    client, merged, far = b.client, b.merged, FAR
    return bullet_nearest(
        lambda r: pb.getClosestPoints(r, merged, far, physicsClientId=client), b.robots
    )


# --------------------------------------------------------------------------- the run


def agreement(
    query: str,
    peer: str,
    ours: tuple[np.ndarray, np.ndarray],
    theirs: tuple[list[float], list],
    note: str = "",
) -> Agreement:
    """Largest distance and nearest-point differences where the peer gave an answer."""
    d = np.asarray(theirs[0], dtype=float)
    p = np.array([np.asarray(q, dtype=float)[:2] for q in theirs[1]])
    ok = np.isfinite(d)
    dd = np.abs(d[ok] - ours[0][ok])
    dp = np.hypot(*(p[ok] - ours[1][ok]).T)
    wrong = int((dd > WRONG_M).sum()) + int((~ok).sum())
    if wrong:
        note = f"{wrong} robots off by more than {WRONG_M * 1e3:g} mm or unanswered. {note}"
    return Agreement(
        query,
        peer,
        float(dd.max()) if dd.size else math.nan,
        float(dp.max()) if dp.size else None,
        int(ok.sum()),
        note.strip(),
    )


def run(args: argparse.Namespace) -> Report:
    """Build the world for each peer, check the answers agree, then time every query."""
    shelves = shelf_layout(args.shelves, SEED)
    scene = CollisionScene(StaticScene(shelves))
    xy = robot_positions(scene, args.robots, SEED)
    for i, (x, y) in enumerate(xy):
        scene.add_robot(f"r{i}", ROBOT, x, y)
    raw = build_raw(shelves, xy)
    bullet = build_bullet(shelves, xy)
    report = Report(
        environment(["numpy", "python-fcl", "pybullet"]),
        {
            "floor_m": list(FLOOR),
            "shelves": len(shelves),
            "robots": len(xy),
            "robot_radius_m": ROBOT.radius,
            "robot_height_m": ROBOT.height,
            "seed": SEED,
        },
    )

    progress("checking that the peers agree")
    _, ours_d, ours_p = scene.robot_static_distances()
    ours = (ours_d, ours_p)
    report.agreement += [
        agreement("distances", "raw python-fcl", ours, raw_distances(raw)),
        agreement("distances", "pybullet, 200 bodies", ours, bullet_per_body(bullet)),
        agreement("distances", "pybullet, merged body", ours, bullet_merged(bullet)),
    ]
    ours_contacts = scene.robot_static_contacts()
    raw_pairs = len(raw_contacts(raw))
    report.agreement.append(
        Agreement(
            "broadphase",
            "raw python-fcl",
            0.0 if len(ours_contacts) == raw_pairs else math.inf,
            None,
            raw_pairs,
            f"contact pairs: ours {len(ours_contacts)}, raw {raw_pairs}",
        )
    )

    reps, fast = args.repeats, args.repeats * 5
    progress("timing (a) robot-to-static distances")
    rows_a = [
        ("ours", lambda: scene.robot_static_distances(), reps, 1, ""),
        ("raw python-fcl", lambda: raw_distances(raw), reps, 1, ""),
        ("pybullet, 200 bodies", lambda: bullet_per_body(bullet), max(3, reps // 20), 1,
         f"{len(xy)} x {len(shelves)} getClosestPoints calls"),
        ("pybullet, merged body", lambda: bullet_merged(bullet), max(5, reps // 5), 1,
         f"{len(xy)} calls on one compound of {len(shelves)} boxes, maxDistance {FAR:g} m"),
    ]  # fmt: skip
    add_rows(report, "(a) distances", rows_a)

    progress("timing (b) broadphase robot-vs-static collision")
    rows_b = [
        ("ours", lambda: scene.robot_static_contacts(), fast, 100, ""),
        ("raw python-fcl", lambda: raw_contacts(raw), fast, 100, "manager-vs-manager collide"),
    ]
    add_rows(report, "(b) broadphase", rows_b)

    progress("timing (c) moving every robot")
    shift = np.array([0.001, 0.0])
    moved = [xy, xy + shift]
    xyz = [np.c_[m, np.full(len(m), ROBOT.height / 2)] for m in moved]
    tick = iter(range(1 << 62))

    def ours_move() -> None:
        scene.set_robot_poses(moved[next(tick) & 1])
        scene.robot_static_contacts()

    def raw_move_collide() -> None:
        raw_move(raw, xyz[next(tick) & 1])
        raw_contacts(raw)

    rows_c = [
        ("ours", ours_move, fast, 20, "set_robot_poses + robot_static_contacts"),
        ("raw python-fcl", raw_move_collide, fast, 20, "setTranslation x N + update + collide"),
    ]
    add_rows(report, "(c) move + broadphase", rows_c)
    pb.disconnect(bullet.client)
    return report


def add_rows(report: Report, query: str, rows: list[tuple]) -> None:
    """Time each peer of one query; ours' row gets the ratio to each peer."""
    measured = []
    for peer, fn, runs, calls, note in rows:
        median, best = time_it(fn, runs, calls)
        measured.append(Row(query, peer, runs, calls, median, best, None, note))
        progress(f"{query}: {peer} {median:.4f} ms")
    ours = measured[0]
    for row in measured[1:]:
        row.ratio = ours.median_ms / row.median_ms
    report.rows.extend(measured)


# --------------------------------------------------------------------------- output


def render(report: Report) -> str:
    """The human-readable report: the table, then the agreement checks."""
    env, lay = report.environment, report.layout
    lines = [
        f"Collision benchmark  python {env['python']}  numpy {env['numpy']}  python-fcl"
        f" {env['python-fcl']}  pybullet {env['pybullet']}",
        f"CPU: {env['cpu']} ({env['cpus']} logical)",
        f"World: {lay['shelves']} box shelves on {lay['floor_m'][0]:g} x {lay['floor_m'][1]:g} m,"
        f" {lay['robots']} robots (cylinders r {lay['robot_radius_m']:g} m,"
        f" h {lay['robot_height_m']:g} m) in free space, seed {lay['seed']}",
        "",
    ]
    header = f"{'query':<24}{'peer':<30}{'runs':>6}{'median ms':>12}{'min ms':>10}{'ours/peer':>11}"
    lines += grouped_lines(
        header,
        report.rows,
        lambda row: row.query,
        lambda row: (
            f"{row.query:<24}{row.peer:<30}{row.runs:>6}{row.median_ms:>12.4f}"
            f"{row.min_ms:>10.4f}{'' if row.ratio is None else f'{row.ratio:.2f}x':>11}"
        ),
    )
    lines += [
        "",
        "median ms is per call (per tick for all robots); runs of (b) and (c) time batches of",
        "100 and 20 calls. ours/peer = our median / the peer's median (below 1: ours is faster).",
    ]
    notes = [(r.query, r.peer, r.note) for r in report.rows if r.note]
    for query, peer, note in notes:
        lines.append(f"  {query} {peer}: {note}")
    lines += ["", "Agreement with ours (distances in m; points on the obstacle, xy):"]
    for a in report.agreement:
        point = "-" if a.max_point_m is None else f"{a.max_point_m:.2e}"
        extra = f"  ({a.note})" if a.note else ""
        lines.append(
            f"  {a.query:<11} {a.peer:<30} max |d diff| {a.max_abs_distance_m:.2e}"
            f"  max point diff {point}  answered {a.answered}{extra}"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Parse options, run, print, and optionally write JSON."""
    parser = argparse.ArgumentParser(
        description="Benchmark CollisionScene against raw python-fcl and PyBullet."
    )
    parser.add_argument("--repeats", type=int, default=200, help="timed runs per peer (200)")
    parser.add_argument("--robots", type=int, default=50, help="robots (50)")
    parser.add_argument("--shelves", type=int, default=200, help="box shelves (200)")
    parser.add_argument("--json", type=Path, help="also write the results as JSON here")
    args = parser.parse_args(argv)
    if args.repeats < 1 or args.robots < 1 or args.shelves < 1:
        parser.error("--repeats, --robots and --shelves must be >= 1")
    report = run(args)
    print(render(report))
    save_json(args.json, asdict(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
