"""The GUI: `aisle run --gui` under Xvfb shows the whole floor without PyBullet's empty panes,
with each robot's label, path and goal; the view redraws only what changed, and the overlay
replaces its debug items instead of adding more."""

from __future__ import annotations

import os
import queue
import re
import subprocess
import sys
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from matplotlib import image

from analysis.load import load as load_log
from robots.spec import get_spec
from robots.urdf_paths import urdf_path
from runner.env import FleetEnv
from runner.episode_view import PALETTE, VIEW_RATE, EpisodeView
from runner.policy.stack import PlannerStack, StackOptions, robot_generators
from runner.scenarios import load
from runner.sim import Sim, overlay
from runner.sim.bullet import FLOOR_RGBA, STATIC_RGBA
from runner.sim.overlay import PATH_SPACING, Overlay, path_dots
from tests.x_screen import screenshot, virtual_screen, xvfb_binary
from worlds.scenario import Pose2D

#: The GUI run's sim-time limit (s), and the sim time whose progress line cues the
#: screenshot: three seconds before the end, as the run is paced to real time.
GUI_MAX_TIME = 4.0
SHOT_AT = 1.0
#: Wall time (s) the window gets to draw the latest tick before a screenshot, how many
#: looks it gets, and the mean pixel value under which a screenshot is still blank.
SETTLE = 0.3
DRAW_TRIES = 8
BLANK_MEAN = 10.0
#: The longest (s) the GUI run may take before the test gives up on it.
RUN_TIMEOUT = 90.0
#: Least share of the screen in the floor's and the shelves' colours, least pixels in the
#: robots' colour and in each robot's path colour, most share in the bright neutral grey of
#: PyBullet's side panels and camera previews.
MIN_FLOOR, MIN_STATIC = 0.25, 0.10
MIN_ROBOT_PIXELS, MIN_PATH_PIXELS = 300, 200
MAX_PANE = 0.01
#: The screen's outer band (pixels) must hold none of the floor or the shelves and walls,
#: and they must span this much of the screen's width or height: the camera frames all of
#: them. Usually they span over 90 %; now and then the window's projection is not yet its
#: own when the camera is placed and the frame comes out at about 70 %, still whole.
BORDER, MIN_SPAN = 6, 0.6
#: Lit surfaces are their colour scaled by light: this range of scales counts, with this
#: much residual (0-1 per channel). Paths and goals are unlit dots, so nearly exact.
LIT, LIT_RESIDUAL = (0.45, 1.0), 0.05
UNLIT, UNLIT_RESIDUAL = (0.9, 1.1), 0.08
#: A progress line's sim time.
_PROGRESS = re.compile(r"\[run\] t =\s*([0-9.]+)")


def _matches(img: np.ndarray, rgb: tuple[float, ...], scales: tuple[float, float],
             residual: float) -> np.ndarray:  # fmt: skip
    """Which pixels of an RGB image are ``rgb`` scaled by a factor in ``scales``."""
    p = img.reshape(-1, 3).astype(float) / 255.0
    c = np.asarray(rgb[:3], dtype=float)
    k = p @ c / (c @ c)
    off = np.linalg.norm(p - np.outer(k, c), axis=1)
    return ((k >= scales[0]) & (k <= scales[1]) & (off <= residual)).reshape(img.shape[:2])


def _body_rgb(spec: str) -> tuple[float, ...]:
    """The colour of a robot's body, from its URDF's "body" material."""
    root = ET.parse(urdf_path(spec)).getroot()
    colour = root.find("material[@name='body']/color")
    assert colour is not None
    return tuple(float(v) for v in colour.get("rgba", "").split()[:3])


def _first_drawn(display: str) -> np.ndarray:
    """A screenshot once the window has drawn a frame: on a loaded machine the first frames
    can come late, so look again every :data:`SETTLE` seconds for a while."""
    shot = screenshot(display)
    for _ in range(DRAW_TRIES):
        time.sleep(SETTLE)
        shot = screenshot(display)
        if shot.mean() > BLANK_MEAN:
            break
    return shot


def _run_and_shoot(display: str, tmp_path: Path) -> tuple[int, str, np.ndarray]:
    """Run `aisle run warehouse_small --gui` on ``display``; its exit status, its output and
    a screenshot taken once the run has passed :data:`SHOT_AT` s of sim time (the log is
    ``gui.mcap`` in ``tmp_path``)."""
    aisle = Path(sys.executable).with_name("aisle")
    cmd = [str(aisle), "run", "warehouse_small", "--gui", "--max-time", str(GUI_MAX_TIME),
           "--progress-every", "1", "--out", str(tmp_path / "gui.mcap")]  # fmt: skip
    out = tmp_path / "out.txt"
    lines: queue.Queue[str | None] = queue.Queue()
    with out.open("w") as stdout:
        proc = subprocess.Popen(cmd, env={**os.environ, "DISPLAY": display}, stdout=stdout,
                                stderr=subprocess.PIPE, text=True)  # fmt: skip
        assert proc.stderr is not None
        reader = threading.Thread(target=lambda: [*map(lines.put, proc.stderr), lines.put(None)])
        reader.start()
        try:
            shot, deadline = None, time.monotonic() + RUN_TIMEOUT
            while shot is None:
                line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
                assert line is not None, "the run ended before the screenshot"
                found = _PROGRESS.search(line)
                if found and float(found.group(1)) >= SHOT_AT:
                    shot = _first_drawn(display)
            code = proc.wait(timeout=max(1.0, deadline - time.monotonic()))
        finally:
            proc.kill()
            reader.join()
    image.imsave(tmp_path / "gui.png", shot)
    return code, out.read_text(), shot


@pytest.mark.skipif(xvfb_binary() is None, reason="no Xvfb binary: no X server to open a window")
def test_gui_run_shows_the_floor_robots_and_their_plans(tmp_path: Path) -> None:
    """A short GUI run ends as a timeout, logs its episode, and its window shows the framed
    floor, shelves, robots and every robot's path, with no empty panes."""
    with virtual_screen() as display:
        code, out, shot = _run_and_shoot(display, tmp_path)
    assert code == 1, out  # nobody finishes in 3 s: the exit status of robots not arrived
    assert f"log written to {tmp_path / 'gui.mcap'}" in out
    log = load_log(tmp_path / "gui.mcap")
    assert log.robots == ("r1", "r2", "r3") and not log.truncated
    assert log.end_time_s == pytest.approx(GUI_MAX_TIME)
    summary = log.live_summary
    assert summary is not None and not summary["interrupted"]
    assert [r["outcome"] for r in summary["robots"]] == ["timeout"] * 3
    assert all(r["collisions"] == 0 and r["length_m"] > 0 for r in summary["robots"])
    pixels, see = shot.shape[0] * shot.shape[1], f"see {tmp_path / 'gui.png'}"
    floor = _matches(shot, FLOOR_RGBA, LIT, LIT_RESIDUAL)
    static = _matches(shot, STATIC_RGBA, LIT, LIT_RESIDUAL)
    assert floor.sum() / pixels >= MIN_FLOOR, see
    assert static.sum() / pixels >= MIN_STATIC, see
    robots = _matches(shot, _body_rgb("diffbot"), LIT, LIT_RESIDUAL)
    assert robots.sum() >= MIN_ROBOT_PIXELS, see
    for rgb in PALETTE[:3]:
        assert _matches(shot, rgb, UNLIT, UNLIT_RESIDUAL).sum() >= MIN_PATH_PIXELS, (rgb, see)
    pane = (shot.min(axis=2) >= 230) & (np.ptp(shot, axis=2) <= 4)
    assert pane.sum() / pixels <= MAX_PANE, see
    scene = floor | static
    band = np.ones_like(scene)
    band[BORDER:-BORDER, BORDER:-BORDER] = False
    assert not scene[band].any(), f"the camera cuts off part of the floor; {see}"
    rows, cols = np.nonzero(scene)
    span = max(np.ptp(rows) / shot.shape[0], np.ptp(cols) / shot.shape[1])
    assert span >= MIN_SPAN, f"the floor fills only {span:.0%} of the window; {see}"


class _Recorder:
    """An overlay that records what it is asked to draw."""

    def __init__(self) -> None:
        """No calls yet."""
        self.calls: list[tuple] = []

    def label(self, robot: str, text: str | None, rgb: tuple) -> None:
        """Record a label."""
        self.calls.append(("label", robot, text))

    def path(self, robot: str, path: np.ndarray | None, rgb: tuple) -> None:
        """Record a path."""
        self.calls.append(("path", robot, path))

    def goal(self, robot: str, goal: tuple[float, float] | None, rgb: tuple) -> None:
        """Record a goal."""
        self.calls.append(("goal", robot, goal))

    def status(self, text: str) -> None:
        """Record the status line."""
        self.calls.append(("status", text))


def test_view_draws_each_robots_plan_and_redraws_only_changes() -> None:
    """Labels, paths and goals are drawn once, redrawn when they change, and taken away
    when a robot ends; nothing is drawn between updates."""
    env = FleetEnv("warehouse_small", "planar")
    stack = PlannerStack(env, StackOptions(), robot_generators(7, 3))
    obs, infos = env.reset(seed=7)
    assert EpisodeView.of(env, stack) is None  # no window on the plane
    rec = _Recorder()
    view = EpisodeView(env, stack, rec)
    decision = stack.act(obs, infos)
    view.update()
    first = {(c[0], c[1]): c[2] for c in rec.calls if c[0] != "status"}
    for s in env.states:
        assert first[("label", s.id)] == s.id
        assert first[("path", s.id)] is stack.pilots[s.id].path
        assert first[("goal", s.id)] == s.goal
    assert rec.calls[-1][0] == "status" and "robots done 0/3" in rec.calls[-1][1]
    rec.calls.clear()
    obs, _, _, _, infos = env.step(decision.actions)
    view.update()
    assert rec.calls == []  # between updates
    env.retire("r2")
    while env.tick % round(1.0 / (VIEW_RATE * env.dt)):
        obs, _, _, _, infos = env.step(stack.act(obs, infos).actions)
    view.update()
    assert ("label", "r2", "r2 stuck") in rec.calls
    assert ("path", "r2", None) in rec.calls and ("goal", "r2", None) in rec.calls
    assert not [c for c in rec.calls if c[0] != "status" and c[1] != "r2"]
    env.close()


class _FakeBullet:
    """The debug-drawing calls of pybullet, keeping items as PyBullet does: a new id for a
    new item, the same id for a replaced one."""

    def __init__(self) -> None:
        """No items yet."""
        self.items: dict[int, str] = {}
        self._next = 0

    def _add(self, what: str, replaceItemUniqueId: int = -1, **_: object) -> int:
        """One item, new or in place of ``replaceItemUniqueId``."""
        item = replaceItemUniqueId
        if item < 0:
            item, self._next = self._next, self._next + 1
        self.items[item] = what
        return item

    def addUserDebugPoints(self, points: list, colours: list, **kw: object) -> int:  # noqa: N802
        """Dots."""
        return self._add(f"{len(points)} dots", **kw)

    def addUserDebugText(self, text: str, at: object, rgb: object, **kw: object) -> int:  # noqa: N802
        """Text."""
        return self._add(text, **kw)

    def removeUserDebugItem(self, item: int, **_: object) -> None:  # noqa: N802
        """Take an item away."""
        del self.items[item]

    def getDebugVisualizerCamera(self, **_: object) -> tuple:  # noqa: N802
        """A camera 12 m away."""
        return (1024, 768, (), (), (), (), (), (), 0.0, -89.9, 12.0, (0.0, 0.0, 0.0))


def test_overlay_replaces_its_items_in_place(monkeypatch: pytest.MonkeyPatch) -> None:
    """Drawing a robot's path, goal or label again replaces the item; None removes it."""
    fake = _FakeBullet()
    monkeypatch.setattr(overlay, "pb", fake)
    with Sim(load("warehouse_small")) as sim:
        sim.add_robot("r1", get_spec("diffbot"), Pose2D(2.0, 6.0, 0.0))
        ov = Overlay(sim)
        for path in ([[2, 6], [5, 6]], [[2, 6], [5, 6], [5, 9]]):
            ov.path("r1", np.array(path, dtype=float), (1, 0, 0))
            ov.goal("r1", tuple(path[-1]), (1, 0, 0))
            ov.label("r1", "r1", (1, 0, 0))
            ov.status(f"t = {len(path)}")
        assert len(fake.items) == 4 and set(ov.items.values()) == set(fake.items)
        assert fake.items[ov.items[("status", "")]] == "t = 3"
        ov.path("r1", None, (1, 0, 0))
        ov.goal("r1", None, (1, 0, 0))
        ov.label("r2", "r2", (1, 0, 0))  # no such body: nothing to label
        assert sorted(fake.items.values()) == ["r1", "t = 3"]


def test_path_dots_trace_the_path_closely() -> None:
    """A path's dots start and end at its ends and are never further apart than the spacing."""
    path = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.01]])
    dots = path_dots(path)
    assert np.allclose(dots[0, :2], path[0]) and np.allclose(dots[-1, :2], path[-1])
    assert np.linalg.norm(np.diff(dots[:, :2], axis=0), axis=1).max() <= PATH_SPACING + 1e-12
    assert np.all(dots[:, 2] == overlay.DRAW_HEIGHT)
