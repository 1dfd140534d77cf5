"""analysis on real warehouse_small episodes: live agreement, cut logs, the two commands."""

from __future__ import annotations

import csv
import io
import json
import shutil
from pathlib import Path

import pytest
from mcap.reader import make_reader

from aisle.cli import main
from analysis.load import load
from analysis.metrics import RUNNING, analyse
from runner.episode import EpisodeOptions, EpisodeResult, run_episode
from runner.scenarios import load as load_world
from runner.scenarios import resolve

RUNS = {
    "seed3": EpisodeOptions(seed=3),
    "dwa": EpisodeOptions(local_planner="dwa"),
    "crash": EpisodeOptions(planning=False, safety=False),
    "timeout": EpisodeOptions(max_time=5.0),
}
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def episodes(
    tmp_path_factory: pytest.TempPathFactory, small_run: tuple[EpisodeResult, Path]
) -> dict[str, tuple[Path, EpisodeResult]]:
    """Each run of RUNS logged once, and the shared run at the scenario's seed (``seed7``):
    its log and what the runner measured live."""
    folder = tmp_path_factory.mktemp("episodes")
    text = Path(resolve("warehouse_small")).read_text(encoding="utf-8")
    out = {"seed7": (small_run[1], small_run[0])}
    for name, options in RUNS.items():
        path = folder / f"{name}.mcap"
        out[name] = (path, run_episode(load_world("warehouse_small"), options, path, text))
    return out


def aisle(capsys: pytest.CaptureFixture, *argv: str) -> tuple[int, str, str]:
    """Run the aisle command line; (status, stdout, stderr)."""
    capsys.readouterr()
    status = main(list(argv))
    got = capsys.readouterr()
    return status, got.out, got.err


@pytest.mark.parametrize("name", ["seed7", *RUNS])
def test_recomputed_figures_equal_the_live_ones(episodes, name: str) -> None:
    path, live = episodes[name]
    a = analyse(load(path))
    assert a.robots == live.robots  # every RobotMetrics field, exactly
    assert a.fleet == live.fleet
    assert a.live_differences == ()
    assert not a.truncated


def test_the_runs_cover_every_ending(episodes) -> None:
    outcomes = {r.outcome for _, live in episodes.values() for r in live.robots}
    assert {"reached", "collided", "timeout"} <= outcomes


def cut_inside(path: Path, t: float) -> int:
    """A byte offset in the middle of the chunk of a finished log that holds sim time ``t``."""
    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    c = next(c for c in chunks if c.message_end_time >= t * 1e9)
    return c.chunk_start_offset + c.chunk_length // 2


def test_a_cut_log_is_analysed_as_far_as_it_goes(episodes, tmp_path: Path) -> None:
    path, live = episodes["seed7"]
    ends = sorted(r.time_s for r in live.robots)
    assert ends[-1] - ends[0] > 2.0, "the robots must not all end at once for this test"
    cut = tmp_path / "cut.mcap"
    # Cut in the chunk after the one that holds the first robot's end: that end is kept.
    with open(path, "rb") as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    kept = next(c for c in chunks if c.message_end_time >= ends[0] * 1e9).message_end_time
    assert kept < ends[-1] * 1e9, "the log's chunks must split the robots' ends"
    cut.write_bytes(path.read_bytes()[: cut_inside(path, kept / 1e9 + 1e-6)])
    a = analyse(load(cut))
    assert a.truncated and a.truncated_at_s is not None
    assert a.truncated_at_s < live.fleet.duration_s
    ended = [r for r in a.robots if r.outcome != RUNNING]
    running = [r for r in a.robots if r.outcome == RUNNING]
    assert ended and running  # the cut falls between the first and the last arrival
    by_id = {r.robot: r for r in live.robots}
    for r in ended:  # a robot done before the cut has all its figures in the log
        assert r == by_id[r.robot]
    for r in running:
        assert r.time_s <= a.truncated_at_s < by_id[r.robot].time_s


def test_analyse_table_json_and_csv(episodes, capsys) -> None:
    path, live = episodes["seed7"]
    status, out, err = aisle(capsys, "analyse", str(path))
    assert status == 0 and err == ""
    assert "warehouse_small (seed 7)" in out and "fleet: 3/3 arrived" in out
    assert f"{live.robots[0].length_m:.2f}" in out

    status, out, _ = aisle(capsys, "analyse", str(path), "--json")
    doc = json.loads(out)
    assert status == 0 and set(doc) >= {"robots", "fleet", "truncated"}
    assert doc["truncated"] is False and doc["live_summary_agrees"] is True
    first = doc["robots"][0]
    assert {"robot", "outcome", "length_m", "turns", "time_s"} <= set(first)
    assert (first["robot"], first["turns"]) == (live.robots[0].robot, live.robots[0].turns)
    assert first["time_s"] == live.robots[0].time_s
    assert doc["fleet"]["makespan_s"] == live.fleet.makespan_s

    status, out, _ = aisle(capsys, "analyse", str(path), "--csv")
    rows = list(csv.DictReader(io.StringIO(out)))
    assert status == 0 and [r["robot"] for r in rows] == [r.robot for r in live.robots]
    assert float(rows[1]["length_m"]) == live.robots[1].length_m
    assert float(rows[0]["fleet_sum_of_costs_s"]) == live.fleet.sum_of_costs_s


def test_analyse_a_folder_with_a_bad_and_a_cut_log(episodes, tmp_path, capsys):
    folder = tmp_path / "logs"
    folder.mkdir()
    for name in ("seed7", "crash"):
        shutil.copy(episodes[name][0], folder / f"{name}.mcap")
    (folder / "broken.mcap").write_bytes(b"this is not a log at all")
    (folder / "notes.txt").write_text("ignored: not *.mcap\n")
    whole = episodes["seed3"][0]
    (folder / "zcut.mcap").write_bytes(whole.read_bytes()[: cut_inside(whole, 5.0)])
    status, out, err = aisle(capsys, "analyse", str(folder), "--json")
    assert status == 2
    assert err.strip().splitlines() == [
        f"aisle: error: log file '{folder / 'broken.mcap'}' is not an MCAP file"
    ]
    docs = json.loads(out)
    assert [Path(d["log"]).name for d in docs] == ["crash.mcap", "seed7.mcap", "zcut.mcap"]
    assert [d["truncated"] for d in docs] == [False, False, True]
    assert docs[0]["robots"][0]["outcome"] == "collided"

    status, out, err = aisle(capsys, "analyse", str(folder / "zcut.mcap"))
    assert status == 0 and "truncated at t = " in out and RUNNING in out


def test_a_bad_file_alone_is_one_line_and_exit_2(tmp_path, capsys) -> None:
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"\x89MCAP0\r\n" + bytes(range(256)) * 4)
    for extra in ([], ["--json"]):
        status, out, err = aisle(capsys, "analyse", str(bad), *extra)
        assert status == 2 and out == ""
        assert len(err.strip().splitlines()) == 1 and f"'{bad}'" in err
        assert "Traceback" not in err


def test_plots_are_written_from_the_log_alone(episodes, tmp_path, capsys) -> None:
    path = tmp_path / "elsewhere" / "copied.mcap"  # the log away from its scenario file
    path.parent.mkdir()
    shutil.copy(episodes["crash"][0], path)
    plots = tmp_path / "plots"
    status, out, _ = aisle(capsys, "analyse", str(path), "--plot", str(plots))
    assert status == 0 and "plots written" in out
    written = sorted(p.name for p in plots.iterdir())
    assert written == ["copied-speed-clearance.png", "copied-trajectories.png", "copied-waits.png"]
    for p in plots.iterdir():
        data = p.read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000


def test_compare_two_planners_names_the_differences(episodes, capsys) -> None:
    (a, apf), (b, dwa) = episodes["seed7"], episodes["dwa"]
    status, out, err = aisle(capsys, "compare", str(a), str(b))
    assert status == 0 and err == ""
    assert f"A = {a}" in out and f"B = {b}" in out and "B - A" in out
    r = 0
    sooner = "A" if apf.robots[r].time_s < dwa.robots[r].time_s else "B"
    assert f"r1: {sooner} arrived sooner" in out
    if apf.robots[r].turns != dwa.robots[r].turns:
        fewer = "A" if apf.robots[r].turns < dwa.robots[r].turns else "B"
        assert f"r1: {fewer} turned less" in out

    status, out, _ = aisle(capsys, "compare", str(a), str(b), "--json")
    doc = json.loads(out)
    assert status == 0 and [d["label"] for d in doc["logs"]] == ["A", "B"]
    turns = next(x for x in doc["rows"] if x["robot"] == "r1" and x["figure"] == "turns")
    assert turns["values"] == [apf.robots[0].turns, dwa.robots[0].turns]
    assert doc["differences"]


def test_compare_two_seeds_and_refuse_other_scenarios(episodes, tmp_path, capsys):
    from tests.test_analysis import write_handmade

    s7, s3 = episodes["seed7"][0], episodes["seed3"][0]
    status, out, _ = aisle(capsys, "compare", str(s7), str(s3))
    assert status == 0 and "(seed 7," in out and "(seed 3," in out
    other = tmp_path / "other.mcap"
    write_handmade(other)
    status, out, err = aisle(capsys, "compare", str(s7), str(other))
    assert status == 2 and out == ""
    assert err.strip().splitlines() == [
        f"aisle: error: cannot compare logs of different scenarios: '{s7}' is "
        f"'warehouse_small', '{other}' is 'handmade'"
    ]


def test_compare_judges_paths_only_between_arrivals(episodes, capsys) -> None:
    (a, _), (b, crash) = episodes["seed7"], episodes["crash"]
    assert all(r.outcome == "collided" for r in crash.robots)
    status, out, _ = aisle(capsys, "compare", str(a), str(b))
    assert status == 0
    assert "r1: reached in A, collided in B" in out
    assert "shorter path" not in out and "turned less" not in out  # B only crashed early
    assert "finished sooner" not in out and "fleet: A had more robots arrive" in out
