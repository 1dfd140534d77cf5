"""The PyBullet simulation on real DIRECT clients: lidar, poses, wheels, contacts, lifetime."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator

import numpy as np
import pytest
from box_helpers import distance

from robots.kinematics import Command
from robots.lidar import Scan
from robots.spec import SPECS, LidarSpec, RobotSpec
from robots.urdf_paths import RobotModelError
from runner import scenarios
from runner.env.backends import box_edges, lidar_for
from runner.sim import (
    FENCE,
    FENCE_THICKNESS,
    FLOOR,
    RAY_BATCH,
    RAY_START_GAP,
    STATIC,
    Sim,
    SimError,
)
from runner.sim.bullet import pb
from worlds.errors import AisleError
from worlds.routes import route_pose
from worlds.scenario import (
    BoxShape,
    CylinderShape,
    Floor,
    MovingObstacle,
    PolygonShape,
    Pose2D,
    Scenario,
    StaticObstacle,
)
from worlds.world import World, build_world

DIFFBOT, PICKER, TUGGER, POINT = (SPECS[n] for n in ("diffbot", "picker", "tugger", "point"))
ALL_SPECS = [DIFFBOT, PICKER, TUGGER, POINT]
PERSON = MovingObstacle("person", CylinderShape(0.3, 1.8), ((0.0, 0.0), (1.0, 0.0)), 1.0)
FORKLIFT = MovingObstacle("forklift", BoxShape((2.0, 1.0, 2.0)), ((0.0, 0.0), (1.0, 0.0)), 1.0)
MESH_TOL = 1e-6  # m: the static mesh and the 2-D footprints describe the same faces exactly
# Bullet casts rays at convex bodies (robots, moving obstacles) iteratively: about 1 mm off
# head-on, up to 1 cm where a ray grazes a cylinder.
HEAD_ON_TOL = 2e-3
CONVEX_TOL = 1e-2
ELL = ((0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (1.0, 1.0), (1.0, 3.0), (0.0, 3.0))


def _world(*obstacles: StaticObstacle, size: tuple[float, float] = (20.0, 20.0)) -> World:
    """A hand-made world: a floor with the given static obstacles and nothing else."""
    return build_world(Scenario("hand_made", 0, Floor(size), tuple(obstacles), (), ()))


@pytest.fixture(scope="module")
def small() -> World:
    """The shipped warehouse_small world."""
    return scenarios.load("warehouse_small")


@pytest.fixture
def empty() -> Iterator[Sim]:
    """A kinematic simulation of an empty 20 m x 20 m floor with no edge: nothing to see."""
    with Sim(_world(), fence=False) as sim:
        yield sim


def _free_poses(world: World, radius: float, count: int, seed: int) -> list[Pose2D]:
    """Seeded poses on the floor at least 5 cm clear of every static obstacle."""
    rng = np.random.default_rng(seed)
    w, h = world.scenario.floor.size
    poses: list[Pose2D] = []
    while len(poses) < count:
        m = radius + 0.05  # as clear of the floor's edge as of obstacles
        x, y = rng.uniform(m, w - m), rng.uniform(m, h - m)
        if world.collision.nearest_static(radius, 0.5, (x, y)).distance > 0.05:
            poses.append(Pose2D(float(x), float(y), float(rng.uniform(-math.pi, math.pi))))
    return poses


def _assert_same_sweep(ours: Scan, model: Scan, tol: float = MESH_TOL) -> None:
    """Two sweeps agree: same beams, same beams hit, ranges and points within ``tol``."""
    np.testing.assert_allclose(ours.angles, model.angles, atol=1e-12)
    assert np.array_equal(np.isinf(ours.ranges), np.isinf(model.ranges))
    hit = np.isfinite(model.ranges)
    np.testing.assert_allclose(ours.ranges[hit], model.ranges[hit], atol=tol)
    assert np.array_equal(ours.beam_index, model.beam_index)
    np.testing.assert_allclose(ours.points, model.points, atol=tol)


def _beam0(sim: Sim, robot_id: str, spec: RobotSpec, pose: Pose2D) -> float:
    """The range of beam 0 (straight ahead) of one robot's scan."""
    return float(sim.scan([robot_id], [spec], [pose])[0].ranges[0])


def _ahead(pose: Pose2D, d: float, turn: float = 0.0) -> Pose2D:
    """The pose ``d`` metres along ``pose``'s heading, turned by ``turn``."""
    return Pose2D(pose.x + d * math.cos(pose.yaw), pose.y + d * math.sin(pose.yaw), pose.yaw + turn)


# --------------------------------------------------------------------------- lidar


@pytest.mark.parametrize("spec", [DIFFBOT, PICKER], ids=lambda s: s.name)
def test_lidar_agrees_with_the_2d_model_on_warehouse_small(small: World, spec: RobotSpec) -> None:
    model = lidar_for(small)
    poses = _free_poses(small, spec.radius, 40, seed=3)
    hits = 0
    with Sim(small) as sim:
        sim.add_robot("r", spec, poses[0])
        for pose in poses:
            sim.set_robot_pose("r", pose)
            (ours,) = sim.scan(["r"], [spec], [pose])
            _assert_same_sweep(ours, model.scan(pose, spec.lidar))
            hits += len(ours.beam_index)
    assert hits > 0.3 * len(poses) * spec.lidar.beams  # shelves and walls were in view


def test_lidar_agrees_on_turned_boxes_and_polygons() -> None:
    world = _world(
        StaticObstacle("turned", BoxShape((3.0, 0.6, 1.5)), Pose2D(6.0, 10.0, 0.7)),
        StaticObstacle("ell", PolygonShape(ELL, 1.0), Pose2D(12.0, 6.0, -0.4)),
    )
    model = lidar_for(world)  # the obstacles and the floor edges, as the fence
    spec = dataclasses.replace(DIFFBOT, lidar=LidarSpec(180, 12.0))
    seen = 0
    with Sim(world) as sim:
        sim.add_robot("r", spec, Pose2D(1.0, 1.0))
        for pose in _free_poses(world, spec.radius, 15, seed=5):
            sim.set_robot_pose("r", pose)
            (ours,) = sim.scan(["r"], [spec], [pose])
            _assert_same_sweep(ours, model.scan(pose, spec.lidar))
            seen += len(ours.beam_index)
    assert seen > 100


def test_a_shelf_ahead_is_at_its_face_distance(small: World) -> None:
    shelf = next(ob for ob in small.scenario.obstacles if ob.name == "shelf_1")
    pose = Pose2D(shelf.pose.x, shelf.pose.y - 2.0, math.pi / 2)  # facing the shelf's long side
    with Sim(small) as sim:
        sim.add_robot("r", DIFFBOT, pose)
        assert _beam0(sim, "r", DIFFBOT, pose) == pytest.approx(
            distance((pose.x, pose.y), shelf), abs=MESH_TOL
        )


def test_range_is_measured_from_the_centre_up_to_the_lidar_range() -> None:
    reach = DIFFBOT.lidar.range
    wall = StaticObstacle("wall", BoxShape((0.2, 10.0, 2.0)), Pose2D(10.1, 10.0))  # face x = 10
    with Sim(_world(wall)) as sim:
        near = Pose2D(10.0 - (reach - 0.05), 10.0)
        far = Pose2D(10.0 - (reach + 0.05), 10.0)
        sim.add_robot("r", DIFFBOT, near)
        assert _beam0(sim, "r", DIFFBOT, near) == pytest.approx(reach - 0.05, abs=MESH_TOL)
        sim.set_robot_pose("r", far)
        assert _beam0(sim, "r", DIFFBOT, far) == math.inf


@pytest.mark.parametrize("spec", ALL_SPECS, ids=lambda s: s.name)
def test_a_robot_never_sees_itself(empty: Sim, small: World, spec: RobotSpec) -> None:
    pose = Pose2D(10.0, 10.0, 0.3)
    empty.add_robot("r", spec, pose)
    (scan,) = empty.scan(["r"], [spec], [pose])
    assert len(scan.ranges) == spec.lidar.beams
    assert np.all(np.isinf(scan.ranges)) and scan.points.shape == (0, 2)
    with Sim(small) as sim:
        poses = _free_poses(small, spec.radius, 10, seed=11)
        sim.add_robot("r", spec, poses[0])
        for p in poses:
            sim.set_robot_pose("r", p)
            (scan,) = sim.scan(["r"], [spec], [p])
            assert np.all(scan.ranges >= spec.radius + RAY_START_GAP)


@pytest.mark.parametrize(
    ("spec", "other"), [(DIFFBOT, PICKER), (PICKER, POINT), (TUGGER, DIFFBOT), (POINT, TUGGER)]
)
def test_another_robot_ahead_is_seen_at_the_right_range(
    empty: Sim, spec: RobotSpec, other: RobotSpec
) -> None:
    me = Pose2D(6.0, 7.0, 0.8)
    you = _ahead(me, 2.0, math.pi)  # facing back at me
    empty.add_robot("me", spec, me)
    empty.add_robot("you", other, you)
    mine, yours = empty.scan(["me", "you"], [spec, other], [me, you])
    assert mine.ranges[0] == pytest.approx(2.0 - other.radius, abs=HEAD_ON_TOL)
    assert yours.ranges[0] == pytest.approx(2.0 - spec.radius, abs=HEAD_ON_TOL)
    surface = _ahead(me, 2.0 - other.radius)
    np.testing.assert_allclose(mine.points[0], [surface.x, surface.y], atol=HEAD_ON_TOL)
    assert mine.beam_index[0] == 0
    # Nothing else on the floor: the beams that miss the other robot see nothing.
    assert 0 < len(mine.beam_index) < spec.lidar.beams // 4


def test_moving_obstacles_are_seen_where_they_are_set(empty: Sim) -> None:
    me = Pose2D(10.0, 10.0, -0.5)
    empty.add_robot("me", DIFFBOT, me)
    empty.add_moving(PERSON, _ahead(me, 3.0))
    assert _beam0(empty, "me", DIFFBOT, me) == pytest.approx(2.7, abs=HEAD_ON_TOL)
    # A forklift turned square to the beam shows its 1 m wide end face at half its length.
    empty.add_moving(FORKLIFT, _ahead(me, 2.5))
    assert _beam0(empty, "me", DIFFBOT, me) == pytest.approx(1.5, abs=HEAD_ON_TOL)
    empty.set_moving_pose("forklift", _ahead(me, 2.5, math.pi / 2))  # now its long side
    assert _beam0(empty, "me", DIFFBOT, me) == pytest.approx(2.0, abs=HEAD_ON_TOL)
    empty.set_moving_pose("forklift", Pose2D(1.5, 1.5))
    empty.set_moving_pose("person", Pose2D(18.0, 18.0))
    assert _beam0(empty, "me", DIFFBOT, me) == math.inf


def test_one_batched_scan_sees_robots_people_and_shelves(small: World) -> None:
    robots = small.scenario.robots
    specs = [SPECS[r.spec] for r in robots]
    poses = [r.start for r in robots]
    person = small.scenario.moving[0]
    at = route_pose(person, 2.0)
    model = lidar_for(small)
    with Sim(small) as sim:
        for robot, spec in zip(robots, specs, strict=True):
            sim.add_robot(robot.id, spec, robot.start)
        sim.add_moving(person, at)
        batched = sim.scan([r.id for r in robots], specs, poses)
        for i, (robot, spec, pose) in enumerate(zip(robots, specs, poses, strict=True)):
            others = [
                (p.x, p.y, s.radius)
                for j, (p, s) in enumerate(zip(poses, specs, strict=True))
                if j != i
            ]
            others.append((at.x, at.y, person.shape.radius))
            expected = model.scan(pose, spec.lidar, extra_circles=others)
            _assert_same_sweep(batched[i], expected, CONVEX_TOL)
            (alone,) = sim.scan([robot.id], [spec], [pose])
            np.testing.assert_array_equal(alone.ranges, batched[i].ranges)
    assert sum(np.isfinite(s.ranges).sum() for s in batched) > 20


def test_scans_of_more_rays_than_one_batch_are_split(small: World) -> None:
    # PyBullet's own limit exactly, which it would answer one ray short.
    spec = dataclasses.replace(DIFFBOT, lidar=LidarSpec((RAY_BATCH + 1) // 2, 6.0))
    robots = small.scenario.robots[:2]
    poses = [r.start for r in robots]
    with Sim(small) as sim:
        for robot in robots:
            sim.add_robot(robot.id, spec, robot.start)
        both = sim.scan([r.id for r in robots], [spec, spec], poses, num_threads=0)
        for robot, pose, scan in zip(robots, poses, both, strict=True):
            (alone,) = sim.scan([robot.id], [spec], [pose])
            np.testing.assert_array_equal(scan.ranges, alone.ranges)
            assert np.isfinite(scan.ranges).sum() > spec.lidar.beams // 4


def test_scan_rejects_mismatched_or_unknown_robots(empty: Sim) -> None:
    empty.add_robot("r", DIFFBOT, Pose2D(1.0, 1.0))
    with pytest.raises(SimError, match="one spec and pose per robot"):
        empty.scan(["r"], [DIFFBOT, DIFFBOT], [Pose2D(1.0, 1.0)])
    with pytest.raises(SimError, match="no robot 'ghost'"):
        empty.scan(["ghost"], [DIFFBOT], [Pose2D(1.0, 1.0)])
    short = dataclasses.replace(DIFFBOT, lidar=LidarSpec(36, 0.3))
    with pytest.raises(SimError, match="range must exceed"):
        empty.scan(["r"], [short], [Pose2D(1.0, 1.0)])
    assert empty.scan([], [], []) == []


# --------------------------------------------------------------------------- poses


@pytest.mark.parametrize("spec", ALL_SPECS, ids=lambda s: s.name)
@pytest.mark.parametrize("yaw", [0.0, 1.0, -2.5, math.pi, -math.pi + 1e-9])
def test_kinematic_pose_and_velocity_round_trip(small: World, spec: RobotSpec, yaw: float) -> None:
    with Sim(small) as sim:
        sim.add_robot("r", spec, Pose2D(3.0, 3.0))
        pose, cmd = Pose2D(2.5, 13.0, yaw), Command(0.7, -0.4)
        sim.set_robot_pose("r", pose, cmd)
        got = sim.robot_pose("r")
        assert (got.x, got.y) == pytest.approx((pose.x, pose.y), abs=1e-12)
        assert math.remainder(got.yaw - yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
        vel = sim.robot_velocity("r")
        assert (vel.v, vel.omega) == pytest.approx((0.7, -0.4), abs=1e-12)
        sim.set_robot_pose("r", pose)
        assert sim.robot_velocity("r") == Command(0.0, 0.0)


def test_kinematic_bodies_coast_at_the_given_velocity(empty: Sim) -> None:
    start = Pose2D(5.0, 5.0, 0.6)
    empty.add_robot("r", DIFFBOT, start)
    empty.set_robot_pose("r", start, Command(1.0, 0.5))
    empty.step(24)  # 0.1 s without gravity, floor contact or damping
    got = empty.robot_pose("r")
    ahead = _ahead(start, 0.1)
    assert (got.x, got.y) == pytest.approx((ahead.x, ahead.y), abs=1e-6)
    assert got.yaw == pytest.approx(0.65, abs=1e-6)


# --------------------------------------------------------------------------- wheels


def _settled(spec: RobotSpec, pose: Pose2D) -> Sim:
    """A wheels-mode simulation on an empty floor with one robot settled on its wheels."""
    sim = Sim(_world(), drive="wheels")
    sim.add_robot("r", spec, pose)
    sim.step(120)
    return sim


@pytest.mark.parametrize("spec", ALL_SPECS, ids=lambda s: s.name)
def test_wheels_drive_forward_at_the_commanded_speed(spec: RobotSpec) -> None:
    with _settled(spec, Pose2D(5.0, 5.0, 0.4)) as sim:
        rest = sim.robot_pose("r")
        assert (rest.x, rest.y, rest.yaw) == pytest.approx((5.0, 5.0, 0.4), abs=1e-3)
        sim.command_wheels("r", Command(0.5, 0.0))
        sim.step(480)  # 2 s to reach speed
        a = sim.robot_pose("r")
        sim.step(240)
        b = sim.robot_pose("r")
        assert math.dist((a.x, a.y), (b.x, b.y)) == pytest.approx(0.5, rel=0.03)
        assert math.atan2(b.y - a.y, b.x - a.x) == pytest.approx(b.yaw, abs=0.02)
        assert b.yaw == pytest.approx(0.4, abs=0.2)
        vel = sim.robot_velocity("r")
        assert vel.v == pytest.approx(0.5, rel=0.03) and abs(vel.omega) < 0.02


@pytest.mark.parametrize("omega", [0.8, -0.8])
def test_wheels_turn_counter_clockwise_for_positive_omega(omega: float) -> None:
    with _settled(DIFFBOT, Pose2D(5.0, 5.0, 0.0)) as sim:
        sim.command_wheels("r", Command(0.0, omega))
        sim.step(240)
        a = sim.robot_pose("r")
        sim.step(240)
        b = sim.robot_pose("r")
        turned = math.remainder(b.yaw - a.yaw, 2 * math.pi)
        assert turned == pytest.approx(omega, rel=0.05)
        assert math.dist((a.x, a.y), (b.x, b.y)) < 0.02  # on the spot
        assert sim.robot_velocity("r").omega == pytest.approx(omega, rel=0.05)


def test_command_wheels_needs_the_wheels_mode(empty: Sim) -> None:
    empty.add_robot("r", DIFFBOT, Pose2D(1.0, 1.0))
    with pytest.raises(SimError, match="needs drive='wheels'"):
        empty.command_wheels("r", Command(0.5, 0.0))
    with pytest.raises(SimError, match="drive must be"):
        Sim(_world(), drive="hover")  # type: ignore[arg-type]


# --------------------------------------------------------------------------- contacts


@pytest.mark.parametrize("drive", ["kinematic", "wheels"])
def test_overlapping_robots_report_a_contact_pair(small: World, drive: str) -> None:
    with Sim(small, drive=drive) as sim:  # type: ignore[arg-type]
        sim.add_robot("b", DIFFBOT, Pose2D(2.0, 6.0))
        sim.add_robot("a", DIFFBOT, Pose2D(2.5, 6.0))
        sim.add_robot("c", DIFFBOT, Pose2D(2.0, 12.0))
        assert sim.contact_pairs() == [("a", "b")]  # ordered by id; the floor is left out
        sim.set_robot_pose("a", Pose2D(2.65, 6.0))
        assert sim.contact_pairs() == []


def test_the_floor_edge_is_a_wall_the_lidar_sees() -> None:
    with Sim(_world(size=(5.5, 4.0))) as sim:
        sim.add_robot("r", DIFFBOT, Pose2D(1.0, 2.0, math.pi))
        west = sim.scan(["r"], [DIFFBOT], [Pose2D(1.0, 2.0, math.pi)])[0]
        assert west.ranges[0] == pytest.approx(1.0, abs=1e-6)  # the fence's inner face at x = 0
        assert np.isfinite(west.ranges).all()  # walled in on every side
    with Sim(_world(size=(5.5, 4.0)), fence=False) as sim:
        sim.add_robot("r", DIFFBOT, Pose2D(1.0, 2.0, math.pi))
        assert np.isinf(sim.scan(["r"], [DIFFBOT], [Pose2D(1.0, 2.0, math.pi)])[0].ranges).all()
    assert FENCE_THICKNESS > 0


def test_without_contacts_robots_touch_nothing_but_rays_still_see_them(small: World) -> None:
    with Sim(small, contacts=False) as sim:
        sim.add_robot("a", DIFFBOT, Pose2D(0.4, 3.0))  # into the west wall
        sim.add_robot("b", DIFFBOT, Pose2D(0.8, 3.0))  # overlapping a
        sim.add_moving(PERSON, Pose2D(1.0, 4.5))
        sim.step(24)
        assert sim.contact_pairs() == []
        assert sim.robot_pose("b").x == pytest.approx(0.8, abs=1e-9)  # nothing pushed it
        seen = sim.scan(["b"], [DIFFBOT], [Pose2D(2.5, 3.0, math.pi)])[0]
        assert seen.ranges[0] == pytest.approx(2.5 - 0.8 - DIFFBOT.radius, abs=2e-3)
    with pytest.raises(SimError, match="wheels"):
        Sim(small, drive="wheels", contacts=False)


def test_contacts_with_the_static_mesh_and_moving_obstacles(small: World) -> None:
    with Sim(small) as sim:
        sim.add_robot("r", DIFFBOT, Pose2D(0.4, 3.0))  # 0.1 m into the west wall
        sim.add_robot("s", DIFFBOT, Pose2D(8.0, 3.0))
        sim.add_moving(PERSON, Pose2D(8.5, 3.0))
        assert sim.contact_pairs() == [("r", STATIC), ("s", "person")]
        # Teleported clear, the old contacts must not follow the bodies.
        sim.set_robot_pose("r", Pose2D(0.8, 3.0))
        sim.set_moving_pose("person", Pose2D(8.7, 3.0))
        assert sim.contact_pairs() == []
        sim.set_moving_pose("person", Pose2D(8.55, 3.1))
        assert sim.contact_pairs() == [("s", "person")]


# --------------------------------------------------------------------------- lifetime


def test_body_ids_name_every_body(small: World) -> None:
    with Sim(small) as sim:
        robot = sim.add_robot("r", DIFFBOT, Pose2D(2.0, 6.0))
        moving = sim.add_moving(PERSON, Pose2D(12.0, 3.5))
        ids = sim.body_ids
        assert ids["r"] == robot and ids["person"] == moving
        assert set(ids) == {"r", "person", STATIC, FLOOR, FENCE}
        assert len(set(ids.values())) == 5
        with pytest.raises(TypeError):
            ids["r"] = 7  # type: ignore[index]
    with Sim(_world()) as bare:
        assert STATIC not in bare.body_ids  # no static obstacles, no mesh body


def test_names_and_specs_are_checked(empty: Sim) -> None:
    empty.add_robot("r", DIFFBOT, Pose2D(1.0, 1.0))
    with pytest.raises(SimError, match="'r' is already"):
        empty.add_robot("r", POINT, Pose2D(3.0, 3.0))
    with pytest.raises(SimError, match="'r' is already"):
        empty.add_moving(dataclasses.replace(PERSON, name="r"), Pose2D(3.0, 3.0))
    with pytest.raises(RobotModelError, match="'hovercraft'"):
        empty.add_robot("h", dataclasses.replace(DIFFBOT, name="hovercraft"), Pose2D(5.0, 5.0))
    with pytest.raises(SimError, match="no robot 'x'"):
        empty.robot_pose("x")
    with pytest.raises(SimError, match="no moving obstacle 'x'"):
        empty.set_moving_pose("x", Pose2D(1.0, 1.0))
    with pytest.raises(SimError, match="non-negative integer"):
        empty.step(-1)


def test_close_is_idempotent_and_later_calls_fail_clearly() -> None:
    sim = Sim(_world())
    sim.add_robot("r", DIFFBOT, Pose2D(1.0, 1.0))
    sim.close()
    sim.close()
    assert sim.closed
    with pytest.raises(SimError, match="closed") as info:
        sim.robot_pose("r")
    assert isinstance(info.value, AisleError)
    with pytest.raises(SimError, match="closed"):
        _ = sim.client_id
    with Sim(_world()) as other:
        pass
    assert other.closed
    other.close()


def test_two_sims_coexist(small: World) -> None:
    me = Pose2D(2.0, 12.0, 0.0)
    with Sim(small) as a, Sim(small) as b:
        assert a.client_id != b.client_id
        for sim in (a, b):
            sim.add_robot("me", DIFFBOT, me)
        a.add_robot("you", DIFFBOT, _ahead(me, 1.5))
        assert _beam0(a, "me", DIFFBOT, me) == pytest.approx(1.2, abs=HEAD_ON_TOL)
        b_sees = _beam0(b, "me", DIFFBOT, me)
        assert b_sees > 1.5
        a.close()
        assert _beam0(b, "me", DIFFBOT, me) == b_sees
        got = b.robot_pose("me")
        assert (got.x, got.y, got.yaw) == pytest.approx((me.x, me.y, me.yaw), abs=1e-12)


# --------------------------------------------------------------------------- without contacts


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_without_contacts_robots_and_movers_are_hit_exactly_in_closed_form(
    small: World, seed: int
) -> None:
    """Robots and movers drawn only are seen as their exact outlines: the sweep matches the
    2-D model (footprints, discs, box edges) as closely as the static mesh alone does."""
    rng = np.random.default_rng(seed)
    tall = [DIFFBOT, PICKER, TUGGER]  # the point's low lidar would see the others' wheels
    specs = [tall[i] for i in rng.integers(0, len(tall), 8)]
    # Apart from each other, so that no ray starts inside another body (where the 2-D model
    # sees the far side and a ray test sees nothing).
    bodies: list[tuple[Pose2D, float]] = []
    for i, r in enumerate([s.radius for s in specs] + [PERSON.shape.radius, 1.2]):
        pose = _free_poses(small, r, 1, seed=100 * seed + i)[0]
        while any(math.dist((pose.x, pose.y), (p.x, p.y)) < r + q + 0.4 for p, q in bodies):
            pose = _free_poses(small, r, 1, seed=int(rng.integers(1 << 30)))[0]
        bodies.append((pose, r))
    poses = [p for p, _ in bodies[: len(specs)]]
    person, lift = bodies[-2][0], bodies[-1][0]
    model = lidar_for(small)
    heights = {s.lidar.mount_height for s in specs}
    with Sim(small, contacts=False, lidar_heights=heights) as sim:
        for i, (spec, pose) in enumerate(zip(specs, poses, strict=True)):
            sim.add_robot(f"r{i}", spec, Pose2D(0.5 + i, 0.5))
            sim.set_robot_pose(f"r{i}", pose)  # moved after loading, as in an episode
        sim.add_moving(PERSON, person)
        sim.add_moving(FORKLIFT, Pose2D(1.0, 1.0))
        sim.set_moving_pose("forklift", lift)
        scans = sim.scan([f"r{i}" for i in range(len(specs))], specs, poses)
        edges = box_edges(lift, *FORKLIFT.shape.size[:2])
        for i, (spec, pose) in enumerate(zip(specs, poses, strict=True)):
            others = [(p, s) for j, (p, s) in enumerate(zip(poses, specs, strict=True)) if j != i]
            discs = [(p.x, p.y, s.radius) for p, s in others]
            discs.append((person.x, person.y, PERSON.shape.radius))
            expected = model.scan(pose, spec.lidar, extra_circles=discs, extra_segments=edges)
            _assert_same_sweep(scans[i], expected, MESH_TOL)
        assert sum(np.isfinite(s.ranges).sum() for s in scans) > 50
        # The bodies are where they were put when PyBullet is asked.
        got = sim.robot_pose("r3")
        assert (got.x, got.y, got.yaw) == pytest.approx((poses[3].x, poses[3].y, poses[3].yaw))


def test_a_low_lidar_keeps_bullet_for_robots_whose_wheels_it_would_see(small: World) -> None:
    """A tugger's wheels reach above a point robot's lidar: in a fleet with point robots the
    tugger keeps its shapes and PyBullet's ray test sees them."""
    with Sim(small, contacts=False, lidar_heights={POINT.lidar.mount_height}) as sim:
        sim.add_robot("t", TUGGER, Pose2D(5.0, 3.0))
        sim.add_robot("d", DIFFBOT, Pose2D(8.0, 3.0))
        assert pb.getCollisionShapeData(sim.body_ids["t"], -1, physicsClientId=sim.client_id)
        assert not pb.getCollisionShapeData(sim.body_ids["d"], -1, physicsClientId=sim.client_id)
        me = Pose2D(5.0, 1.5, math.pi / 2)  # facing the tugger's side
        sim.add_robot("p", POINT, me)
        assert _beam0(sim, "p", POINT, me) == pytest.approx(1.5 - TUGGER.radius, abs=HEAD_ON_TOL)


def test_without_contacts_nothing_is_stepped_and_bodies_have_no_shapes(small: World) -> None:
    with Sim(small, contacts=False) as sim:
        sim.add_robot("r", DIFFBOT, Pose2D(3.0, 3.0))
        sim.add_moving(PERSON, Pose2D(6.0, 3.0))
        body = sim.body_ids["r"]
        # Drawn only: nothing for Bullet's ray test to pay for.
        for link in range(-1, 4):
            assert not pb.getCollisionShapeData(body, link, physicsClientId=sim.client_id)
        sim.set_robot_pose("r", Pose2D(3.0, 3.0), Command(1.0, 0.0))
        sim.step(240)
        assert sim.robot_pose("r").x == pytest.approx(3.0, abs=1e-12)  # no physics moved it


@pytest.mark.parametrize("corner", [(9.0, 9.5), (11.0, 10.5), (9.0, 10.5), (11.0, 9.5)])
def test_rays_through_a_shelf_corner_are_cast_and_see_it(corner: tuple[float, float]) -> None:
    """Without contacts a ray is cast only where it meets the static world's outline; one
    aimed exactly at a corner, where a 2-D test could round either way, is still cast."""
    world = _world(StaticObstacle("shelf", BoxShape((2.0, 1.0, 2.0)), Pose2D(10.0, 10.0)))
    me = Pose2D(6.0, 7.0, math.atan2(corner[1] - 7.0, corner[0] - 6.0))
    with Sim(world, contacts=False) as bare, Sim(world) as full:
        for sim in (bare, full):
            sim.add_robot("r", DIFFBOT, me)
        skipped, cast = _beam0(bare, "r", DIFFBOT, me), _beam0(full, "r", DIFFBOT, me)
    reach = math.dist(corner, (me.x, me.y))
    if cast < reach + 0.01:  # PyBullet's own test meets the corner (or the face before it)
        assert skipped == pytest.approx(cast, abs=1e-9)
    assert math.isfinite(skipped) == math.isfinite(cast)
