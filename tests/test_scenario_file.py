"""Scenario files: parsing into the model, and every problem with its line and key path."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import pytest

from runner.scenarios import catalog
from worlds.scenario import BoxShape, CylinderShape, PolygonShape
from worlds.scenario_checks import load_world
from worlds.scenario_fields import ScenarioError

BASE = """\
name: unit
seed: 3
floor: {size: [10, 8], resolution: 0.1}
obstacles:
  - name: shelf_1
    box: [2.0, 1.0, 2.0]
    pose: [5.0, 4.0, 90]
  - name: pillar
    cylinder: {radius: 0.3, height: 3}
    pose: [8.0, 2.0]
  - name: desk
    polygon: {points: [[0, 0], [1, 0], [1, 1], [0, 1]], height: 0.8}
    pose: [1.0, 6.0]
stations:
  - {name: drop_1, kind: drop, position: [9.0, 7.0]}
robots:
  - id: r1
    spec: diffbot
    start: [1.0, 1.0, 45]
    goal: [9.0, 1.0]
  - id: r2
    spec: diffbot
    start: [2.0, 1.0]
    tasks: [drop_1, [3.0, 3.0]]
"""


def write(tmp_path: Path, text: str, name: str = "unit.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def problems(tmp_path: Path, text: str) -> list[str]:
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        load_world(path, catalog())
    lines = str(info.value).splitlines()
    assert len(lines) == len(info.value.problems)
    return [line.replace(str(path), "F") for line in lines]


def test_a_valid_file_becomes_the_model(tmp_path):
    world = load_world(write(tmp_path, BASE), catalog())
    sc = world.scenario
    assert (sc.name, sc.seed, sc.floor.size, sc.floor.resolution) == ("unit", 3, (10.0, 8.0), 0.1)
    shelf, pillar, desk = sc.obstacles
    assert shelf.shape == BoxShape((2.0, 1.0, 2.0))
    assert shelf.pose.yaw == pytest.approx(math.pi / 2)
    assert pillar.shape == CylinderShape(0.3, 3.0)
    assert isinstance(desk.shape, PolygonShape) and len(desk.shape.points) == 4
    r1, r2 = sc.robots
    assert r1.start.yaw == pytest.approx(math.pi / 4)
    assert r1.tasks == ((9.0, 1.0),)
    assert sc.task_points(r2) == [(9.0, 7.0), (3.0, 3.0)]
    assert sc.planner_for(r1).global_planner == "astar-improved"
    assert sc.episode.control_rate == 20.0


def test_every_schema_problem_is_reported_at_once_with_line_and_path(tmp_path):
    text = """\
    name: unit
    seed: -1
    floor: {size: [10, 8], resolution: 0.1}
    obstacle: []
    robots:
      - id: r1
        spec: difbot
        start: [1.0, "one"]
        goal: [9.0, 1.0]
      - id: r2
        spec: diffbot
        start: [2.0, 1.0]
        goal: [3, 3]
        tasks: [drop_1]
    episode: {physics_dt: 0.01, control_rate: 500}
    planner: {global: astar-best}
    """
    got = problems(tmp_path, text)
    assert got == [
        "F:2 seed: must be >= 0, got -1",
        "F:4 obstacle: unknown key (did you mean 'obstacles'?)",
        "F:7 robots[0].spec: unknown value 'difbot' (did you mean 'diffbot'?); "
        "expected one of diffbot, picker, point, tugger",
        "F:8 robots[0].start[1]: expected a number, got text",
        "F:10 robots[1]: needs exactly one of 'goal' (one place) or 'tasks' (a queue of places)",
        "F:15 episode.control_rate: 500 Hz is faster than the physics step 0.01 s",
        "F:16 planner.global: unknown value 'astar-best' (did you mean 'astar-paper'?); "
        "expected one of astar-manhattan, astar-euclidean, astar-octile, astar-improved, "
        "astar-cross-track, astar-paper, astar-fewest-turns, astar-turn-cost, dijkstra",
    ]


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        ("seed: 3", "seed: 3.5", "F:2 seed: expected a whole number, got a number"),
        ("seed: 3", "seed: true", "F:2 seed: expected a whole number, got true/false"),
        (
            "floor: {size: [10, 8], resolution: 0.1}",
            "floor: {size: [10, 0]}",
            "F:3 floor.size[1]: must be >= 0.5, got 0",
        ),
        (
            "floor: {size: [10, 8], resolution: 0.1}",
            "floor: {size: [10, 8, 2]}",
            "F:3 floor.size: expected 2 numbers, got 3",
        ),
        (
            "floor: {size: [10, 8], resolution: 0.1}",
            "floor: {size: [4000, 4000], resolution: 0.01}",
            "F:3 floor.resolution: 0.01 m cells over 4000 x 4000 m make 160,000,000,000 cells; "
            "at most 40,000,000 (use a coarser resolution)",
        ),
        (
            "    box: [2.0, 1.0, 2.0]\n",
            "    box: [2.0, 1.0, .nan]\n",
            "F:6 obstacles[0].box[2]: expected a finite number, got nan",
        ),
        (
            "    box: [2.0, 1.0, 2.0]\n",
            "",
            "F:5 obstacles[0]: needs exactly one shape key (box, cylinder, polygon, mesh), "
            "got no shape",
        ),
        (
            "    pose: [8.0, 2.0]\n",
            "    pose: [8.0, 2.0]\n    box: [1, 1, 1]\n",
            "F:8 obstacles[1]: needs exactly one shape key (box, cylinder, polygon, mesh), "
            "got 2 shapes (box, cylinder)",
        ),
        (
            "[[0, 0], [1, 0], [1, 1], [0, 1]]",
            "[[0, 0], [1, 1], [1, 0], [0, 1]]",
            "F:12 obstacles[2].polygon.points: "
            "polygon is not simple (its edges cross or touch) or has no area",
        ),
        (
            "  - name: pillar",
            "  - name: shelf_1",
            "F:8 obstacles[1].name: duplicate obstacle 'shelf_1' (first at obstacles[0].name)",
        ),
        (
            "kind: drop",
            "kind: dock",
            "F:15 stations[0].kind: unknown value 'dock'; expected one of pick, drop, charge, park",
        ),
        (
            "  - id: r2",
            "  - id: r1",
            "F:21 robots[1].id: duplicate robot id 'r1' (first at robots[0].id)",
        ),
        (
            "tasks: [drop_1, [3.0, 3.0]]",
            "tasks: []",
            "F:24 robots[1].tasks: expected at least 1 item",
        ),
    ],
)
def test_one_problem_each(tmp_path, old, new, expected):
    assert old in BASE
    assert problems(tmp_path, BASE.replace(old, new, 1)) == [expected]


def test_geometry_problems_name_the_obstacle_and_the_robot(tmp_path):
    text = BASE.replace("start: [2.0, 1.0]", "start: [5.0, 4.2]").replace(
        "goal: [9.0, 1.0]", "goal: [8.1, 2.0]"
    )
    assert problems(tmp_path, text) == [
        "F:20 robots[0].goal: inside obstacle 'pillar'",
        "F:23 robots[1].start: inside obstacle 'shelf_1'",
    ]


def test_overlapping_robots_and_off_floor_places(tmp_path):
    text = BASE.replace("start: [2.0, 1.0]", "start: [1.3, 1.2]").replace(
        "goal: [9.0, 1.0]", "goal: [9.9, 1.0]"
    )
    assert problems(tmp_path, text) == [
        "F:20 robots[0].goal: goal (9.9, 1) puts the 0.3 m robot off the floor 10 x 8 m",
        "F:23 robots[1].start: overlaps robot 'r1' by 0.24 m",
    ]


def test_unknown_station_and_unreachable_goal(tmp_path):
    # Two walls and the floor's corner pen the first robot's goal in.
    pen = (
        "  - {name: pen_n, box: [2.5, 0.2, 1.0], pose: [8.75, 2.5]}\n"
        "  - {name: pen_w, box: [0.2, 2.6, 1.0], pose: [7.5, 1.3]}\n"
        "stations:"
    )
    walled = BASE.replace("stations:", pen).replace(
        "    pose: [8.0, 2.0]\n", "    pose: [8.0, 6.0]\n"
    )
    walled = walled.replace("tasks: [drop_1, [3.0, 3.0]]", "tasks: [drop_9, [3.0, 3.0]]")
    assert problems(tmp_path, walled) == [
        "F:22 robots[0].goal: unreachable from the start on the grid inflated by 0.3 m",
        "F:26 robots[1].tasks[0]: no station named 'drop_9'",
    ]


def test_obstacle_off_the_floor(tmp_path):
    got = problems(tmp_path, BASE.replace("pose: [5.0, 4.0, 90]", "pose: [9.8, 4.0]"))
    assert got == [
        "F:5 obstacles[0]: obstacle 'shelf_1' spans x 8.80..10.80, y 3.50..4.50 m, "
        "beyond the floor 10 x 8 m"
    ]


def test_mesh_files_missing_and_not_watertight(tmp_path):
    (tmp_path / "open.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    text = BASE.replace(
        "stations:",
        "  - name: m1\n    mesh: {file: nowhere.stl}\n    pose: [3, 6]\n"
        "  - name: m2\n    mesh: {file: open.obj}\n    pose: [4, 6]\nstations:",
    )
    got = problems(tmp_path, text)
    assert len(got) == 2
    assert got[0].startswith("F:15 obstacles[3].mesh.file: ") and "nowhere.stl" in got[0]
    assert got[1].startswith("F:18 obstacles[4].mesh.file: ") and "watertight" in got[1]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("name: [unclosed\n", "F:2 (document): invalid YAML: expected ',' or ']', but got"),
        ("a: 1\na: 2\n", "F:2 (document): invalid YAML: duplicate key 'a'"),
        ("- just\n- a list\n", "F:1 (document): expected a mapping, got a list"),
        ("", "F:1 (document): expected a mapping, got nothing"),
    ],
)
def test_documents_that_are_not_scenarios(tmp_path, text, expected):
    got = problems(tmp_path, text)
    assert got[0].startswith(expected)


def test_missing_file_and_directory(tmp_path):
    for path, needle in (
        (tmp_path / "nope.yaml", "no such scenario file"),
        (tmp_path, "is a directory"),
    ):
        with pytest.raises(ScenarioError, match=needle):
            load_world(path, catalog())
