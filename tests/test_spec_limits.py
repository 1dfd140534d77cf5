"""Robot specs stay within the physical limits of worlds.limits: a typo in one fails at import."""

from __future__ import annotations

import dataclasses
import math

import pytest

from robots.spec import SPECS, LidarSpec
from worlds.limits import MAX_LIDAR_BEAMS, MAX_ROBOT_SPEED


def test_every_spec_is_within_the_limits():
    assert SPECS
    for spec in SPECS.values():
        assert 0 < spec.max_speed <= MAX_ROBOT_SPEED
        assert 0 < spec.lidar.beams <= MAX_LIDAR_BEAMS


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("max_speed", 1e308),
        ("max_speed", math.nan),
        ("max_speed", 0.0),
        ("radius", -1.0),
        ("height", math.inf),
        ("max_yaw_rate", 1e3),
    ],
)
def test_a_spec_beyond_the_limits_is_refused(field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(SPECS["diffbot"], **{field: value})


@pytest.mark.parametrize(
    ("field", "value"),
    [("beams", 0), ("beams", 10**6), ("range", math.nan), ("rate_hz", 1e308), ("range", -5.0)],
)
def test_a_lidar_beyond_the_limits_is_refused(field, value):
    with pytest.raises(ValueError, match=f"lidar {field}"):
        LidarSpec(**{field: value})
