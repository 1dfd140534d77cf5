"""`aisle world`: the summary of a scenario, its picture, and its problems."""

from __future__ import annotations

from pathlib import Path

from aisle.cli import main

DATA = Path(__file__).parent / "data"


def test_summary_and_plot_of_a_shipped_scenario(tmp_path, capsys):
    out_png = tmp_path / "pics" / "small.png"
    assert main(["world", "warehouse_small", "--plot", str(out_png)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("warehouse_small (")
    assert "floor      24 x 16 m, grid 240 x 160 cells at 0.1 m" in out
    assert "robots     3" in out and "moving     1" in out
    assert "reachable by a diffbot centre (radius 0.3 m)" in out
    assert out_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out_png.stat().st_size > 20_000


def test_large_fleet_is_folded(capsys):
    assert main(["world", "warehouse_large"]) == 0
    out = capsys.readouterr().out
    assert "robots     50" in out and "... and 42 more" in out


def test_a_grid_map_becomes_boxes(tmp_path, capsys):
    scen = tmp_path / "grid.yaml"
    scen.write_text(
        "name: imported\nseed: 1\nfloor: {size: [161, 63], resolution: 0.5}\n"
        f"grid_map: {{file: {DATA / 'warehouse-10-20-10-2-1.map'}, resolution: 1.0}}\n"
        "robots:\n  - {id: a, spec: point, start: [143.5, 5.5], goal: [10.5, 46.5]}\n"
    )
    assert main(["world", str(scen)]) == 0
    assert "obstacles  204 (204 grid)" in capsys.readouterr().out


def test_problems_print_one_line_each_with_exit_two(tmp_path, capsys):
    scen = tmp_path / "bad.yaml"
    scen.write_text(
        "name: bad\nseed: 1\nfloor: {size: [10, 10]}\ngrid_map: {file: nowhere.map}\n"
        "robots:\n  - {id: a, spec: point, start: [1, 1], goal: [20, 1]}\n"
    )
    assert main(["world", str(scen)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        f"aisle: error: {scen}:4 grid_map.file: {tmp_path / 'nowhere.map'}: no such map file",
    ]


def test_unwritable_plot_fails_before_any_work(tmp_path, capsys):
    assert main(["world", "trap_single", "--plot", str(tmp_path)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert (
        err.strip() == f"aisle: error: --plot {tmp_path}: cannot write (not a writable file path)"
    )
