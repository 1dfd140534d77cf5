"""Scenario keys set from the command line: `--set KEY=VALUE` values, paths and their errors,
problems that name the flag, and the flag on `aisle validate` and `aisle run`."""

from __future__ import annotations

from pathlib import Path

import pytest

from aisle.cli import main
from analysis.load import load as load_log
from runner.scenarios import catalog, load, resolve
from worlds.overrides import (
    OverrideError,
    apply_overrides,
    logged_text,
    parse_assignment,
    parse_assignments,
)
from worlds.scenario_checks import load_world
from worlds.scenario_fields import ScenarioError
from worlds.yaml_lines import parse_yaml

TEXT = """\
name: tiny
seed: 3
floor: {size: [12.0, 6.0], resolution: 0.1}
robots:
  - {id: a, spec: diffbot, start: [3.0, 3.0, 0], goal: [9.0, 3.0]}
  - {id: b, spec: diffbot, start: [9.0, 5.0, 180], goal: [3.0, 5.0]}
warehouse_free: 1
"""
GOOD = TEXT.replace("warehouse_free: 1\n", "episode: {max_time: 10}\n")


@pytest.mark.parametrize(
    ("text", "key", "value"),
    [
        ("fleet.count=120", "fleet.count", 120),
        ("orders.rate_per_hour=5.0e+3", "orders.rate_per_hour", 5000.0),
        ("coordination=none", "coordination", "none"),
        ("episode.safety=false", "episode.safety", False),
        ("floor.size=[20, 10]", "floor.size", [20, 10]),
        ("warehouse.shelf={length: 2.5}", "warehouse.shelf", {"length": 2.5}),
        (" planner.local = dwa", "planner.local", "dwa"),
        ("name=a=b", "name", "a=b"),
        ("episode.on_done=", "episode.on_done", None),
    ],
)
def test_values_are_read_as_yaml(text, key, value):
    assert parse_assignment(text) == (key, value)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("fleet.count", "--set fleet.count: expected KEY=VALUE, e.g. --set fleet.count=120"),
        ("=3", "--set =3: expected KEY=VALUE"),
        ("floor.size=[1, 2", "--set floor.size: the value '[1, 2' is not valid YAML"),
    ],
)
def test_malformed_assignments_are_one_line(text, message):
    with pytest.raises(OverrideError) as info:
        parse_assignment(text)
    assert str(info.value).startswith(message)


def test_a_later_assignment_of_a_key_wins():
    assert parse_assignments(["seed=1", "fleet.count=3", "seed=2"]) == {
        "seed": 2,
        "fleet.count": 3,
    }
    assert parse_assignments(None) == {}


def test_overrides_set_nested_keys_make_mappings_and_index_lists():
    doc = parse_yaml(GOOD)
    out = apply_overrides(
        doc,
        {"episode.max_time": 600, "fleet.count": 40, "robots.1.start": (4, 4), "seed": 9},
    )
    v = out.value
    assert isinstance(v, dict)
    assert v["episode"] == {"max_time": 600} and v["fleet"] == {"count": 40} and v["seed"] == 9
    assert v["robots"][1]["start"] == [4, 4] and v["robots"][0]["start"] == [3.0, 3.0, 0]
    assert doc.value["seed"] == 3 and doc.value["robots"][1]["start"] == [9.0, 5.0, 180]
    assert out.overrides[("robots", 1, "start")] == "robots.1.start"
    assert out.overrides[("fleet",)] == "fleet.count"  # made on the way
    assert ("robots", 1, "start") not in out.lines and ("robots", 1, "id") in out.lines
    assert apply_overrides(doc, {}) is doc


def test_a_whole_section_set_after_one_of_its_keys_replaces_it():
    out = apply_overrides(parse_yaml(GOOD), {"episode.max_time": 5, "episode": {"safety": True}})
    assert out.value["episode"] == {"safety": True}
    assert out.overrides == {("episode",): "episode"}
    assert out.override_of(("episode", "safety")) == (("episode",), "episode")
    assert out.override_of(("robots", 0)) is None


@pytest.mark.parametrize(
    ("key", "message"),
    [
        ("fleets.count",
         "--set fleets.count: unknown top-level key 'fleets' (did you mean 'fleet'?)"),
        ("colour", "--set colour: unknown top-level key 'colour'"),
        ("seed.x", "--set seed.x: seed is a number (3), not a mapping"),
        ("name.first", "--set name.first: name is text ('tiny'), not a mapping"),
        ("robots.2.id",
         "--set robots.2.id: robots is a list of 2 items; '2' is not one of its indexes"),
        ("robots.first", "--set robots.first: robots is a list of 2 items; 'first' is not one"),
        ("floor..size", "--set floor..size: empty part in the key path"),
    ],
)  # fmt: skip
def test_paths_that_cannot_apply_are_one_line(key, message):
    with pytest.raises(OverrideError) as info:
        apply_overrides(parse_yaml(TEXT), {key: 1})
    assert str(info.value).startswith(message)


def problems(tmp_path: Path, text: str, overrides: dict[str, object]) -> list[str]:
    path = tmp_path / "s.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_world(path, catalog(), overrides)
    return [line.replace(str(path), "F") for line in str(info.value).splitlines()]


def test_problems_in_overridden_values_name_the_flag_and_the_rest_their_line(tmp_path):
    got = problems(
        tmp_path,
        TEXT,
        {
            "episode.max_time": -1,
            "floor": {"size": [12.0, 6.0], "resolution": 0},
            "planner.locale": "dwa",
        },
    )
    assert got == [
        "F --set floor (floor.resolution): must be >= 0.005, got 0",
        "F --set planner.locale: unknown key (did you mean 'local'?)",
        "F --set episode.max_time: must be >= 0.01, got -1",
        "F:7 warehouse_free: unknown key (did you mean 'warehouse'?)",
    ]


def test_a_geometric_problem_in_an_overridden_value_names_the_flag(tmp_path):
    got = problems(tmp_path, GOOD, {"robots.0.goal": [30.0, 3.0]})
    assert got == [
        "F --set robots.0.goal: goal (30, 3) puts the 0.3 m robot off the floor 12 x 6 m"
    ]


def test_an_override_replaces_a_bad_value_of_the_file(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(GOOD.replace("max_time: 10", "max_time: -10"))
    world = load(path, overrides={"episode.max_time": 30})
    assert world.scenario.episode.max_time == 30


def test_validate_takes_set_and_reports_with_it(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text(GOOD)
    assert main(["validate", str(path), "--set", "episode.max_time=0"]) == 2
    assert capsys.readouterr().out.splitlines() == [
        f"{path} --set episode.max_time: must be >= 0.01, got 0"
    ]
    assert main(["validate", str(path), "--set", "planner.local=dwa", "--set", "seed=5"]) == 0
    assert ": ok (2 robots" in capsys.readouterr().out


def test_validate_counts_a_generated_fleet_set_from_the_command_line(capsys):
    assert main(["validate", "warehouse_shift", "--set", "fleet.count=25"]) == 0
    assert "ok (25 robots" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("flag", "message"),
    [
        ("fleets.count=3", "aisle: error: --set fleets.count: unknown top-level key 'fleets'"),
        ("seed.x=1", "aisle: error: --set seed.x: seed is a number (3), not a mapping"),
        ("seed", "aisle: error: --set seed: expected KEY=VALUE"),
    ],
)
def test_a_set_that_cannot_apply_is_one_line_and_exit_two(tmp_path, capsys, flag, message):
    path = tmp_path / "s.yaml"
    path.write_text(GOOD)
    for command in (["validate", str(path)], ["run", str(path), "--quiet"]):
        assert main([*command, "--set", flag]) == 2
        out, err = capsys.readouterr()
        assert out == "" and err.splitlines()[0].startswith(message), err
        assert len(err.splitlines()) == 1


def test_run_applies_set_and_the_log_names_it(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text(GOOD)
    out = tmp_path / "run.mcap"
    flags = ["--set", "episode.max_time=0.5", "--set", "robots.1.goal=[4.0, 5.0]"]
    assert main(["run", str(path), "--quiet", "--out", str(out), *flags]) in (0, 1)
    assert "0.5 s simulated" in capsys.readouterr().out
    text = load_log(out).scenario_text
    assert text == logged_text(GOOD, ["episode.max_time=0.5", "robots.1.goal=[4.0, 5.0]"])
    assert text.startswith(GOOD) and text.endswith("#   --set robots.1.goal=[4.0, 5.0]\n")


def test_logged_text_is_the_file_alone_without_flags():
    assert logged_text("name: x\n", []) == "name: x\n"
    assert logged_text("name: x", ["seed=1"]).splitlines()[1:] == [
        "# Set on the command line, applied before validation:",
        "#   --set seed=1",
    ]


def test_load_takes_overrides_for_a_shipped_name():
    world = load("warehouse_shift", overrides={"fleet.count": 12, "coordination": "none"})
    assert len(world.scenario.robots) == 12 and world.scenario.coordination == "none"
    assert resolve("warehouse_shift").exists()
