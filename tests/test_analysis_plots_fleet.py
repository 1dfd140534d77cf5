"""Fleet plots at 100+ robots: the numbers they draw (bands, counts, throughput, waits) have
sane ranges, robots off the floor stop counting, and `aisle analyse --plot` writes them."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from aisle.cli import main
from analysis.load import load
from analysis.metrics import analyse, robot_ticks
from analysis.series import (
    MAX_POINTS,
    clearance_band,
    fleet_band,
    fleet_counts,
    speed_band,
    throughput,
    throughput_bin,
    wait_map,
)
from planners.fleet_metrics import holdings, plain_events, wait_positions
from runner.log import messages, topics
from runner.log.metadata import run_metadata
from runner.log.recorder import Recorder
from tests.fleet_log_helpers import FLOOR, SPEED, simulate_shift, write_shift

PNG = b"\x89PNG\r\n\x1a\n"
ROBOTS = 120


@pytest.fixture(scope="module")
def big_shift(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any]:
    """120 robots for 60 s, logged through the real Recorder."""
    shift = simulate_shift(ROBOTS, 600, seed=7)
    path = tmp_path_factory.mktemp("big") / "big-shift.mcap"
    write_shift(path, shift)
    return path, shift


def write_left_robot(path: Path) -> None:
    """Two robots for 10 s at dt 0.1: r2 arrives at t = 3 s and leaves the floor, after which
    its logged clearance is 14,000 m (as a robot taken off the floor logs)."""
    with Recorder(path) as rec:
        meta = run_metadata(1, "left", {})
        robot = {"spec": "diffbot", "radius": 0.3, "tasks": [["g", [5, 5]]]}
        robots = json.dumps({r: robot for r in ("r1", "r2")})
        meta.update(control_dt="0.1", floor=json.dumps([10.0, 10.0]), robots=robots)
        rec.metadata(topics.METADATA_NAME, meta)
        for k in range(101):
            t = round(k * 0.1 * 1e9)
            gone = k > 30
            state = messages.fleet_state(
                t, ["r1", "r2"], x=[0.05 * k, 2.0], y=[1.0, 2.0], yaw=[0, 0],
                v=[0.5, 0.0 if gone else 0.3], omega=[0, 0], cmd_v=[0.5, 0.3], cmd_omega=[0, 0],
                mode=["apf" if k < 100 else "timeout", "reached" if k >= 30 else "apf"],
                force_x=[0, 0], force_y=[0, 0],
                clearance=[1.0 + 0.01 * (k % 7), 14_362.7 if gone else 0.5 + 0.01 * k],
            )  # fmt: skip
            rec.write(topics.STATE, t, state)
            if k == 30:
                done = messages.event(t, "task_done", "r2", 2.0, 2.0, {"task": "g", "index": 0.0})
                rec.write(topics.EVENTS, t, done)
                rec.write(topics.EVENTS, t, messages.event(t, "goal_reached", "r2", 2.0, 2.0))
            if k == 100:
                rec.write(topics.EVENTS, t, messages.event(t, "timeout", "r1", 5.0, 1.0))


def test_bands_of_a_large_fleet_stay_in_range(big_shift) -> None:
    ep = load(big_shift[0])
    speed, clearance, counts = speed_band(ep), clearance_band(ep), fleet_counts(ep)
    assert len(speed.t) == 600 and speed.t[0] == 0.0 and speed.t[-1] == pytest.approx(59.9)
    for band in (speed, clearance):
        assert np.all(band.p5 <= band.p25) and np.all(band.p25 <= band.median)
        assert np.all(band.median <= band.p75) and np.all(band.p75 <= band.p95)
    assert speed.p5.min() >= 0.0 and speed.p95.max() <= SPEED + 1e-9
    assert clearance.p5.min() >= 0.2 and clearance.p95.max() <= 3.0
    assert speed.count.max() == ROBOTS  # every robot on the floor all shift
    assert clearance.count.max() <= ROBOTS  # ticks with nothing in range left out
    assert np.all(counts.moving <= counts.on_floor) and counts.on_floor.max() == ROBOTS
    assert 0 < counts.moving.mean() < ROBOTS


def test_long_logs_are_binned_and_the_bands_are_numpys_percentiles() -> None:
    rng = np.random.default_rng(4)
    t = np.arange(5000) * 0.05
    values = rng.uniform(0, 2, size=(5000, 130))
    mask = rng.random((5000, 130)) < 0.7
    band = fleet_band(t, values, mask)
    assert len(band.t) <= MAX_POINTS and band.t[0] == pytest.approx(t[:3].mean())
    first = values[:3][mask[:3]]
    assert band.median[0] == pytest.approx(np.percentile(first, 50))
    assert band.p95[0] == pytest.approx(np.percentile(first, 95))
    assert band.count[0] == pytest.approx(mask[:3].sum(axis=1).mean())
    empty = fleet_band(t[:4], values[:4], np.zeros((4, 130), dtype=bool))
    assert np.isnan(empty.median).all() and (empty.count == 0).all()


def test_throughput_over_time_adds_up_to_the_orders_done(big_shift) -> None:
    path, shift = big_shift
    series = throughput(load(path))
    assert series is not None and series.bin_s == 5.0  # a minute's log: about 12 bins
    assert series.edges[0] == 0.0 and series.edges[-1] == pytest.approx(shift.end)
    assert series.cumulative[-1] == shift.fleet.orders_done
    widths = np.diff(series.edges)
    assert (series.per_minute * widths / 60.0).sum() == pytest.approx(shift.fleet.orders_done)
    assert throughput_bin(1800.0) == 60.0 and throughput_bin(25.0) == 5.0


def test_the_wait_map_covers_the_floor_and_every_waiting_tick(big_shift) -> None:
    ep = load(big_shift[0])
    a = analyse(ep)
    ends = {r.robot: r.time_s for r in a.robots}
    waits = wait_map(ep, ends)
    assert waits.with_orders
    assert (waits.x_edges[0], waits.y_edges[0]) == (0.0, 0.0)
    assert waits.x_edges[-1] >= FLOOR[0] and waits.x_edges[-1] < FLOOR[0] + 0.5
    assert waits.y_edges[-1] >= FLOOR[1] and waits.y_edges[-1] < FLOOR[1] + 0.5
    held = holdings(plain_events(ep.events), ends)
    points = wait_positions(robot_ticks(ep), held)
    assert waits.points == len(points) > 0
    assert waits.seconds.sum() == pytest.approx(len(points) * 0.1)


def test_a_robot_off_the_floor_stops_counting(tmp_path: Path) -> None:
    path = tmp_path / "left.mcap"
    write_left_robot(path)
    ep = load(path)
    r1, r2 = analyse(ep).robots
    assert r2.outcome == "reached" and r2.time_s == pytest.approx(3.0)
    assert r2.min_clearance_m == 0.5
    assert r2.mean_clearance_m == pytest.approx(np.mean([0.5 + 0.01 * k for k in range(31)]))
    clearance = clearance_band(ep)
    assert np.nanmax(clearance.p95) < 1.1  # not 14,000 m
    assert clearance.count[:31].tolist() == [2.0] * 31 and clearance.count[31] == 1.0
    counts = fleet_counts(ep)
    assert counts.on_floor[31:].tolist() == [1.0] * 70
    assert not math.isinf(r1.mean_clearance_m)


def aisle(capsys: pytest.CaptureFixture, *argv: str) -> tuple[int, str, str]:
    """Run the aisle command line; (status, stdout, stderr)."""
    capsys.readouterr()
    status = main(list(argv))
    got = capsys.readouterr()
    return status, got.out, got.err


def test_aisle_analyse_plots_a_large_fleet(big_shift, tmp_path, capsys) -> None:
    plots = tmp_path / "plots"
    status, out, _ = aisle(capsys, "analyse", str(big_shift[0]), "--plot", "--out", str(plots))
    assert status == 0 and "plots written" in out
    names = sorted(p.name for p in plots.iterdir())
    assert names == [f"big-shift-{kind}.png" for kind in
                     ("speed-clearance", "throughput", "trajectories", "waits")]  # fmt: skip
    for p in plots.iterdir():
        data = p.read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000
    status, _, _ = aisle(capsys, "analyse", str(big_shift[0]), "--plot", str(plots),
                         "--robots", "r001,r050", "--json")  # fmt: skip
    assert status == 0


def test_plots_go_next_to_the_log_without_a_folder(tmp_path, capsys, monkeypatch) -> None:
    path = tmp_path / "logs" / "left.mcap"
    path.parent.mkdir()
    write_left_robot(path)
    status, out, _ = aisle(capsys, "analyse", "--plot", str(path), "--per-robot")
    assert status == 0
    pngs = ["left-speed-clearance.png", "left-trajectories.png", "left-waits.png"]
    assert sorted(p.name for p in path.parent.glob("*.png")) == pngs
    assert str(path.parent / "left-waits.png") in out
    here = tmp_path / "here"
    here.mkdir()
    monkeypatch.chdir(here)
    assert aisle(capsys, "analyse", str(path), "--plot", ".")[0] == 0  # "." is a folder
    assert sorted(p.name for p in here.glob("*.png")) == pngs


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--plot", "{dir}", "--robots", "r1,r9"], "--robots: r9 not in log"),
        (["--per-robot"], "--per-robot: only with --plot"),
        (["--robots", "r1,,r2", "--plot"], "expected robot ids separated by commas"),
        (["--plot", "{dir}", "--out", "{dir}2"], "--plot already names the folder"),
    ],
)
def test_bad_plot_flags_are_one_line_and_exit_two(tmp_path, capsys, argv, needle) -> None:
    path = tmp_path / "left.mcap"
    write_left_robot(path)
    argv = [a.replace("{dir}", str(tmp_path / "plots")) for a in argv]
    status, _, err = aisle(capsys, "analyse", str(path), *argv)
    assert status == 2 and needle in err and len(err.strip().splitlines()) == 1
