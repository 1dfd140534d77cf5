"""The PyBullet simulation of a world: the one owner of a physics client in Aisle.

A :class:`Sim` holds one PyBullet client (DIRECT, or GUI to watch) with a ground plane, the
world's static obstacles as one concave triangle-mesh body, robots loaded from their URDFs and
moving obstacles as kinematic (massless, teleported) boxes and cylinders. Every call passes
the client id, so several simulations can live in one process.

Two drive modes: ``"kinematic"`` (no gravity, no robot-floor contact; the caller integrates
the unicycle and sets each robot's pose and velocity) and ``"wheels"`` (gravity on; velocity
motors on the two wheel joints drive the robot and PyBullet says where it went). The lidar is
one batched ray cast for many robots; contacts are reported for cross-checking only, as FCL
stays the authority on collisions. Bodies that overlap push apart when physics steps, in
either mode; in the kinematic mode the caller's next pose wins.

The package is the only place in Aisle that imports pybullet:

- :mod:`runner.sim.bullet`: the quiet pybullet import, collision groups, colours, quaternions;
- :mod:`runner.sim.scenery`: the floor plane, the fence along its edge, the static mesh body;
- :mod:`runner.sim.bodies`: robots loaded from their URDFs and moving obstacle bodies;
- :mod:`runner.sim.rays`: the batched lidar rays and their answers as scans (numpy only);
- :mod:`runner.sim.overlay`: a GUI window's clean framed view and its debug drawings (labels,
  paths, goal markers, a status line);
- :mod:`runner.sim.errors`: :class:`SimError`;
- :mod:`runner.sim.simulation`: the :class:`Sim` class.
"""

from runner.sim.bodies import DriveMode
from runner.sim.bullet import RAY_BATCH
from runner.sim.errors import SimError
from runner.sim.overlay import Overlay
from runner.sim.rays import RAY_START_GAP
from runner.sim.scenery import FENCE, FENCE_HEIGHT, FENCE_THICKNESS, FLOOR, STATIC
from runner.sim.simulation import CONTACT_DEPTH, GRAVITY, Sim

__all__ = [
    "CONTACT_DEPTH",
    "FENCE",
    "FENCE_HEIGHT",
    "FENCE_THICKNESS",
    "FLOOR",
    "GRAVITY",
    "RAY_BATCH",
    "RAY_START_GAP",
    "STATIC",
    "DriveMode",
    "Overlay",
    "Sim",
    "SimError",
]
