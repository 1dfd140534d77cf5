"""Obstacle meshes and footprints: bounds, volumes, yaw, mesh files and their failures."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh

from worlds.errors import AisleError
from worlds.scenario import (
    BoxShape,
    CylinderShape,
    MeshShape,
    PolygonShape,
    Pose2D,
    StaticObstacle,
)
from worlds.shapes import (
    CYLINDER_SECTIONS,
    MeshError,
    ShapeError,
    footprint_polygons,
    load_mesh_file,
    merge_meshes,
    obstacle_mesh,
    triangulate_polygon,
)

L_SHAPE = ((0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0))  # area 4


ORIGIN = Pose2D(0.0, 0.0, 0.0)


def box(size=(2.0, 1.0, 0.5), pose: Pose2D = ORIGIN) -> StaticObstacle:
    """A box obstacle."""
    return StaticObstacle("box", BoxShape(size), pose)


def polygon_area(poly: np.ndarray) -> float:
    """Unsigned shoelace area of a (k, 2) polygon."""
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))


# --------------------------------------------------------------------------- boxes


def test_box_mesh_rests_on_floor_at_its_pose() -> None:
    mesh = obstacle_mesh(box(pose=Pose2D(5.0, 3.0, 0.0)))
    assert mesh.is_watertight
    np.testing.assert_allclose(mesh.bounds, [[4.0, 2.5, 0.0], [6.0, 3.5, 0.5]], atol=1e-12)
    assert mesh.volume == pytest.approx(1.0)


def test_box_yaw_rotates_about_its_centre() -> None:
    quarter = obstacle_mesh(box(pose=Pose2D(5.0, 3.0, math.pi / 2)))
    np.testing.assert_allclose(quarter.bounds, [[4.5, 2.0, 0.0], [5.5, 4.0, 0.5]], atol=1e-12)
    eighth = obstacle_mesh(box(size=(2.0, 2.0, 1.0), pose=Pose2D(0.0, 0.0, math.pi / 4)))
    r = math.sqrt(2.0)
    np.testing.assert_allclose(eighth.bounds, [[-r, -r, 0.0], [r, r, 1.0]], atol=1e-12)
    assert eighth.volume == pytest.approx(4.0)


def test_box_footprint_is_its_rotated_corners() -> None:
    (poly,) = footprint_polygons(box(pose=Pose2D(1.0, 1.0, math.pi / 2)))
    expected = {(1.5, 0.0), (1.5, 2.0), (0.5, 2.0), (0.5, 0.0)}
    assert {(round(x, 9), round(y, 9)) for x, y in poly} == expected


# --------------------------------------------------------------------------- cylinders


def test_cylinder_mesh_bounds_and_volume() -> None:
    ob = StaticObstacle("c", CylinderShape(0.5, 2.0), Pose2D(1.0, -1.0, 0.3))
    mesh = obstacle_mesh(ob)
    assert mesh.is_watertight
    assert mesh.bounds[0][2] == pytest.approx(0.0)
    assert mesh.bounds[1][2] == pytest.approx(2.0)
    np.testing.assert_allclose(mesh.bounds[:, :2], [[0.5, -1.5], [1.5, -0.5]], atol=1e-3)
    n = CYLINDER_SECTIONS  # an inscribed n-gon prism
    assert mesh.volume == pytest.approx(0.5 * n * 0.25 * math.sin(2 * math.pi / n) * 2.0)
    assert mesh.volume == pytest.approx(math.pi * 0.25 * 2.0, rel=2e-3)


@pytest.mark.parametrize("tolerance", [0.02, 0.005, 0.0005])
def test_cylinder_footprint_circumscribes_the_circle(tolerance: float) -> None:
    ob = StaticObstacle("c", CylinderShape(0.7, 1.0), Pose2D(2.0, 3.0, 1.0))
    (poly,) = footprint_polygons(ob, tolerance)
    d = np.hypot(poly[:, 0] - 2.0, poly[:, 1] - 3.0)
    assert d.max() <= 0.7 + tolerance + 1e-12  # at most tolerance outside
    edges = np.roll(poly, -1, axis=0) - poly  # every edge's line is at least r from the centre
    normals = np.c_[edges[:, 1], -edges[:, 0]] / np.hypot(edges[:, 0], edges[:, 1])[:, None]
    offsets = np.abs(np.einsum("ij,ij->i", poly - (2.0, 3.0), normals))
    np.testing.assert_allclose(offsets, 0.7, atol=1e-12)


# --------------------------------------------------------------------------- polygons


def test_polygon_is_extruded_watertight_with_its_area() -> None:
    ob = StaticObstacle("p", PolygonShape(L_SHAPE, 0.8), Pose2D(10.0, 5.0, 0.0))
    mesh = obstacle_mesh(ob)
    assert mesh.is_watertight
    assert mesh.volume == pytest.approx(4.0 * 0.8)
    np.testing.assert_allclose(mesh.bounds, [[10.0, 5.0, 0.0], [13.0, 7.0, 0.8]], atol=1e-12)
    tris = footprint_polygons(ob)
    assert all(len(t) == 3 for t in tris)
    assert sum(polygon_area(t) for t in tris) == pytest.approx(4.0)


def test_polygon_orientation_and_collinear_points_do_not_matter() -> None:
    with_collinear = ((0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0), (0.0, 0.0))
    clockwise = tuple(reversed(with_collinear))
    for points in (with_collinear, clockwise):
        mesh = obstacle_mesh(StaticObstacle("p", PolygonShape(points, 1.0)))
        assert mesh.is_watertight
        assert mesh.volume == pytest.approx(2.0)


def test_polygon_yaw() -> None:
    ob = StaticObstacle("p", PolygonShape(L_SHAPE, 1.0), Pose2D(0.0, 0.0, math.pi))
    np.testing.assert_allclose(
        obstacle_mesh(ob).bounds[:, :2], [[-3.0, -2.0], [0.0, 0.0]], atol=1e-12
    )


def test_star_polygon_triangulates_into_its_area() -> None:
    angles = np.linspace(0, 2 * math.pi, 10, endpoint=False)
    radii = np.where(np.arange(10) % 2 == 0, 1.0, 0.4)
    ring = np.c_[radii * np.cos(angles), radii * np.sin(angles)]
    tris = triangulate_polygon(ring)
    assert len(tris) == 8
    assert sum(polygon_area(ring[t]) for t in tris) == pytest.approx(polygon_area(ring))


@pytest.mark.parametrize(
    "points",
    [
        ((0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)),  # a bow tie
        ((0.0, 0.0), (1.0, 0.0)),
        ((0.0, 0.0), (1.0, 0.0), (2.0, 0.0)),
        ((0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (1.0, 0.0), (0.0, 2.0)),  # touches itself
    ],
)
def test_bad_polygons_raise(points) -> None:
    with pytest.raises(ShapeError):
        obstacle_mesh(StaticObstacle("p", PolygonShape(points, 1.0)))


# --------------------------------------------------------------------------- mesh files


def write_box(path: Path, extents=(1.0, 2.0, 0.5), offset=(0.3, -0.2, 0.7)) -> Path:
    """Write a box mesh (off its origin, lifted off z = 0) in the format of the suffix."""
    mesh = trimesh.creation.box(extents=extents)
    mesh.apply_translation(offset)
    mesh.export(path)
    return path


@pytest.mark.parametrize("suffix", [".stl", ".obj", ".ply"])
def test_mesh_files_load_with_scale(tmp_path: Path, suffix: str) -> None:
    path = write_box(tmp_path / f"crate{suffix}")
    mesh = load_mesh_file(path, (2.0, 1.0, 3.0))
    assert mesh.is_watertight
    np.testing.assert_allclose(mesh.extents, [2.0, 2.0, 1.5], atol=1e-6)
    assert mesh.volume == pytest.approx(6.0, rel=1e-6)


def test_mesh_obstacle_rests_on_floor_and_keeps_its_xy_origin(tmp_path: Path) -> None:
    path = write_box(tmp_path / "crate.stl")
    ob = StaticObstacle("m", MeshShape(path, (1.0, 1.0, 1.0)), Pose2D(10.0, 20.0, math.pi / 2))
    mesh = obstacle_mesh(ob)
    # Local xy box centre (0.3, -0.2) turned by 90 degrees is (0.2, 0.3); extents swap.
    np.testing.assert_allclose(
        mesh.bounds, [[10.2 - 1.0, 20.3 - 0.5, 0.0], [10.2 + 1.0, 20.3 + 0.5, 0.5]], atol=1e-6
    )
    tris = footprint_polygons(ob, mesh=mesh)
    assert tris and all(polygon_area(t) > 0 for t in tris)
    lo = np.min([t.min(axis=0) for t in tris], axis=0)
    np.testing.assert_allclose(lo, [9.2, 19.8], atol=1e-6)


def test_glb_scene_is_concatenated_with_node_transforms(tmp_path: Path) -> None:
    scene = trimesh.Scene()
    crate = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    scene.add_geometry(crate, node_name="a")
    moved = np.eye(4)
    moved[0, 3] = 3.0
    scene.add_geometry(crate.copy(), node_name="b", transform=moved)
    path = tmp_path / "pair.glb"
    scene.export(path)
    mesh = load_mesh_file(path)
    assert mesh.is_watertight
    assert mesh.volume == pytest.approx(2.0, rel=1e-6)
    np.testing.assert_allclose(mesh.bounds[:, 0], [-0.5, 3.5], atol=1e-6)


def test_missing_mesh_file_raises(tmp_path: Path) -> None:
    with pytest.raises(MeshError, match=r"nothere\.stl' not found"):
        load_mesh_file(tmp_path / "nothere.stl")


@pytest.mark.parametrize(
    ("name", "content"),
    [("garbage.stl", b"\x00\x01 this is not a mesh \xff" * 5), ("empty.obj", b"# nothing\n")],
)
def test_unreadable_or_empty_mesh_file_raises(tmp_path: Path, name: str, content: bytes) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(MeshError, match=name.replace(".", r"\.")):
        load_mesh_file(path)


def test_unknown_format_raises(tmp_path: Path) -> None:
    path = tmp_path / "model.xyz123"
    path.write_text("1 2 3\n")
    with pytest.raises(MeshError):
        load_mesh_file(path)


def test_open_mesh_raises(tmp_path: Path) -> None:
    mesh = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    mesh.update_faces(np.arange(len(mesh.faces)) != 0)  # drop one triangle: a hole
    path = tmp_path / "open.stl"
    mesh.export(path)
    with pytest.raises(MeshError, match="not watertight"):
        load_mesh_file(path)
    assert not load_mesh_file(path, watertight=False).is_watertight
    assert issubclass(MeshError, AisleError)


def test_bad_scale_raises(tmp_path: Path) -> None:
    path = write_box(tmp_path / "crate.stl")
    with pytest.raises(ShapeError):
        load_mesh_file(path, (1.0, 0.0, 1.0))


def test_merge_meshes() -> None:
    assert merge_meshes([]) is None
    meshes = [obstacle_mesh(box(pose=Pose2D(float(i), 0.0))) for i in range(3)]
    merged = merge_meshes(meshes)
    assert merged is not None
    assert len(merged.faces) == 3 * len(meshes[0].faces)
    np.testing.assert_allclose(merged.bounds[:, 0], [-1.0, 3.0])
