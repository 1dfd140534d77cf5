"""The FCL collision scene against analytic answers for boxes, cylinders and polygons."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from worlds.collision import CollisionScene
from worlds.scenario import (
    BoxShape,
    CylinderShape,
    Floor,
    MeshShape,
    MovingObstacle,
    PolygonShape,
    Pose2D,
    RobotConfig,
    RobotFootprint,
    Scenario,
    StaticObstacle,
)
from worlds.static_scene import StaticScene
from worlds.world import build_world

R, H = 0.3, 0.4
ROBOT = RobotFootprint(R, H)
TOL = 1e-5  # FCL's GJK distances are good to about a micrometre

BOX = StaticObstacle("box", BoxShape((2.0, 1.0, 2.0)), Pose2D(0.0, 0.0, 0.0))
TURNED = StaticObstacle("turned", BoxShape((2.0, 2.0, 1.0)), Pose2D(10.0, 0.0, math.pi / 4))
PILLAR = StaticObstacle("pillar", CylinderShape(0.5, 3.0), Pose2D(5.0, 0.0))
DESK = StaticObstacle(
    "desk", PolygonShape(((0, 0), (4, 0), (4, 1), (1, 1), (1, 3), (0, 3)), 0.8), Pose2D(0, 10)
)


@pytest.fixture
def scene() -> CollisionScene:
    return CollisionScene(StaticScene([BOX, TURNED, PILLAR, DESK]))


@pytest.mark.parametrize(
    ("xy", "hits"),
    [
        ((1.29, 0.0), ["box"]),  # 1 cm into the box's +x face
        ((1.31, 0.0), []),
        ((0.0, 0.79), ["box"]),
        ((0.0, 0.81), []),
        ((1.0 + 0.29 / math.sqrt(2), 0.5 + 0.29 / math.sqrt(2)), ["box"]),  # at the corner
        ((1.0 + 0.31 / math.sqrt(2), 0.5 + 0.31 / math.sqrt(2)), []),
        ((5.79, 0.0), ["pillar"]),
        ((5.0, 0.81), []),
        ((0.0, 0.0), ["box"]),  # centre inside a box
        ((10.0 + math.sqrt(2) + 0.29, 0.0), ["turned"]),  # towards the turned box's corner
        ((10.0 + math.sqrt(2) + 0.31, 0.0), []),
        ((2.5, 10.5), ["desk"]),  # on the desk's long arm
        ((2.5, 11.31), []),
        ((2.5, 11.29), ["desk"]),
        ((0.5, 12.0), ["desk"]),  # wholly inside the polygon: touches no BVH triangle
    ],
)
def test_static_hits(scene: CollisionScene, xy, hits) -> None:
    assert scene.static.static_hits(R, H, xy) == hits


def test_static_hits_lists_every_obstacle_touched() -> None:
    a = StaticObstacle("a", BoxShape((1.0, 1.0, 1.0)), Pose2D(0.0, 0.0))
    b = StaticObstacle("b", BoxShape((1.0, 1.0, 1.0)), Pose2D(1.5, 0.0))
    assert StaticScene([a, b]).static_hits(0.3, 0.4, (0.75, 0.0)) == ["a", "b"]


@pytest.mark.parametrize(
    ("xy", "distance", "point", "name"),
    [
        ((2.0, 0.2), 0.7, (1.0, 0.2), "box"),
        ((0.3, -1.5), 0.7, (0.3, -0.5), "box"),
        ((2.0, 1.5), math.hypot(1.0, 1.0) - R, (1.0, 0.5), "box"),
        ((6.5, 0.0), 1.0 - R, (5.5, 0.0), "pillar"),
        ((5.0 + 1.5 / math.sqrt(2), -1.5 / math.sqrt(2)), 1.0 - R, (5.3536, -0.3536), "pillar"),
        ((10.0, 3.0), 3.0 - math.sqrt(2) - R, (10.0, math.sqrt(2)), "turned"),
        ((3.0, 12.5), 1.5 - R, (3.0, 11.0), "desk"),  # in the L's notch
    ],
)
def test_nearest_static_matches_geometry(scene: CollisionScene, xy, distance, point, name) -> None:
    near = scene.static.nearest_static(R, H, xy)
    assert near.name == name
    assert near.distance == pytest.approx(distance, abs=TOL)
    np.testing.assert_allclose(near.point, point, atol=1e-3)


@pytest.mark.parametrize(("xy", "name"), [((1.2, 0.0), "box"), ((0.5, 12.0), "desk")])
def test_nearest_static_is_zero_on_contact(scene: CollisionScene, xy, name) -> None:
    near = scene.static.nearest_static(R, H, xy)
    assert near.distance == 0.0
    assert near.name == name
    assert math.dist(near.point, xy) <= R + 1e-6  # the point is inside the robot's disc


def test_nothing_to_hit() -> None:
    empty = CollisionScene(StaticScene())
    assert empty.static.static_hits(R, H, (0.0, 0.0)) == []
    near = empty.static.nearest_static(R, H, (0.0, 0.0))
    assert near.distance == math.inf and near.name is None
    empty.add_robot("r", ROBOT, 0.0, 0.0)
    ids, d, p = empty.robot_static_distances()
    assert ids == ["r"] and d[0] == math.inf and np.isnan(p).all()
    assert empty.robot_static_contacts() == []
    assert empty.min_robot_clearance() == math.inf


def test_robot_static_distances_batch_equals_single_queries(scene: CollisionScene) -> None:
    xy = [(2.0, 0.2), (6.5, 0.0), (1.2, 0.0), (10.0, 3.0), (0.5, 12.0), (3.0, 13.0)]
    for i, (x, y) in enumerate(xy):
        scene.add_robot(f"r{i}", ROBOT, x, y)
    ids, distances, points = scene.robot_static_distances()
    assert ids == [f"r{i}" for i in range(len(xy))]
    assert points.shape == (len(xy), 2)
    for i, p in enumerate(xy):
        near = scene.static.nearest_static(R, H, p)
        assert distances[i] == pytest.approx(near.distance, abs=TOL)
        if near.distance > 0:
            np.testing.assert_allclose(points[i], near.point, atol=1e-3)
    assert distances[2] == 0.0 and distances[4] == 0.0
    assert scene.robot_static_contacts() == [("r2", "box"), ("r4", "desk")]


def test_robot_contacts_and_clearance() -> None:
    scene = CollisionScene(StaticScene([BOX]))
    scene.add_robot("b", ROBOT, 3.0, 0.0)
    scene.add_robot("a", ROBOT, 3.59, 0.0)  # 1 cm overlap with b
    scene.add_robot("c", RobotFootprint(0.5, 1.0), 3.0, 2.0)
    assert scene.robot_contacts() == [("a", "b")]
    assert scene.min_robot_clearance() == pytest.approx(-0.01)
    scene.set_robot_pose("a", 3.61, 0.0)
    assert scene.robot_contacts() == []
    assert scene.min_robot_clearance() == pytest.approx(0.01)
    scene.set_robot_poses(np.array([[3.0, 0.0], [3.0, 1.21], [3.0, 2.0]]))
    assert scene.robot_contacts() == [("a", "c")]  # 0.79 apart, radii 0.3 + 0.5
    assert scene.min_robot_clearance() == pytest.approx(-0.01)
    np.testing.assert_allclose(scene.robot_positions[1], [3.0, 1.21])


def test_moving_obstacles_are_moved() -> None:
    scene = CollisionScene(StaticScene([BOX]))
    scene.add_robot("r", ROBOT, 5.0, 5.0)
    cart = MovingObstacle("cart", BoxShape((2.0, 0.5, 1.0)), ((0, 0), (1, 0)), 1.0)
    person = MovingObstacle("person", CylinderShape(0.3, 1.8), ((0, 0), (1, 0)), 1.0)
    scene.add_moving(cart, 20.0, 20.0)
    scene.add_moving(person, 5.5, 5.0)  # 0.1 m overlap with r
    assert scene.robot_contacts() == [("r", "person")]
    scene.set_moving_pose("person", 30.0, 30.0)
    scene.set_moving_pose("cart", 5.0, 6.2, 0.0)  # box spans y 5.95..6.45: 0.25 m gap
    assert scene.robot_contacts() == []
    scene.set_moving_pose("cart", 5.0, 6.2, math.pi / 2)  # turned: spans y 5.2..7.2
    assert scene.robot_contacts() == [("r", "cart")]
    scene.set_moving_pose("cart", 0.0, 0.0)  # on the shelf: not a robot contact
    assert scene.robot_contacts() == []
    assert scene.robot_static_contacts() == []


def test_robot_static_contacts_follow_moves(scene: CollisionScene) -> None:
    scene.add_robot("r1", ROBOT, 1.2, 0.0)
    scene.add_robot("r2", ROBOT, 20.0, 20.0)
    assert scene.robot_static_contacts() == [("r1", "box")]
    scene.set_robot_pose("r1", 20.0, 22.0)
    scene.set_robot_pose("r2", 5.7, 0.0)
    assert scene.robot_static_contacts() == [("r2", "pillar")]


def test_mesh_obstacle_from_file(tmp_path: Path) -> None:
    path = tmp_path / "crate.stl"
    trimesh.creation.box(extents=(1.0, 1.0, 1.0)).export(path)  # centred: z from -0.5
    crate = StaticObstacle("crate", MeshShape(path), Pose2D(3.0, 3.0, 0.0))
    scene = CollisionScene(StaticScene([crate]))
    assert scene.static.static_hits(R, H, (3.79, 3.0)) == ["crate"]
    assert scene.static.static_hits(R, H, (3.0, 3.0)) == ["crate"]  # inside: no triangle touched
    assert scene.static.static_hits(R, H, (3.81, 3.0)) == []
    assert scene.static.nearest_static(R, H, (4.5, 3.0)).distance == pytest.approx(0.7, abs=TOL)


def test_build_world() -> None:
    scenario = Scenario(
        name="t",
        seed=0,
        floor=Floor((10.0, 6.0), 0.1),
        obstacles=(
            StaticObstacle("shelf", BoxShape((4.0, 1.0, 2.0)), Pose2D(5.0, 3.0)),
            StaticObstacle("pillar", CylinderShape(0.25, 3.0), Pose2D(1.0, 1.0)),
        ),
        stations=(),
        robots=(RobotConfig("r1", "diffbot", Pose2D(1.0, 5.0), ((8.0, 5.0),)),),
        moving=(MovingObstacle("p", CylinderShape(0.3, 1.8), ((8.0, 1.0), (8.0, 5.0)), 1.0),),
    )
    world = build_world(scenario)
    assert set(world.meshes) == {"shelf", "pillar"}
    assert world.static_mesh is not None
    assert (world.grid.width, world.grid.height) == (100, 60)
    # The shelf's edges lie on grid lines and block only the cells inside (40 x 10); the
    # pillar's disc meets a 6 x 6 block less its 4 corners.
    assert world.grid.occupied.sum() == 40 * 10 + 32
    assert world.free_area_m2() == pytest.approx(60.0 - 4.0 - 0.32)
    assert world.inflated_grid(0.3) is world.inflated_grid(0.3)
    assert world.inflated_grid(0.3).occupied.sum() > world.grid.occupied.sum()
    assert world.collision.names == ["shelf", "pillar"]
    episode = CollisionScene(world.collision)
    episode.add_robot("r1", ROBOT, 1.0, 5.0)
    _, distances, _ = episode.robot_static_distances()
    assert distances[0] == pytest.approx(math.hypot(2.0, 1.5) - R, abs=TOL)  # shelf corner
    assert CollisionScene(world.collision).robot_ids == []  # the world keeps no robots
