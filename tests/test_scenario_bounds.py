"""Every number of every shipped scenario, replaced by extreme values: accepted, or one problem
at that key's line, and never a crash. The numeric fields are found by walking each file's
parsed YAML, so a new field is covered as soon as a shipped scenario uses it; EVERY_KEY adds the
keys no shipped scenario has (meshes, polygons, grid maps, planner parameters)."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from collections.abc import Iterator
from pathlib import Path

import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from aisle.cli import main
from runner.scenarios import catalog, shipped_scenarios
from tests.yaml_helpers import key_paths
from worlds.scenario import Scenario
from worlds.scenario_checks import checked_world
from worlds.scenario_fields import Fields, ScenarioError
from worlds.scenario_file import parse_document, read_document
from worlds.world import World
from worlds.yaml_lines import KeyPath, YamlDocument, parse_yaml

CATALOG = catalog()
DATA = Path(__file__).parent / "data"
#: The values no range holds, and those that only some do (a coordinate may be 0 or -1).
NEVER = (1e308, -1e308, math.nan, math.inf, -math.inf)
SOMETIMES = (1e-308, -1, 0)
#: The keys whose numbers are sizes, counts, rates or times: 0, -1 and 1e-308 are refused.
POSITIVE = {
    "size", "resolution", "box", "radius", "height", "scale", "speed", "length", "depth",
    "thickness", "aisle", "cross_aisle", "blocks", "rows_per_block", "shelves_per_row",
    "physics_dt", "control_rate", "max_time",
}  # fmt: skip
#: Station counts that other keys need (orders draw from pick and drop stations, on_done:
#: park drives to park stations): none of them is one problem at the key that needs them.
NEEDED: dict[KeyPath, KeyPath] = {
    ("warehouse", "stations", "pick"): ("orders",),
    ("warehouse", "stations", "drop"): ("orders",),
    ("warehouse", "stations", "park"): ("episode", "on_done"),
}
#: A scenario with every key that has a number, shipped or not.
EVERY_KEY = """\
name: every_key
seed: 5
floor: {size: [30.0, 20.0], resolution: 0.1}
warehouse:
  blocks: [1, 1]
  rows_per_block: 2
  shelves_per_row: 2
  shelf: {length: 2.0, depth: 1.0, height: 2.0}
  aisle: 2.5
  cross_aisle: 3.0
  origin: [4.0, 4.0]
  walls: {thickness: 0.2, height: 2.5}
  stations: {pick: 1, drop: 1, charge: 0, park: 0}
  seed: 2
grid_map: {file: tiny-layout.txt, resolution: 0.5, height: 1.5}
obstacles:
  - {name: crate, box: [1.0, 0.5, 0.8], pose: [20.0, 15.0, 30]}
  - {name: pillar, cylinder: {radius: 0.3, height: 3.0}, pose: [25.0, 5.0]}
  - name: desk
    polygon: {points: [[0, 0], [2, 0], [2, 1], [0, 1]], height: 0.8}
    pose: [22.0, 10.0]
  - {name: machine, mesh: {file: machine.stl, scale: [1, 2, 1]}, pose: [26.0, 16.0, 90]}
  - {name: robot_arm, mesh: {file: arm.obj, scale: 0.5}, pose: [27.0, 12.0]}
stations:
  - {name: dock, kind: drop, position: [28.0, 2.0]}
robots:
  - {id: r1, spec: diffbot, start: [2.0, 10.0, 45], tasks: [pick_1, [15.0, 12.0]],
     planner: {global: astar-paper, global_params: {alpha: 0.4}, local_params: {k_rep: 2}}}
moving:
  - {name: cart, box: [1.0, 0.6, 1.0], waypoints: [[12.0, 2.0], [20.0, 2.0]], speed: 0.8}
episode: {physics_dt: 0.005, control_rate: 20, max_time: 60}
planner:
  local: apf
  local_params: {step: 0.2, weights: [1, 2.5], nested: {gain: 3}}
"""


def _documents() -> dict[str, tuple[str, YamlDocument]]:
    """Each shipped scenario's label and parsed document, and EVERY_KEY's."""
    docs = {p.stem: read_document(p) for p in shipped_scenarios()}
    docs["every_key"] = (str(DATA / "every_key.yaml"), parse_yaml(EVERY_KEY))
    return docs


DOCS = _documents()


def numbers(node: object) -> Iterator[KeyPath]:
    """The key path of every number in a parsed document."""
    for path, value in key_paths(node):
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            yield path


def field(path: KeyPath) -> tuple[str | int, ...]:
    """The field a path is an instance of: entry indexes as '*', a vector's last index kept."""
    return (*("*" if isinstance(p, int) else p for p in path[:-1]), path[-1])


def fields_of(doc: YamlDocument) -> list[KeyPath]:
    """One path per numeric field of the document: its first instance."""
    first: dict[tuple[str | int, ...], KeyPath] = {}
    for path in numbers(doc.value):
        first.setdefault(field(path), path)
    return list(first.values())


CASES = [(name, path) for name, (_, doc) in DOCS.items() for path in fields_of(doc)]


def needs_positive(path: KeyPath) -> bool:
    """Whether the number at ``path`` is a size, count, rate or time, which 0 and 1e-308 are not."""
    return next(p for p in reversed(path) if isinstance(p, str)) in POSITIVE


def replaced(node: object, path: KeyPath, value: object) -> object:
    """A copy of ``node`` with ``value`` at ``path``; only the containers on the way are new."""
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(node, dict):
        return {**node, head: replaced(node[head], rest, value)}
    assert isinstance(node, list) and isinstance(head, int)
    return [*node[:head], replaced(node[head], rest, value), *node[head + 1 :]]


def parse(name: str, changes: dict[KeyPath, object]) -> tuple[Fields, Scenario | None]:
    """Parse a document with numbers replaced; the problems are in the returned Fields."""
    label, doc = DOCS[name]
    value = doc.value
    for path, new in changes.items():
        value = replaced(value, path, new)
    fields = Fields(label, YamlDocument(value, doc.lines), DATA)
    return fields, parse_document(fields, CATALOG)


def problems(name: str, path: KeyPath, value: object) -> Fields:
    """The Fields after parsing a document with the number at ``path`` replaced by ``value``."""
    return parse(name, {path: value})[0]


def assert_one_problem_at(fields: Fields, path: KeyPath, value: object) -> None:
    """Exactly one problem, at ``path`` and its line."""
    got = [str(p) for p in fields.problems]
    assert len(got) == 1, f"{path} = {value}: {got}"
    assert fields.problems[0].path == path, got
    assert fields.problems[0].line == fields.doc.line(path), got


def test_every_document_parses_and_the_walk_finds_its_fields():
    for name in DOCS:
        fields, scenario = parse(name, {})
        assert scenario is not None and not fields.problems, [str(p) for p in fields.problems]
    found = {field(path) for _, path in CASES}
    assert {("floor", "size", 0), ("warehouse", "aisle"), ("moving", "*", "speed")} <= found
    assert ("planner", "local_params", "weights", 1) in found
    assert len(CASES) > 100


@pytest.mark.parametrize("name", sorted(DOCS))
def test_extreme_values_are_refused_at_their_key(name):
    for doc_name, path in CASES:
        if doc_name != name:
            continue
        for value in NEVER:
            assert_one_problem_at(problems(name, path, value), path, value)
        for value in SOMETIMES:
            fields = problems(name, path, value)
            if value == 0 and path in NEEDED and fields.problems:
                assert [p.path[: len(NEEDED[path])] for p in fields.problems] == [NEEDED[path]]
            elif fields.problems or needs_positive(path):
                assert_one_problem_at(fields, path, value)


def test_huge_integers_are_refused_not_converted():
    path: KeyPath = ("obstacles", 0, "box", 2)
    fields = problems("every_key", path, 10**400)
    assert_one_problem_at(fields, path, 10**400)
    assert fields.problems[0].message == "expected a finite number, got about 1e400"


def test_an_exponent_yaml_reads_as_text_says_so():
    text = EVERY_KEY.replace("box: [1.0, 0.5, 0.8]", "box: [1.0, 0.5, 1e308]")
    fields = Fields("F", parse_yaml(text), DATA)
    parse_document(fields, CATALOG)
    assert [str(p) for p in fields.problems] == [
        "F:17 obstacles[0].box[2]: expected a number, got text '1e308' "
        "(YAML reads it as text: write 1.0e+3, not 1e3)"
    ]


@settings(max_examples=150)
@given(
    case=st.sampled_from(CASES),
    value=st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-(2**80), 2**80),
    ),
)
def test_any_number_in_any_field_is_parsed_or_refused(case, value):
    name, path = case
    fields = problems(name, path, value)
    at_key = [p for p in fields.problems if p.path == path]
    assert len(at_key) <= 1
    if not math.isfinite(float(value)) or abs(value) > 1e300:
        assert_one_problem_at(fields, path, value)


SMALL = sorted(name for name in DOCS if name.startswith(("trap", "paper_exp1", "paper_minor")))


@settings(max_examples=40)
@given(
    case=st.sampled_from([c for c in CASES if c[0] in SMALL]),
    value=st.sampled_from(NEVER + SOMETIMES),
)
def test_what_parses_also_builds_or_is_refused(case, value):
    name, path = case
    fields, scenario = parse(name, {path: value})
    try:
        world = checked_world(fields, scenario, CATALOG)
    except ScenarioError as exc:
        assert exc.problems and all(str(p).startswith(DOCS[name][0]) for p in exc.problems)
        return
    assert isinstance(world, World)


def _aisle(*args: str) -> subprocess.CompletedProcess[str]:
    """Run the command line in its own process, so a crash in a library shows as a signal."""
    cmd = [sys.executable, "-m", "aisle", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)


def test_a_box_1e308_tall_is_one_line_and_exit_two(tmp_path, capsys):
    shipped = Path(DOCS["trap_multi"][0])
    text = shipped.read_text()
    assert "box: [0.5, 3.0, 1.0]" in text
    bad = tmp_path / "tall.yaml"
    bad.write_text(text.replace("box: [0.5, 3.0, 1.0]", "box: [0.5, 3.0, 1.0e+308]", 1))
    line = next(i for i, t in enumerate(bad.read_text().splitlines(), 1) if "1.0e+308" in t)
    expected = f"{bad}:{line} obstacles[0].box[2]: must be <= 100, got 1e+308"
    validated = _aisle("validate", str(bad))
    assert (validated.returncode, validated.stdout.splitlines()) == (2, [expected])
    assert "Warning" not in validated.stderr
    assert main(["run", str(bad), "--quiet", "--out", str(tmp_path / "x.mcap")]) == 2
    out, err = capsys.readouterr()
    assert (out, err.splitlines()) == ("", [f"aisle: error: {expected}"])


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("warehouse", "origin", 0), 0.1, "must be >= 0.2 (inside the walls), got 0.1"),
        (("obstacles", 0, "box", 0), 40, "must be <= 36.0555 (the floor's diagonal), got 40"),
        (("obstacles", 1, "cylinder", "radius"), 19, "must be <= 18.0278 (half the floor's"),
        (("obstacles", 2, "polygon", "points", 1, 0), -37, "must be >= -36.0555 (the floor's"),
        (("moving", 0, "speed"), 1e-308, "must be >= 0.01, got 1e-308"),
        (("planner", "local_params", "nested", "gain"), 2e6, "must be <= 1e+06, got 2000000.0"),
    ],
)
def test_bounds_that_depend_on_the_floor_or_the_walls(path, value, message):
    fields = problems("every_key", path, value)
    assert_one_problem_at(fields, path, value)
    assert fields.problems[0].message.startswith(message)


def test_the_shelf_count_is_checked_before_any_shelf_is_made():
    blocks: KeyPath = ("warehouse", "blocks")
    fields, _ = parse("every_key", {(*blocks, 0): 100, (*blocks, 1): 100})
    assert [(p.path, p.message) for p in fields.problems] == [
        (("warehouse",), "the layout has 40,000 shelf units; at most 20,000 are supported")
    ]


def test_mesh_files_too_big_for_the_floor(tmp_path):
    cube = trimesh.creation.box()
    faces = "\n".join("f " + " ".join(str(i + 1) for i in face) for face in cube.faces)
    for name, factor in (("cube.obj", 1.0), ("far.obj", 1e308)):
        vertices = "\n".join(
            "v " + " ".join(repr(float(factor * c)) for c in v) for v in cube.vertices
        )
        (tmp_path / name).write_text(f"{vertices}\n{faces}\n")
    text = textwrap.dedent("""\
        name: meshes
        seed: 1
        floor: {size: [10, 10]}
        obstacles:
          - {name: big, mesh: {file: cube.obj, scale: 1000}, pose: [5, 5]}
          - {name: far, mesh: {file: far.obj}, pose: [5, 5]}
        robots:
          - {id: r1, spec: diffbot, start: [1, 1], goal: [2, 2]}
        """)
    fields = Fields("F", parse_yaml(text), tmp_path)
    with pytest.raises(ScenarioError) as info:
        checked_world(fields, parse_document(fields, CATALOG), CATALOG)
    got = [str(p) for p in info.value.problems]
    assert got == [
        "F:5 obstacles[0].mesh: the scaled mesh reaches 500 m from its origin and stands "
        "1000 m tall; at most 14.1421 m (the floor's diagonal) and 100 m",
        f"F:6 obstacles[1].mesh.file: mesh file '{tmp_path / 'far.obj'}' has vertex "
        "coordinates beyond 10000 m of its origin",
    ]
