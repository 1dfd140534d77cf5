"""`aisle validate`: every shipped scenario is valid; problems print one line each, exit 2."""

from __future__ import annotations

from pathlib import Path

from aisle.cli import main
from runner.scenarios import shipped_scenarios

EXPECTED = {
    "warehouse_small", "warehouse_large", "paper_exp1", "paper_exp2", "paper_exp3",
    "paper_exp4", "paper_minor", "paper_moderate", "paper_multiple", "trap_single", "trap_multi",
}  # fmt: skip


def test_every_shipped_scenario_validates(capsys):
    files = shipped_scenarios()
    assert {f.stem for f in files} >= EXPECTED
    assert main(["validate", *map(str, files)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert sum(": ok (" in line for line in out) == len(files)
    # Besides one ok line a file, only notes (a PIBT scenario's off-roadmap stations).
    assert all(": ok (" in line or ": note: " in line for line in out)


def test_shipped_names_resolve(capsys):
    assert main(["validate", "trap_single"]) == 0
    assert "trap_single.yaml: ok" in capsys.readouterr().out


def test_problems_are_listed_and_exit_is_two(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "name: x\nseed: 1\nfloor: {size: [4, 4]}\nrobots:\n  - id: a\n"
        "    spec: diffbot\n    start: [9, 9]\n    goal: [1, 1]\n    colour: red\n"
    )
    good = shipped_scenarios()[0]
    code = main(["validate", str(bad), str(good)])
    captured = capsys.readouterr()
    assert code == 2
    lines = captured.out.splitlines()
    assert f"{bad}:9 robots[0].colour: unknown key" in lines
    assert lines[-1].startswith(str(good)) and ": ok (" in lines[-1]
    assert captured.err.strip() == "aisle: 1 of 2 scenario files have problems"


def test_missing_file(tmp_path, capsys):
    missing = tmp_path / "missing.yaml"
    assert main(["validate", str(missing)]) == 2
    assert capsys.readouterr().out.strip() == f"{missing}:1 (document): no such scenario file"


def test_paths_in_messages_are_as_given(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("s.yaml").write_text("name: x\n")
    assert main(["validate", "s.yaml"]) == 2
    assert capsys.readouterr().out.startswith("s.yaml:1 (document): missing required key")
