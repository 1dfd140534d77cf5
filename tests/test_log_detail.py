"""The log's detail levels, its protobuf fleet state read by the protobuf library, its size."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from hypothesis import given
from hypothesis import strategies as st
from mcap.reader import make_reader

from aisle.cli import main
from analysis.load import load
from planners.episode_metrics import sampled
from runner.episode import EpisodeOptions, run_episode
from runner.log import topics
from runner.log.errors import LogError
from runner.log.messages import fleet_state
from runner.log.proto import _unzigzag, _zigzag_varints, decode_fleet_state, fleet_state_schema
from runner.log.reader import open_log
from runner.scenarios import load as load_scenario
from runner.scenarios import resolve

REPO = Path(__file__).resolve().parents[1]


def _protobuf_class() -> type:
    """aisle.FleetState as the protobuf library builds it from the logged schema."""
    pool = descriptor_pool.DescriptorPool()
    for f in descriptor_pb2.FileDescriptorSet.FromString(fleet_state_schema()).file:
        pool.Add(f)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName("aisle.FleetState"))


def test_the_protobuf_library_reads_the_fleet_state_exactly() -> None:
    rng = np.random.default_rng(4)
    n = 7
    cols = {k: rng.normal(size=n) * 30 for k in ("x", "y", "v", "clearance")}
    cols["clearance"][3] = math.inf
    view = {k: rng.normal(size=n) for k in ("yaw", "omega", "cmd_v", "cmd_omega")}
    state = fleet_state(
        12_345_678_901, [f"r{i}" for i in range(n)], **cols, **view, mode=["apf"] * n,
        force_x=rng.normal(size=n) * 1e9, force_y=np.full(n, math.nan), obstacles=["cart"],
        obstacle_x=[1.5], obstacle_y=[2.25], obstacle_yaw=[0.1],
    )  # fmt: skip
    data = state.encode()
    msg = _protobuf_class().FromString(data)
    assert (msg.timestamp.seconds, msg.timestamp.nanos) == (12, 345_678_901)
    fields = {"x": "x_mm", "y": "y_mm", "v": "v_mm_s", "clearance": "clearance_mm"}
    for k, v in cols.items():
        whole = [round(a * 1000) if math.isfinite(a) else 2**40 for a in v.tolist()]
        assert list(getattr(msg, fields[k])) == whole  # whole mm, inf as its marker
        back = decode_fleet_state(data)[k]
        assert back.tolist() == [sampled(a) for a in v.tolist()]  # the runner's own samples
    assert list(msg.yaw_mrad) == np.rint(view["yaw"] * 1000).astype(int).tolist()
    assert list(msg.force_y_milli) == [0] * n  # not finite: 0
    assert list(msg.force_x_milli) == [0] * n  # beyond sint32: 0
    assert list(msg.obstacle_y) == [2.25] and list(msg.robots)[-1] == "r6"
    assert msg.SerializeToString(deterministic=True) == data


def _episode(tmp: Path, detail: str) -> Path:
    out = tmp / f"{detail}.mcap"
    options = EpisodeOptions(max_time=6.0, backend="planar", log_detail=detail)  # type: ignore[arg-type]
    path = resolve("warehouse_small")
    run_episode(load_scenario(path), options, out, Path(path).read_text())
    return out


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp("detail")
    return {d: _episode(tmp, d) for d in ("full", "fleet", "summary")}


def _topics(path: Path) -> set[str]:
    with path.open("rb") as f:
        summary = make_reader(f).get_summary()
        assert summary is not None
        return {c.topic for c in summary.channels.values()}


def test_each_detail_holds_its_topics_and_full_is_largest(logs: dict[str, Path]) -> None:
    full, fleet, summary = (_topics(logs[d]) for d in ("full", "fleet", "summary"))
    scans = {t for t in full if t.endswith("/scan")}
    assert scans and {topics.STATE, topics.TF, topics.SCENE, topics.TIMING} <= full
    assert not {t for t in full if t.endswith("/pose")}  # poses live on /tf and in the state
    assert fleet == {t for t in full if not t.startswith("/robots/")}
    assert summary == {topics.EVENTS, topics.EVENTS_LOG, topics.SUMMARY}
    sizes = [logs[d].stat().st_size for d in ("full", "fleet", "summary")]
    assert sizes == sorted(sizes, reverse=True) and sizes[2] < sizes[1] < sizes[0]
    for d, path in logs.items():
        log = open_log(path)
        assert log.run["log_detail"] == d and log.attachments[0].name == "scenario.yaml"


def test_fleet_logs_recompute_the_live_figures_and_summary_logs_say_why_not(
    logs: dict[str, Path],
) -> None:
    for d in ("full", "fleet"):
        episode = load(logs[d])
        assert len(episode.trajectories) == 3
    with pytest.raises(LogError, match="--log summary") as caught:
        load(logs["summary"])
    assert "\n" not in str(caught.value)


def test_the_per_tick_topics_stay_small(logs: dict[str, Path]) -> None:
    with logs["full"].open("rb") as f:
        sizes = [
            len(m.data)
            for _, c, m in make_reader(f).iter_messages()
            if c.topic in (topics.STATE, topics.TF) or c.topic.endswith("/scan")
        ]
    log = open_log(logs["full"])
    robot_ticks = 3 * (round(log.last_log_time_ns / 50e6) + 1)
    # Packed state columns, the 5 Hz view and short view numbers keep these topics under
    # 300 bytes a robot-tick (schema 2's JSON state alone took about 200 for 3 robots).
    assert sum(sizes) / robot_ticks < 300


def _cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """Exit status and stderr of ``aisle`` run in this process."""
    try:
        code = main(args)
    except SystemExit as stop:
        code = stop.code if isinstance(stop.code, int) else 1
    return code, capsys.readouterr().err


def test_a_bad_log_flag_is_one_line_and_exit_2(tmp_path: Path, capsys) -> None:
    out = tmp_path / "x.mcap"
    code, err = _cli(["run", "warehouse_small", "--log", "everything", "--out", str(out)], capsys)
    assert code == 2 and not out.exists()
    lines = [line for line in err.splitlines() if "error" in line]
    assert len(lines) == 1 and "--log" in lines[0] and "everything" in lines[0]


def test_a_bad_episode_log_key_names_it(tmp_path: Path, capsys) -> None:
    out = str(tmp_path / "x.mcap")
    code, err = _cli(["run", "warehouse_small", "--set", "episode.log=loud", "--out", out], capsys)
    assert code == 2 and "episode.log" in err and len(err.strip().splitlines()) == 1


@given(st.lists(st.integers(-(2**41), 2**41), max_size=60))
def test_packed_zigzag_varints_round_trip(values: list[int]) -> None:
    """The compiled varint packer against the decoder and the plain definition."""
    arr = np.array(values, dtype=np.int64)
    data = _zigzag_varints(arr)
    assert _unzigzag(data).tolist() == values
    expected = bytearray()
    for v in values:
        z = (v << 1) ^ (v >> 63)
        while z >= 0x80:
            expected.append((z & 0x7F) | 0x80)
            z >>= 7
        expected.append(z)
    assert data == bytes(expected)


def test_a_state_between_view_ticks_leaves_the_view_columns_out() -> None:
    """Heading, commands and force are written at the view rate; the ticks between carry
    only the columns the metrics are computed from."""
    kw = dict(x=[1.0, 2.0], y=[0.5, 0.25], v=[0.3, 0.0], clearance=[1.5, math.inf],
              mode=["apf", "wait"])  # fmt: skip
    view = dict(yaw=[0.1, -0.2], omega=[0.0, 0.5], cmd_v=[0.3, 0.0], cmd_omega=[0.0, 0.5],
                force_x=[1.0, 2.0], force_y=[0.0, -1.0])  # fmt: skip
    full = decode_fleet_state(fleet_state(0, ["a", "b"], **kw, **view).encode())
    bare = fleet_state(50_000_000, ["a", "b"], **kw)
    thin = decode_fleet_state(bare.encode())
    assert full["yaw"].tolist() == [0.1, -0.2] and len(thin["yaw"]) == 0
    assert thin["x"].tolist() == full["x"].tolist() == [1.0, 2.0]
    assert thin["clearance"].tolist() == [1.5, math.inf]
    assert len(bare.encode()) < len(fleet_state(0, ["a", "b"], **kw, **view).encode())
    with pytest.raises(ValueError, match="yaw has 1 values"):
        fleet_state(0, ["a", "b"], **kw, **{**view, "yaw": [0.1]})
