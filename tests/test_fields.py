"""Potential fields: minus-gradient forces, ranges, continuity, superposition, nearest points."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, event, given
from hypothesis import strategies as st

from planners.fields import (
    FieldParams,
    attractive_force,
    attractive_potential,
    force,
    nearest_per_obstacle,
    potential,
    potential_and_force,
    repulsive_force,
    repulsive_potential,
)

coord = st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False)
xy = st.tuples(coord, coord).map(np.array)
obstacle_points = st.lists(st.tuples(coord, coord), min_size=1, max_size=6).map(
    lambda p: np.array(p, dtype=float)
)
near_coord = st.floats(-3.0, 3.0, allow_nan=False, allow_infinity=False)
#: Obstacle points as offsets from the robot, so that many fall within range.
offsets = st.lists(st.tuples(near_coord, near_coord), min_size=1, max_size=6).map(
    lambda p: np.array(p, dtype=float)
)
params_st = st.builds(
    FieldParams,
    k_att=st.floats(0.1, 3.0),
    k_rep=st.floats(0.1, 3.0),
    influence=st.floats(0.5, 3.0),
    sigma=st.floats(0.3, 2.0),
    repulsion=st.sampled_from(["classic", "improved"]),
    radius=st.floats(0.0, 0.4),
)


def _rho(x: np.ndarray, pts: np.ndarray, radius: float) -> np.ndarray:
    return np.hypot(x[0] - pts[:, 0], x[1] - pts[:, 1]) - radius


def _numeric_gradient(fn, x: np.ndarray, h: float = 1e-6) -> np.ndarray:
    g = np.empty(2)
    for i in range(2):
        e = np.zeros(2)
        e[i] = h
        g[i] = (fn(x + e) - fn(x - e)) / (2 * h)
    return g


@given(x=xy, target=xy, rel=offsets, params=params_st)
def test_force_is_minus_the_gradient_of_the_potential(x, target, rel, params):
    pts = x + rel
    rho = _rho(x, pts, params.radius)
    assume(np.all(rho > params.min_rho + 0.05))
    assume(np.all(np.abs(rho - params.influence) > 1e-3))
    event("within range" if np.any(rho <= params.influence) else "all out of range")
    grad = _numeric_gradient(lambda q: potential(q, target, pts, params), x)
    f = force(x, target, pts, params)
    scale = max(1.0, float(np.abs(f).max()))
    np.testing.assert_allclose(f, -grad, atol=1e-5 * scale)
    grad_rep = _numeric_gradient(lambda q: repulsive_potential(q, pts, params), x)
    np.testing.assert_allclose(repulsive_force(x, pts, params), -grad_rep, atol=1e-5 * scale)
    grad_att = _numeric_gradient(lambda q: attractive_potential(q, target, params), x)
    np.testing.assert_allclose(attractive_force(x, target, params), -grad_att, atol=1e-5 * scale)


@given(x=xy, target=xy, pts=obstacle_points, params=params_st)
def test_total_is_attraction_plus_repulsion(x, target, pts, params):
    f = force(x, target, pts, params)
    np.testing.assert_allclose(
        f, attractive_force(x, target, params) + repulsive_force(x, pts, params), atol=1e-12
    )
    u = potential(x, target, pts, params)
    assert u == pytest.approx(
        attractive_potential(x, target, params) + repulsive_potential(x, pts, params), abs=1e-12
    )
    u2, f2 = potential_and_force(x, target, pts, params)
    assert u2 == pytest.approx(u, abs=1e-12)
    np.testing.assert_allclose(f2, f, atol=1e-12)


@given(x=xy, pts=obstacle_points, params=params_st)
def test_repulsion_adds_over_obstacles(x, pts, params):
    total_f = sum(repulsive_force(x, pts[i : i + 1], params) for i in range(len(pts)))
    total_u = sum(repulsive_potential(x, pts[i : i + 1], params) for i in range(len(pts)))
    np.testing.assert_allclose(repulsive_force(x, pts, params), total_f, rtol=1e-12, atol=1e-12)
    assert repulsive_potential(x, pts, params) == pytest.approx(total_u, rel=1e-12, abs=1e-12)


@given(x=xy, rel=offsets, params=params_st)
def test_repulsion_pushes_away_from_each_obstacle(x, rel, params):
    pts = x + rel
    for p in pts:
        d = x - p
        rho = float(np.hypot(*d)) - params.radius
        assume(rho > 0)
        f = repulsive_force(x, p[None, :], params)
        if rho < params.influence:
            assert float(f @ d) > 0
            assert abs(f[0] * d[1] - f[1] * d[0]) <= 1e-9 * float(np.hypot(*f)) * np.hypot(*d)
        elif rho > params.influence:
            assert np.all(f == 0)


@given(x=xy, target=xy, pts=obstacle_points, params=params_st)
def test_nothing_repels_outside_the_range(x, target, pts, params):
    assume(np.all(_rho(x, pts, params.radius) > params.influence))
    assert np.all(repulsive_force(x, pts, params) == 0)
    np.testing.assert_array_equal(
        force(x, target, pts, params), attractive_force(x, target, params)
    )
    u_rep = repulsive_potential(x, pts, params)
    if params.repulsion == "classic":
        assert u_rep == 0
    else:
        expected = (
            len(pts) * 0.5 * params.k_rep * math.exp(-((params.influence / params.sigma) ** 2))
        )
        assert u_rep == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("radius", [0.0, 0.3])
@pytest.mark.parametrize("influence", [0.7, 1.5, 2.5])
def test_improved_potential_is_continuous_at_the_range(radius, influence):
    params = FieldParams(repulsion="improved", influence=influence, radius=radius, k_rep=2.0)
    x = np.zeros(2)
    edge = influence + radius
    inside = repulsive_potential(x, np.array([[edge - 1e-9, 0.0]]), params)
    outside = repulsive_potential(x, np.array([[edge + 1e-9, 0.0]]), params)
    assert inside == pytest.approx(outside, abs=1e-8)
    assert outside == pytest.approx(math.exp(-(influence**2)), rel=1e-12)


@pytest.mark.parametrize("influence", [0.7, 1.5, 2.5])
def test_classic_potential_vanishes_at_the_range(influence):
    params = FieldParams(repulsion="classic", influence=influence)
    x = np.zeros(2)
    at_edge = np.array([[influence, 0.0]])
    assert repulsive_potential(x, at_edge, params) == pytest.approx(0.0, abs=1e-24)
    assert np.all(np.abs(repulsive_force(x, at_edge, params)) < 1e-12)
    just_inside = repulsive_potential(x, np.array([[influence - 1e-6, 0.0]]), params)
    assert 0 < just_inside < 1e-10


def test_values_follow_the_formulas():
    x = np.array([0.0, 0.0])
    p = np.array([[1.0, 0.0]])
    rho = 1.0 - 0.2
    improved = FieldParams(k_rep=2.0, sigma=0.5, influence=1.5, radius=0.2)
    e = math.exp(-((rho / 0.5) ** 2))
    assert repulsive_potential(x, p, improved) == pytest.approx(0.5 * 2.0 * e, rel=1e-12)
    np.testing.assert_allclose(
        repulsive_force(x, p, improved), [-2.0 * rho / 0.25 * e, 0.0], rtol=1e-12
    )
    classic = FieldParams(repulsion="classic", k_rep=2.0, influence=1.5, radius=0.2)
    a = 1.0 / rho - 1.0 / 1.5
    assert repulsive_potential(x, p, classic) == pytest.approx(0.5 * 2.0 * a * a, rel=1e-12)
    np.testing.assert_allclose(repulsive_force(x, p, classic), [-2.0 * a / rho**2, 0.0], rtol=1e-12)
    att = FieldParams(k_att=3.0)
    assert attractive_potential(x, (1.0, 2.0), att) == pytest.approx(0.5 * 3.0 * 5.0)
    np.testing.assert_allclose(attractive_force(x, (1.0, 2.0), att), [3.0, 6.0])


def test_infinite_range_classic_is_eq_10_as_printed():
    params = FieldParams(repulsion="classic", influence=math.inf)
    u = repulsive_potential((0.0, 0.0), np.array([[30.0, 40.0]]), params)
    assert u == pytest.approx(0.5 / 50.0**2, rel=1e-12)


def test_contact_and_penetration_stay_finite_and_push_out():
    params = FieldParams(repulsion="classic", radius=0.3, min_rho=0.02)
    x = np.array([0.0, 0.0])
    inside = np.array([[0.1, 0.0]])  # 0.1 m from the centre: 0.2 m into the robot's disc
    f = repulsive_force(x, inside, params)
    a = 1.0 / 0.02 - 1.0 / params.influence
    np.testing.assert_allclose(f, [-a / 0.02**2, 0.0], rtol=1e-12)
    assert math.isfinite(repulsive_potential(x, inside, params))
    on_centre = np.array([[0.0, 0.0]])
    assert np.all(repulsive_force(x, on_centre, params) == 0)
    assert math.isfinite(repulsive_potential(x, on_centre, params))


def test_no_obstacles_is_pure_attraction():
    params = FieldParams()
    empty = np.empty((0, 2))
    np.testing.assert_array_equal(force((1.0, 2.0), (0.0, 0.0), empty, params), [-1.0, -2.0])
    assert potential((1.0, 2.0), (0.0, 0.0), empty, params) == pytest.approx(2.5)


def test_gradient_with_nearest_points_recomputed():
    # The field of the nearest point of each obstacle is the field of the obstacle itself.
    rng = np.random.default_rng(7)
    params = FieldParams(repulsion="classic", influence=2.0, radius=0.2)
    for _ in range(20):
        pts = rng.uniform(-3.0, 3.0, (24, 2))
        labels = rng.integers(0, 5, 24)
        x = rng.uniform(-1.0, 1.0, 2)
        target = rng.uniform(-5.0, 5.0, 2)
        near = nearest_per_obstacle(x, pts, labels)
        rho = _rho(x, near, params.radius)
        if np.any(rho < 0.1) or np.any(np.abs(rho - params.influence) < 1e-3):
            continue

        def u(q, pts=pts, labels=labels, target=target):
            return potential(q, target, nearest_per_obstacle(q, pts, labels), params)

        f = force(x, target, near, params)
        np.testing.assert_allclose(f, -_numeric_gradient(u, x), atol=1e-5 * max(1.0, abs(f).max()))


# --------------------------------------------------------------------------- nearest points
@given(
    x=xy,
    pts=st.lists(st.tuples(coord, coord), min_size=1, max_size=40).map(np.array),
    data=st.data(),
)
def test_nearest_per_obstacle_matches_brute_force(x, pts, data):
    labels = np.array(data.draw(st.lists(st.integers(-3, 6), min_size=len(pts), max_size=len(pts))))
    near = nearest_per_obstacle(x, pts, labels)
    unique = np.unique(labels)
    assert near.shape == (len(unique), 2)
    for row, label in zip(near, unique, strict=True):
        members = pts[labels == label]
        d = np.hypot(members[:, 0] - x[0], members[:, 1] - x[1])
        assert np.any(np.all(members == row, axis=1))
        assert math.hypot(row[0] - x[0], row[1] - x[1]) == pytest.approx(d.min(), abs=1e-12)


def test_nearest_per_obstacle_sorted_labels_and_ties():
    pts = np.array([[1.0, 0.0], [0.0, 1.0], [3.0, 0.0], [2.0, 0.0], [-1.0, 0.0]])
    labels = np.array([4, 4, 9, 9, 4])
    near = nearest_per_obstacle((0.0, 0.0), pts, labels)
    np.testing.assert_array_equal(near, [[1.0, 0.0], [2.0, 0.0]])  # a tie goes to the first
    assert nearest_per_obstacle((0.0, 0.0), np.empty((0, 2)), np.empty(0, int)).shape == (0, 2)


def test_nearest_per_obstacle_rejects_bad_shapes():
    with pytest.raises(ValueError, match="points"):
        nearest_per_obstacle((0.0, 0.0), np.zeros((3, 3)), np.zeros(3, int))
    with pytest.raises(ValueError, match="clusters"):
        nearest_per_obstacle((0.0, 0.0), np.zeros((3, 2)), np.zeros(2, int))
    with pytest.raises(ValueError, match="nearest"):
        force((0.0, 0.0), (1.0, 1.0), np.zeros(4), FieldParams())


# --------------------------------------------------------------------------- parameters
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"k_att": 0.0}, "k_att"),
        ({"k_att": -1.0}, "k_att"),
        ({"k_rep": 0.0}, "k_rep"),
        ({"k_rep": float("nan")}, "k_rep"),
        ({"k_rep": math.inf}, "k_rep"),
        ({"influence": 0.0}, "influence"),
        ({"influence": -2.0}, "influence"),
        ({"influence": float("nan")}, "influence"),
        ({"sigma": 0.0}, "sigma"),
        ({"sigma": -1.0}, "sigma"),
        ({"repulsion": "gaussian"}, "repulsion"),
        ({"radius": -0.1}, "radius"),
        ({"radius": float("nan")}, "radius"),
        ({"min_rho": 0.0}, "min_rho"),
        ({"min_rho": 2.0}, "min_rho"),
        ({"k_att": "1"}, "k_att"),
        ({"k_att": True}, "k_att"),
    ],
)
def test_bad_parameters_are_rejected_by_name(kwargs, name):
    with pytest.raises(ValueError, match=rf"FieldParams\.{name}"):
        FieldParams(**kwargs)


def test_parameters_are_stored_as_floats():
    params = FieldParams(k_att=2, k_rep=np.int64(3), influence=np.float32(1.5))
    assert all(type(getattr(params, n)) is float for n in ("k_att", "k_rep", "influence"))
    assert FieldParams(k_att=2) == FieldParams(k_att=2.0)
