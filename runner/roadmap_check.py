"""What `aisle validate` says of a fleet's roadmap when the scenario coordinates with PIBT:
dead ends (where PIBT's reachability condition fails and robots enter one at a time) and
stations a robot reaches only by leaving the roadmap."""

from __future__ import annotations

import numpy as np

from robots.spec import get_spec
from runner.policy.stack import fleet_roadmap
from worlds.roadmap import ON_PLACE, dead_ends
from worlds.world import World

#: The note for a floor where PIBT cannot run at all (`aisle run` refuses it).
EMPTY = (
    "coordination: pibt cannot run here: no place on the floor fits a robot with 0.15 m to "
    "spare on each side; use right-of-way or none"
)


def roadmap_notes(world: World) -> list[str]:
    """One line per thing a PIBT user should know of this world's roadmap (none for other
    coordinators or a single robot)."""
    sc = world.scenario
    if sc.coordination != "pibt" or len(sc.robots) < 2:
        return []
    roadmap = fleet_roadmap(world, np.array([get_spec(r.spec).radius for r in sc.robots]))
    if roadmap.size == 0:
        return [EMPTY]
    notes = []
    zone = dead_ends(roadmap.neighbours)
    stuck_in = sorted(n for n, p in roadmap.station_places.items() if zone[p] >= 0)
    if (zone >= 0).any():
        notes.append(
            f"the roadmap has {int(zone.max()) + 1} dead end(s) ({int((zone >= 0).sum())} "
            f"places) where PIBT cannot promise every robot gets through; robots enter each "
            f"one at a time" + (f" (stations there: {', '.join(stuck_in)})" if stuck_in else "")
        )
    if roadmap.off_roadmap:
        notes.append(
            f"{len(roadmap.off_roadmap)} station(s) lie further than {ON_PLACE:g} m from every "
            f"place ({', '.join(roadmap.off_roadmap[:6])}"
            + (", ..." if len(roadmap.off_roadmap) > 6 else "")
            + "): robots drive the last bit off the roadmap"
        )
    return notes
