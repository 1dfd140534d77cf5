"""Every bound on a number that comes from outside: scenario files, map files, command lines.

The geometry libraries below the loader (trimesh, FCL, PyBullet) overflow, hang or crash on
values such as 1e308, so every number is checked against one of these before any geometry is
built. docs/scenarios.md gives the same ranges next to each key.
"""

from __future__ import annotations

import math

# ---------------------------------------------------------------------------- the floor
#: The longest floor side (m). The largest buildings are about 1 km across; at 5 km PyBullet's
#: float32 positions still resolve half a millimetre.
MAX_FLOOR_M = 5_000.0
#: The shortest floor side (m): the smallest robot spec is 0.3 m across, so a shorter floor
#: holds nothing and is a typo.
MIN_FLOOR_M = 0.5
#: The finest grid cell (m): finer than the robots' lidar and control by far, and it keeps
#: inflation kernels small.
MIN_RESOLUTION_M = 0.005
#: The coarsest floor grid cell (m): coarser cells no longer resolve an aisle.
MAX_FLOOR_RESOLUTION_M = 10.0
#: The coarsest cell of a map file (m), as a MovingAI map may stand for a city block grid.
MAX_MAP_RESOLUTION_M = 100.0
#: Most cells in one occupancy grid (floor or map file): 40 MB a grid, and the checks hold a
#: few grids at once.
MAX_GRID_CELLS = 40_000_000

# ------------------------------------------------------------------------- what stands on it
#: Thinnest obstacle dimension (m): below the finest grid cell and PyBullet's collision
#: margin, a thinner shape degenerates in the collision libraries.
MIN_SIZE_M = 0.001
#: Tallest obstacle, wall or shelf (m): high-bay warehouses stand about 45 m.
MAX_HEIGHT_M = 100.0
#: Furthest any position may lie from the origin (m), twice the longest floor: further is off
#: every floor, and nearer the geometry check says which floor edge a place is beyond.
MAX_COORD_M = 2 * MAX_FLOOR_M
#: Largest yaw (degrees, either way): one full turn; more is a typo, not a heading.
MAX_YAW_DEG = 360.0
#: Smallest per-axis scale of a mesh file: a model in millimetres, read as metres.
MIN_MESH_SCALE = 1e-3
#: Largest per-axis scale of a mesh file: a model in kilometres, read as metres.
MAX_MESH_SCALE = 1e3
#: Most static obstacles (written, generated and from a grid map): collision scenes slow down
#: past this.
MAX_OBSTACLES = 20_000

# ------------------------------------------------------------------ the warehouse generator
#: Most shelf blocks along each axis: a hundred blocks side by side is past any building.
MAX_BLOCKS = 100
#: Most shelf rows in one block: a block of a hundred rows is a whole warehouse in itself.
MAX_ROWS_PER_BLOCK = 100
#: Most shelf units in one row: 200 units of 2 m make a 400 m row, longer than any aisle.
MAX_SHELVES_PER_ROW = 200
#: Longest generator length (m): shelf length and depth, aisle and cross-aisle widths, wall
#: thickness. Nothing in a warehouse is 100 m deep; the layout must fit the floor anyway.
MAX_WAREHOUSE_LENGTH_M = 100.0
#: Most generated stations of one kind: each keeps 1.2 m from the next, so a thousand line
#: every aisle of the largest layouts.
MAX_STATIONS_PER_KIND = 1_000

# ------------------------------------------------------------------------ what moves on it
#: Most robots in one scenario: the fleet's scans and plans must fit in memory.
MAX_ROBOTS = 2_000
#: Slowest moving obstacle (m/s): slower is standing still, and a loop's period
#: (length / speed) must stay finite.
MIN_MOVER_SPEED = 0.01
#: Fastest moving obstacle (m/s): forklifts drive under 6 m/s and people run under 10 m/s.
MAX_MOVER_SPEED = 20.0

# ---------------------------------------------------------------------------- the orders
#: Slowest order stream (orders per hour): one in a hundred hours; slower is no stream at
#: all in an episode of at most a day, and the mean gap 3600 / rate stays finite.
MIN_ORDER_RATE_PER_H = 0.01
#: Fastest order stream (orders per hour): about 28 a second, past what a fleet of
#: :data:`MAX_ROBOTS` serves; more is a typo.
MAX_ORDER_RATE_PER_H = 100_000.0
#: Most orders released at once (``orders.count``): each is a few numbers, and a fleet of
#: :data:`MAX_ROBOTS` takes hours to serve this many.
MAX_ORDERS = 100_000
#: Widest robot disc (m): the largest spec is 0.55 m; 50 m is bigger than any vehicle.
MAX_ROBOT_RADIUS_M = 50.0
#: Fastest robot spec (m/s): warehouse robots drive under 3 m/s; more is a typo in a spec.
MAX_ROBOT_SPEED = 10.0
#: Largest acceleration of a robot spec (m/s2): robots brake at under 3 m/s2.
MAX_ROBOT_ACCEL = 20.0
#: Fastest turn of a robot spec (rad/s): about three turns a second.
MAX_YAW_RATE = 20.0
#: Largest turn acceleration of a robot spec (rad/s2): full turn rate in a fifth of a second.
MAX_YAW_ACCEL = 100.0
#: Most lidar beams of a robot spec: one per 0.01 degree (the finest planar lidars resolve
#: 0.1 degree).
MAX_LIDAR_BEAMS = 36_000
#: Longest lidar range (m): planar safety lidars reach under 100 m.
MAX_LIDAR_RANGE_M = 100.0
#: Fastest lidar scan rate (Hz): planar lidars spin at 10 to 50 Hz.
MAX_LIDAR_RATE_HZ = 100.0

# ------------------------------------------------------------------------------ the episode
#: Shortest physics step (s): under 10 us an episode of minutes takes days to run.
MIN_PHYSICS_DT_S = 1e-5
#: Longest physics step (s): over 0.1 s a robot at speed tunnels through a thin wall.
MAX_PHYSICS_DT_S = 0.1
#: Slowest control rate (Hz): under 1 Hz a robot drives a metre and more without looking.
MIN_CONTROL_RATE_HZ = 1.0
#: Fastest control rate (Hz): over 1 kHz is faster than any lidar or planner answers.
MAX_CONTROL_RATE_HZ = 1_000.0
#: Shortest episode (s of sim time): shorter ends before the first control tick at 100 Hz.
MIN_EPISODE_S = 0.01
#: Longest episode (s of sim time): a day of warehouse work.
MAX_EPISODE_S = 86_400.0
#: Largest seed: numpy takes any whole number >= 0, but `--json` output carries the seed and
#: JSON readers keep integers to 64 bits.
MAX_SEED = 2**63 - 1
#: Largest magnitude of a numeric planner parameter: weights, gains, distances and counts all
#: stay far below; beyond, the planners' arithmetic overflows.
MAX_PLANNER_PARAM = 1e6

# ------------------------------------------------------------------------- the command line
#: Most seeded runs of `aisle local --runs`: each drives every planner once.
MAX_LOCAL_RUNS = 10_000


def floor_span(size: tuple[float, float] | None) -> float:
    """The floor's diagonal (m): no obstacle wider than it fits the floor at any yaw."""
    if size is None:
        return math.hypot(MAX_FLOOR_M, MAX_FLOOR_M)
    return math.hypot(size[0], size[1])
