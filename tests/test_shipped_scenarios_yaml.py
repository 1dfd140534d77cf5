"""The shipped scenario files: well-formed YAML, unique ids, and the paper maps as generated."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from robots.spec import SPECS
from worlds.paper_maps import (
    PaperMap,
    exp1_obstacles,
    exp1_pairs_m,
    table2_obstacles,
    trap_multi,
    trap_single,
)
from worlds.scenario import (
    BoxShape,
    Floor,
    ShelfSize,
    StaticObstacle,
    WallSpec,
    WarehouseSpec,
)
from worlds.warehouse import box_clearance, generate_warehouse, warehouse_seed

yaml = pytest.importorskip("yaml", reason="PyYAML is needed to read scenario files")

SCENARIOS = Path(__file__).resolve().parent.parent / "worlds" / "scenarios"
FILES = sorted(SCENARIOS.glob("*.yaml"))
TOP_KEYS = {
    "name", "seed", "floor", "warehouse", "obstacles", "stations",
    "robots", "fleet", "orders", "assign", "coordination", "moving", "episode", "planner",
}  # fmt: skip
REQUIRED = {"name", "seed", "floor"}
ROBOT_KEYS = {"id", "spec", "start", "goal", "tasks", "planner"}


def load(path: Path) -> dict[str, Any]:
    """One scenario file as plain YAML data."""
    return yaml.safe_load(path.read_text())


def boxes(data: dict[str, Any]) -> list[tuple[str, tuple[float, ...], tuple[float, ...]]]:
    """(name, box size, pose) of every written obstacle."""
    out = []
    for ob in data.get("obstacles", []):
        assert set(ob) == {"name", "box", "pose"}, ob
        out.append((ob["name"], tuple(ob["box"]), tuple(ob["pose"])))
    return out


def expected(obstacles: tuple[StaticObstacle, ...]) -> list[tuple[str, tuple, tuple]]:
    """The same triples from generated obstacles (yaw 0, so poses are [x, y])."""
    out = []
    for ob in obstacles:
        assert isinstance(ob.shape, BoxShape) and ob.pose.yaw == 0.0
        out.append((ob.name, ob.shape.size, (ob.pose.x, ob.pose.y)))
    return out


def assert_same_boxes(data: dict[str, Any], obstacles: tuple[StaticObstacle, ...]) -> None:
    """The file's obstacles equal the generated ones, name by name, to 1e-9 m."""
    got, want = boxes(data), expected(obstacles)
    assert [g[0] for g in got] == [w[0] for w in want]
    for g, w in zip(got, want, strict=True):
        assert g[1] == pytest.approx(w[1], abs=1e-9), g[0]
        assert g[2] == pytest.approx(w[2], abs=1e-9), g[0]


def assert_one_robot(data: dict[str, Any], m: PaperMap | None, spec: str) -> None:
    """One robot of ``spec``, from the map's start to its goal."""
    (robot,) = data["robots"]
    assert robot["spec"] == spec
    if m is not None:
        assert tuple(robot["start"][:2]) == pytest.approx(m.start)
        assert tuple(robot["goal"]) == pytest.approx(m.goal)


def test_the_expected_files_are_shipped() -> None:
    names = {p.stem for p in FILES}
    assert names >= {
        "warehouse_small", "warehouse_large", "paper_exp1", "paper_exp2", "paper_exp3",
        "paper_exp4", "paper_minor", "paper_moderate", "paper_multiple", "trap_single",
        "trap_multi",
    }  # fmt: skip


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_file_is_well_formed(path: Path) -> None:
    text = path.read_text()
    assert text.startswith("#"), "every shipped scenario says what it is for"
    data = load(path)
    assert REQUIRED <= set(data) <= TOP_KEYS
    assert data["name"] == path.stem
    assert isinstance(data["seed"], int) and data["seed"] >= 0
    w, h = data["floor"]["size"]
    assert w > 0 and h > 0 and data["floor"]["resolution"] > 0
    assert "robots" in data or "fleet" in data
    ids = [r["id"] for r in data.get("robots", [])]
    assert len(ids) == len(set(ids))
    names = [o["name"] for o in data.get("obstacles", [])]
    assert len(names) == len(set(names))
    for r in data.get("robots", []):
        assert set(r) <= ROBOT_KEYS and r["spec"] in SPECS
        assert ("goal" in r) != ("tasks" in r)
        x, y = r["start"][:2]
        assert 0 < x < w and 0 < y < h
    for m in data.get("moving", []):
        assert len(m["waypoints"]) >= 2 and m["speed"] > 0 and m["mode"] in ("loop", "once")


@pytest.mark.parametrize("index", [1, 2, 3, 4])
def test_paper_exp_files_match_the_generator(index: int) -> None:
    data = load(SCENARIOS / f"paper_exp{index}.yaml")
    assert data["floor"] == {"size": [30.0, 30.0], "resolution": 0.5}
    assert_same_boxes(data, exp1_obstacles())
    start, goal = exp1_pairs_m()[index - 1]
    assert_one_robot(data, PaperMap("", (30.0, 30.0), (), start, goal), "point")
    assert data["planner"]["global"] == "astar-improved"


@pytest.mark.parametrize("scale", ["minor", "moderate", "multiple"])
def test_paper_table2_files_match_the_generator(scale: str) -> None:
    data = load(SCENARIOS / f"paper_{scale}.yaml")
    m = table2_obstacles(scale)  # type: ignore[arg-type]
    assert data["floor"] == {"size": [10.0, 10.0], "resolution": 0.05}
    assert_same_boxes(data, m.obstacles)
    assert_one_robot(data, m, "diffbot")


@pytest.mark.parametrize("m", [trap_single(), trap_multi()], ids=lambda m: m.name)
def test_trap_files_match_the_generator(m: PaperMap) -> None:
    data = load(SCENARIOS / f"{m.name}.yaml")
    assert data["floor"]["size"] == [10.0, 10.0]
    assert_same_boxes(data, m.obstacles)
    assert_one_robot(data, m, "diffbot")


def warehouse_of(data: dict[str, Any]) -> tuple[tuple[StaticObstacle, ...], dict[str, tuple]]:
    """Generated obstacles (plus written ones) and stations by name of a warehouse file."""
    w = data["warehouse"]
    spec = WarehouseSpec(
        blocks=tuple(w["blocks"]),
        rows_per_block=w["rows_per_block"],
        shelves_per_row=w["shelves_per_row"],
        shelf=ShelfSize(**w["shelf"]),
        aisle=w["aisle"],
        cross_aisle=w["cross_aisle"],
        origin=tuple(w["origin"]),
        walls=WallSpec(**w["walls"]) if w.get("walls") else None,
        stations=w["stations"],
        seed=w.get("seed"),
    )
    floor = Floor(tuple(data["floor"]["size"]), data["floor"]["resolution"])
    obstacles, stations = generate_warehouse(spec, floor, warehouse_seed(spec, data["seed"]))
    return obstacles, {s.name: s.position for s in stations}


@pytest.mark.parametrize("name", ["warehouse_small", "warehouse_large"])
def test_warehouse_robots_start_clear_and_visit_real_stations(name: str) -> None:
    data = load(SCENARIOS / f"{name}.yaml")
    obstacles, stations = warehouse_of(data)
    robots = data["robots"]
    starts = np.array([r["start"][:2] for r in robots], dtype=float)
    radii = np.array([SPECS[r["spec"]].radius for r in robots])
    shelves = tuple(o for o in obstacles if o.kind == "shelf")
    assert np.all(box_clearance(starts, obstacles) >= radii + 0.1)
    assert np.all(box_clearance(starts, shelves) - radii > 0.5)
    for i, j in zip(*np.triu_indices(len(robots), 1), strict=True):
        gap = math.dist(starts[i], starts[j])
        assert gap >= max(radii[i] + radii[j] + 0.1, 1.0), (robots[i]["id"], robots[j]["id"])
    for r in robots:
        tasks = r.get("tasks", [r.get("goal")])
        assert all(t in stations for t in tasks if isinstance(t, str)), r["id"]


def test_large_warehouse_is_a_fleet_with_pick_then_drop_queues() -> None:
    data = load(SCENARIOS / "warehouse_large.yaml")
    assert data["floor"]["size"] == [60.0, 40.0]
    assert len(data["robots"]) == 50
    for r in data["robots"]:
        tasks = r["tasks"]
        assert 2 <= len(tasks) <= 4
        assert tasks[0].startswith("pick_") and tasks[-1].startswith("drop_")
    kinds = {m["kind"] for m in data["moving"]}
    assert {"person", "forklift"} <= kinds
