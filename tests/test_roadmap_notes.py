"""`aisle validate` tells a PIBT user where the roadmap has dead ends."""

from __future__ import annotations

from pathlib import Path

from aisle.cli import main

# A 12 m x 8 m room whose east wall has a 1.2 m wide bay: the pick station at its end can be
# reached by one lane only, a dead end for PIBT.
DEAD_END = """\
name: bay
seed: 1
floor: {size: [12.0, 8.0], resolution: 0.1}
obstacles:
  - {name: north, box: [3.0, 3.4, 1.0], pose: [10.5, 6.3, 0]}
  - {name: south, box: [3.0, 3.4, 1.0], pose: [10.5, 1.7, 0]}
stations:
  - {name: bay_end, kind: pick, position: [11.5, 4.0]}
  - {name: out, kind: drop, position: [2.0, 4.0]}
robots:
  - {id: a, spec: diffbot, start: [2.0, 2.0, 0], tasks: [bay_end]}
  - {id: b, spec: diffbot, start: [2.0, 6.0, 0], tasks: [out]}
coordination: pibt
"""


def test_validate_names_the_dead_end_and_its_station(tmp_path: Path, capsys) -> None:
    path = tmp_path / "bay.yaml"
    path.write_text(DEAD_END)
    assert main(["validate", str(path)]) == 0
    out = capsys.readouterr().out
    assert "dead end" in out and "bay_end" in out


def test_validate_says_nothing_of_the_roadmap_without_pibt(tmp_path: Path, capsys) -> None:
    path = tmp_path / "bay.yaml"
    path.write_text(DEAD_END.replace("coordination: pibt", "coordination: right-of-way"))
    assert main(["validate", str(path)]) == 0
    assert "note:" not in capsys.readouterr().out
