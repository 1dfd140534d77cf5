"""The scenario model: plain, frozen data that a scenario file describes.

The loader (:mod:`worlds.scenario_file`) builds these from YAML and validates them; the
world (:mod:`worlds.world`) turns them into meshes, a collision scene and grids. Lengths are
metres, angles radians (the YAML takes degrees for yaw), times seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: position in metres and heading in radians (0 along +x)."""

    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class BoxShape:
    """An axis-aligned box before rotation: ``size`` is (x, y, z) in metres."""

    size: tuple[float, float, float]


@dataclass(frozen=True)
class CylinderShape:
    """An upright cylinder."""

    radius: float
    height: float


@dataclass(frozen=True)
class PolygonShape:
    """A simple polygon in the obstacle's frame (x, y), extruded upward by ``height``."""

    points: tuple[tuple[float, float], ...]
    height: float


@dataclass(frozen=True)
class MeshShape:
    """A mesh file (OBJ, STL, GLB, ...) scaled per axis; it rests on the floor at its pose."""

    path: Path
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


Shape = BoxShape | CylinderShape | PolygonShape | MeshShape


@dataclass(frozen=True)
class StaticObstacle:
    """A named obstacle that never moves; its shape is placed at ``pose`` on the floor."""

    name: str
    shape: Shape
    pose: Pose2D = Pose2D(0.0, 0.0, 0.0)
    kind: str = "obstacle"


StationKind = Literal["pick", "drop", "charge", "park"]
STATION_KINDS: tuple[str, ...] = ("pick", "drop", "charge", "park")


@dataclass(frozen=True)
class Station:
    """A named place robots visit: pick or drop a load, charge, or park."""

    name: str
    kind: StationKind
    position: tuple[float, float]


@dataclass(frozen=True)
class ShelfSize:
    """One shelf unit: length along its row, depth across it, height."""

    length: float = 4.0
    depth: float = 1.0
    height: float = 2.0


@dataclass(frozen=True)
class WallSpec:
    """Outer walls round the floor."""

    thickness: float = 0.2
    height: float = 2.5


@dataclass(frozen=True)
class WarehouseSpec:
    """A parametric warehouse: a grid of shelf blocks with aisles, walls and stations.

    ``blocks`` is (columns, rows) of blocks; each block holds ``rows_per_block`` shelf rows
    along x of ``shelves_per_row`` units, ``aisle`` apart; blocks are ``cross_aisle`` apart.
    The layout starts at ``origin`` (its lower-left corner). ``seed`` picks pick stations.
    """

    blocks: tuple[int, int] = (2, 2)
    rows_per_block: int = 2
    shelves_per_row: int = 3
    shelf: ShelfSize = ShelfSize()
    aisle: float = 2.0
    cross_aisle: float = 3.0
    origin: tuple[float, float] = (2.0, 2.0)
    walls: WallSpec | None = WallSpec()
    stations: dict[str, int] = field(
        default_factory=lambda: {"pick": 4, "drop": 2, "charge": 1, "park": 1}
    )
    seed: int | None = None


@dataclass(frozen=True)
class RobotConfig:
    """One robot: its spec name, start pose, and a goal or a queue of stations to visit.

    ``tasks`` holds station names or points, visited in order; a plain ``goal`` is a queue of
    one. ``planner`` overrides the scenario's planner choice for this robot.
    """

    id: str
    spec: str
    start: Pose2D
    tasks: tuple[str | tuple[float, float], ...]
    planner: PlannerChoice | None = None


@dataclass(frozen=True)
class MovingObstacle:
    """A person, forklift or box that follows waypoints at a constant speed."""

    name: str
    shape: BoxShape | CylinderShape
    waypoints: tuple[tuple[float, float], ...]
    speed: float
    mode: Literal["loop", "once"] = "loop"
    kind: str = "person"


#: What a robot does when it has nothing to do: ``stay`` where it is (an obstacle for the
#: others), ``leave`` the floor (as robots of a busy fleet head off to park and charge), or
#: drive to a free ``park`` station (none free: out of the way of stations and lanes).
OnDone = Literal["stay", "leave", "park"]
ON_DONE: tuple[str, ...] = ("stay", "leave", "park")

#: How much an episode's log holds: ``full`` every topic; ``fleet`` all but the per-robot
#: view topics (scans, paths), for sweeps; ``summary`` only the metadata, the scenario, the
#: events and the closing summary (see docs/episodes.md).
LogDetail = Literal["full", "fleet", "summary"]
LOG_DETAILS: tuple[str, ...] = ("full", "fleet", "summary")

#: How robots of a fleet are coordinated (see planners.coordination): they meet as
#: obstacles (``none``), the pairwise ``right-of-way`` rule, or ``pibt`` on the roadmap.
COORDINATORS: tuple[str, ...] = ("none", "right-of-way", "pibt")
DEFAULT_COORDINATION = "right-of-way"
#: How orders go to robots: to the idle robot nearest the pick station by grid distance.
ASSIGNERS: tuple[str, ...] = ("nearest-idle",)

FleetStart = Literal["park", "spread"]


@dataclass(frozen=True)
class FleetSpec:
    """Robots the loader generates beside (or instead of) a ``robots:`` list: ``count``
    robots of one spec, started one per park station (``park``) or on free places spread
    over the floor with the scenario's seed (``spread``). They have no tasks of their own:
    orders give them work."""

    count: int
    spec: str = "diffbot"
    start: FleetStart = "spread"


@dataclass(frozen=True)
class OrderSpec:
    """A stream of pick -> drop orders for the whole episode: Poisson arrivals at
    ``rate_per_hour`` (seeded), or ``count`` orders released at t = 0. ``pick`` and ``drop``
    name the stations orders draw from; None is every station of that kind."""

    rate_per_hour: float | None = None
    count: int | None = None
    pick: tuple[str, ...] | None = None
    drop: tuple[str, ...] | None = None


@dataclass(frozen=True)
class EpisodeSettings:
    """Simulation timing (physics step, control rate, sim-time limit), and what a robot
    does when it has nothing to do (see :data:`OnDone`)."""

    physics_dt: float = 1.0 / 240.0
    control_rate: float = 20.0
    max_time: float = 120.0
    on_done: OnDone = "stay"
    #: The safety layer between every local planner and the wheels (off: a planner's raw
    #: behaviour, for studies).
    safety: bool = True
    #: What the episode's log holds (see :data:`LogDetail`).
    log: LogDetail = "full"


@dataclass(frozen=True)
class PlannerChoice:
    """Which global and local planner a robot runs, with parameter overrides. The defaults
    here are Aisle's defaults everywhere: the paper's improved A* and its full local stack."""

    global_planner: str = "astar-improved"
    local_planner: str = "apf-improved-sa-vtp"
    global_params: dict[str, object] = field(default_factory=dict)
    local_params: dict[str, object] = field(default_factory=dict)


@dataclass(frozen=True)
class Floor:
    """The floor rectangle from (0, 0) to ``size`` and the occupancy-grid resolution."""

    size: tuple[float, float]
    resolution: float = 0.1


@dataclass(frozen=True)
class RobotFootprint:
    """What the world needs to know of a robot spec: its disc radius and height."""

    radius: float
    height: float


@dataclass(frozen=True)
class Scenario:
    """A whole scenario: the floor, static obstacles (written and generated), stations,
    robots, moving obstacles, episode timing and the default planner choice."""

    name: str
    seed: int
    floor: Floor
    obstacles: tuple[StaticObstacle, ...]
    stations: tuple[Station, ...]
    robots: tuple[RobotConfig, ...]
    moving: tuple[MovingObstacle, ...] = ()
    episode: EpisodeSettings = EpisodeSettings()
    planner: PlannerChoice = PlannerChoice()
    source: Path | None = None
    #: Generated robots (already expanded into ``robots`` once the world is built).
    fleet: FleetSpec | None = None
    #: The order stream; None: robots work through their own task queues and end.
    orders: OrderSpec | None = None
    assign: str = "nearest-idle"
    coordination: str = DEFAULT_COORDINATION

    @property
    def lifelong(self) -> bool:
        """True when orders give robots their work for the whole episode."""
        return self.orders is not None

    def station(self, name: str) -> Station:
        """The station called ``name`` (KeyError when there is none)."""
        for s in self.stations:
            if s.name == name:
                return s
        raise KeyError(name)

    def task_points(self, robot: RobotConfig) -> list[tuple[float, float]]:
        """A robot's task queue as points in metres, stations resolved."""
        return [self.station(t).position if isinstance(t, str) else t for t in robot.tasks]

    def planner_for(self, robot: RobotConfig) -> PlannerChoice:
        """The robot's own planner choice, or the scenario's."""
        return robot.planner or self.planner


def yaw_from_degrees(deg: float) -> float:
    """Scenario files give yaw in degrees; the model keeps radians in (-pi, pi]."""
    rad = math.radians(deg)
    return math.atan2(math.sin(rad), math.cos(rad))
