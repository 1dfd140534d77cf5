"""Bad input to the fleet commands: one line naming what is wrong, exit 2, no log."""

from __future__ import annotations

from pathlib import Path

from aisle.cli import main

# A corridor a diffbot fits in, but with no place to spare 0.15 m on each side: PIBT has
# no roadmap there.
NARROW = """\
name: narrow
seed: 1
floor: {size: [0.85, 6.0], resolution: 0.05}
robots:
  - {id: a, spec: diffbot, start: [0.425, 0.6, 90], goal: [0.425, 2.5]}
  - {id: b, spec: diffbot, start: [0.425, 5.4, -90], goal: [0.425, 4.0]}
coordination: pibt
"""


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_pibt_without_a_roadmap_is_one_line_and_writes_no_log(tmp_path: Path, capsys) -> None:
    path, out = tmp_path / "narrow.yaml", tmp_path / "narrow.mcap"
    path.write_text(NARROW)
    assert main(["run", str(path), "--quiet", "--out", str(out)]) == 2
    assert "coordination: pibt" in _one_line(capsys)
    assert not out.exists()


def test_validate_refuses_pibt_without_a_roadmap_and_accepts_the_others(
    tmp_path: Path, capsys
) -> None:
    path = tmp_path / "narrow.yaml"
    path.write_text(NARROW)
    assert main(["validate", str(path)]) == 2
    assert "pibt cannot run here" in capsys.readouterr().out
    assert main(["validate", str(path), "--set", "coordination=right-of-way"]) == 0


def test_an_unknown_coordinator_is_one_line(capsys) -> None:
    assert main(["run", "warehouse_small", "--coordination", "bogus"]) == 2
    line = _one_line(capsys)
    assert "--coordination" in line and "bogus" in line


def test_the_ideal_of_a_scenario_without_orders_is_one_line(capsys) -> None:
    assert main(["fleet-ideal", "warehouse_small"]) == 2
    assert "no orders" in _one_line(capsys)
