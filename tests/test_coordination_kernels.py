"""The compiled mover marks match a plain reading of the rule: a place is in a person's or
forklift's way when a robot on it would come within the gap of the mover anywhere along its
next metres."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.coordination.kernels import mover_bubbles
from worlds.grid import OccupancyGrid
from worlds.roadmap import build_roadmap

RADIUS = 0.3


@pytest.fixture(scope="module")
def floor():
    """A 10 m x 8 m floor with a shelf in the middle: places with holes in the lattice."""
    occupied = np.zeros((80, 100), dtype=bool)
    occupied[30:50, 40:60] = True
    grid = OccupancyGrid(occupied, 0.1, (0.0, 0.0), name="shelf")
    return build_roadmap(grid, (10.0, 8.0), [], RADIUS)


def _plain(
    rm, movers, near: float, block: float, ahead: float, samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """Every place against every sample point of every mover; also where a place lies
    within a rounding error of a mover's threshold, where either reading is right."""
    out = np.zeros(rm.size, dtype=np.int64)
    edge = np.zeros(rm.size, dtype=bool)
    s = np.linspace(0.0, ahead, samples)
    for x, y, yaw, r in movers:
        px, py = x + s * np.cos(yaw), y + s * np.sin(yaw)
        d = np.hypot(rm.centres[:, None, 0] - px, rm.centres[:, None, 1] - py).min(axis=1)
        out[d < RADIUS + r + near] = np.maximum(out[d < RADIUS + r + near], 1)
        out[d < RADIUS + r + block] = 2
        for gap in (near, block):
            edge |= np.abs(d - (RADIUS + r + gap)) < 1e-9
    return out, edge


mover = st.tuples(
    st.floats(-1.0, 11.0), st.floats(-1.0, 9.0), st.floats(-np.pi, np.pi), st.floats(0.2, 1.2)
)


@given(
    movers=st.lists(mover, min_size=1, max_size=4),
    near=st.floats(0.0, 1.0),
    ahead=st.floats(0.0, 3.0),
    samples=st.integers(1, 6),
)
@settings(max_examples=80, deadline=None)
def test_mover_marks_match_every_place_checked_against_every_point(
    floor, movers, near: float, ahead: float, samples: int
) -> None:
    rm = floor
    m = np.array(movers, dtype=float)
    got = mover_bubbles(
        m, rm.xs, rm.ys, rm.ids, rm.centres, RADIUS, near, 0.1, ahead, samples, rm.size
    )
    want, edge = _plain(rm, movers, near, 0.1, ahead, samples)
    assert (got == want)[~edge].all()
    assert (got >= 0).all() and (got <= 2).all()


def test_a_person_marks_the_places_ahead_of_it(floor) -> None:
    rm = floor
    person = np.array([[1.0, 1.0, 0.0, 0.3]])
    got = mover_bubbles(person, rm.xs, rm.ys, rm.ids, rm.centres, RADIUS, 0.5, 0.1, 1.5, 4, rm.size)
    ahead = rm.place_at((int(np.searchsorted(rm.xs, 2.4)), int(np.searchsorted(rm.ys, 1.0) - 1)))
    far = rm.nearest(np.array([8.0, 7.0]))
    assert got[ahead] >= 1 and got[far] == 0
    assert got[rm.nearest(np.array([1.0, 1.0]))] == 2
