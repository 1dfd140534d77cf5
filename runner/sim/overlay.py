"""What a GUI simulation's window shows beyond its bodies: a clean view and debug drawings.

:func:`prepare_window` hides PyBullet's side panels and empty camera previews, and
:func:`show_floor` frames the whole floor from above. An :class:`Overlay` draws per-robot
labels that follow the robot's body, global paths and goal markers, and one status line;
each drawing keeps its debug item id, so drawing it again replaces it in place and nothing
piles up in the window."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from runner.sim.bullet import pb
from runner.sim.scenery import FENCE_HEIGHT, FENCE_THICKNESS
from worlds.world import World

if TYPE_CHECKING:
    from runner.sim.simulation import Sim

#: An RGB colour, each channel in [0, 1].
RGB = tuple[float, float, float]

#: The window's panels and previews that are switched off: the side panels and the three
#: synthetic camera previews (empty, as nothing renders into them), and shadows, which
#: darken half of a floor seen from above.
_HIDDEN = ("COV_ENABLE_GUI", "COV_ENABLE_RGB_BUFFER_PREVIEW", "COV_ENABLE_DEPTH_BUFFER_PREVIEW",
           "COV_ENABLE_SEGMENTATION_MARK_PREVIEW", "COV_ENABLE_SHADOWS")  # fmt: skip
#: The camera looks straight down (degrees; exactly -90 leaves its heading undefined).
CAMERA_PITCH = -89.9
#: The framed area is this much larger than the floor and what stands on it.
FRAME_MARGIN = 1.08
#: Room (m) above the floor's far edge for the status line.
STATUS_ROOM = 1.2
#: Height (m) of drawn paths and goal markers above the floor, clear of its surface.
DRAW_HEIGHT = 0.03
#: Spacing (m) of the dots a path is drawn with: close enough to read as a line.
PATH_SPACING = 0.04
#: On-screen size (pixels) of a path's dots and of a goal marker's.
PATH_DOT = 3.0
GOAL_DOT = 5.0
#: A goal marker: a ring of this radius (m) and this many dots, with a dot at its centre.
GOAL_RADIUS = 0.35
GOAL_DOTS = 40
#: A label floats this high (m) above its robot's frame.
LABEL_HEIGHT = 0.6
#: Text sizes (PyBullet's, the same on screen at any camera distance): robot labels, large
#: enough to read over the robot's body, and the status line.
LABEL_SIZE = 2.4
STATUS_SIZE = 1.5
#: Colour of the status line.
STATUS_RGB: RGB = (0.05, 0.05, 0.05)


@dataclass(frozen=True)
class Frame:
    """What the camera frames: a floor-aligned box from ``low`` to ``high`` (x, y) whose
    tallest part stands ``top`` m above the floor."""

    low: tuple[float, float]
    high: tuple[float, float]
    top: float

    @classmethod
    def of(cls, world: World) -> Frame:
        """The floor, its fence, the static mesh and room for the status line above them."""
        w, h = world.scenario.floor.size
        t = FENCE_THICKNESS
        low, high, top = [-t, -t], [w + t, h + t], FENCE_HEIGHT
        if world.static_mesh is not None:
            (x0, y0, _), (x1, y1, z1) = np.asarray(world.static_mesh.bounds, dtype=float)
            low, high = [min(low[0], x0), min(low[1], y0)], [max(high[0], x1), max(high[1], y1)]
            top = max(top, z1)
        return cls((low[0], low[1]), (high[0], high[1] + STATUS_ROOM), float(top))

    @property
    def centre(self) -> tuple[float, float, float]:
        """The middle of the framed area, on the floor."""
        return (0.5 * (self.low[0] + self.high[0]), 0.5 * (self.low[1] + self.high[1]), 0.0)


def camera_distance(frame: Frame, projection: Sequence[float]) -> float:
    """How far above the floor a downward camera with this projection matrix (column-major)
    must be to see all of ``frame``, its tallest part included."""
    half_x = 0.5 * (frame.high[0] - frame.low[0]) * FRAME_MARGIN
    half_y = 0.5 * (frame.high[1] - frame.low[1]) * FRAME_MARGIN
    # projection[0] and projection[5] are 1 / tan of the half field of view across and up.
    return frame.top + max(half_x * projection[0], half_y * projection[5])


def prepare_window(client: int) -> None:
    """Hide the panels and previews, and pause drawing: bodies load several times faster
    while the window does not redraw after each."""
    for name in _HIDDEN:
        pb.configureDebugVisualizer(getattr(pb, name), 0, physicsClientId=client)
    pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 0, physicsClientId=client)


def show_floor(client: int, world: World) -> None:
    """Look straight down on the whole floor and draw again, once the bodies the window
    starts with are loaded (and the window has its size, which the framing depends on)."""
    frame = Frame.of(world)
    projection = pb.getDebugVisualizerCamera(physicsClientId=client)[3]
    distance = camera_distance(frame, projection)
    pb.resetDebugVisualizerCamera(distance, 0.0, CAMERA_PITCH, frame.centre, physicsClientId=client)
    pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 1, physicsClientId=client)


def path_dots(path: np.ndarray, spacing: float = PATH_SPACING) -> np.ndarray:
    """Points (n, 3) along a polyline (m, 2) at most ``spacing`` apart, at draw height."""
    xy = np.asarray(path, dtype=float).reshape(-1, 2)
    pieces = [xy[:1]]
    for a, b in itertools.pairwise(xy):
        n = max(1, math.ceil(float(np.hypot(*(b - a))) / spacing))
        pieces.append(a + np.outer(np.arange(1, n + 1) / n, b - a))
    dots = np.vstack(pieces)
    return np.column_stack([dots, np.full(len(dots), DRAW_HEIGHT)])


def goal_dots(x: float, y: float) -> np.ndarray:
    """A ring of dots round (x, y) and one at its centre (n, 3), at draw height."""
    a = np.linspace(0.0, 2.0 * math.pi, GOAL_DOTS, endpoint=False)
    ring = np.column_stack([x + GOAL_RADIUS * np.cos(a), y + GOAL_RADIUS * np.sin(a)])
    xy = np.vstack([ring, [[x, y]]])
    return np.column_stack([xy, np.full(len(xy), DRAW_HEIGHT)])


class Overlay:
    """Debug drawings in a GUI simulation's window, each kept under a key (a robot id, or
    the status line) so the next drawing of it replaces it."""

    def __init__(self, sim: Sim) -> None:
        """Draw into ``sim``'s window."""
        self._sim = sim
        self._client = sim.client_id
        frame = Frame.of(sim.world)
        self._status_at = (frame.low[0], frame.high[1] - 0.5 * STATUS_ROOM, frame.top)
        self._items: dict[tuple[str, str], int] = {}

    @property
    def items(self) -> dict[tuple[str, str], int]:
        """The debug item id of each drawing, by (kind, key): what is in the window now."""
        return dict(self._items)

    def _dots(self, kind: str, key: str, dots: np.ndarray, rgb: RGB, size: float) -> None:
        """Draw ``dots`` under (kind, key) in place of what was drawn there."""
        old = self._items.get((kind, key), -1)
        self._items[(kind, key)] = pb.addUserDebugPoints(
            dots.tolist(), [list(rgb)] * len(dots), pointSize=size, replaceItemUniqueId=old,
            physicsClientId=self._client,
        )  # fmt: skip

    def path(self, robot: str, path: np.ndarray | None, rgb: RGB) -> None:
        """Draw a robot's global path (m, 2) as a dotted line; None or empty removes it."""
        if path is None or len(path) == 0:
            self.remove("path", robot)
        else:
            self._dots("path", robot, path_dots(path), rgb, PATH_DOT)

    def goal(self, robot: str, goal: tuple[float, float] | None, rgb: RGB) -> None:
        """Mark a robot's goal with a ring; None removes the marker."""
        if goal is None:
            self.remove("goal", robot)
        else:
            self._dots("goal", robot, goal_dots(*goal), rgb, GOAL_DOT)

    def label(self, robot: str, text: str | None, rgb: RGB) -> None:
        """Float ``text`` above a robot's body, following it; None, or a robot no longer on
        the floor, removes the label."""
        body = self._sim.body_ids.get(robot)
        if text is None or body is None:
            self.remove("label", robot)
            return
        old = self._items.get(("label", robot), -1)
        self._items[("label", robot)] = pb.addUserDebugText(
            text, (0.0, 0.0, LABEL_HEIGHT), list(rgb), textSize=LABEL_SIZE,
            parentObjectUniqueId=body, replaceItemUniqueId=old, physicsClientId=self._client,
        )  # fmt: skip

    def status(self, text: str) -> None:
        """Write the one status line above the floor's far edge, over the last one."""
        old = self._items.get(("status", ""), -1)
        self._items[("status", "")] = pb.addUserDebugText(
            text, self._status_at, list(STATUS_RGB), textSize=STATUS_SIZE,
            replaceItemUniqueId=old, physicsClientId=self._client,
        )  # fmt: skip

    def remove(self, kind: str, key: str) -> None:
        """Take one drawing out of the window (nothing when there is none)."""
        item = self._items.pop((kind, key), None)
        if item is not None:
            pb.removeUserDebugItem(item, physicsClientId=self._client)
