"""The robot URDFs agree with the specs and the wheel table, read straight from their XML."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from robots.spec import SPECS
from robots.urdf_paths import (
    GROUND_CLEARANCE,
    WHEEL_JOINTS,
    WHEELS,
    RobotModelError,
    urdf_path,
    wheel_geometry,
)
from worlds.errors import AisleError

NAMES = sorted(SPECS)


def _root(name: str) -> ET.Element:
    """The parsed <robot> element of a spec's URDF."""
    return ET.parse(urdf_path(name)).getroot()


def _floats(text: str | None) -> list[float]:
    """A URDF vector attribute as floats."""
    assert text is not None
    return [float(v) for v in text.split()]


def _link(root: ET.Element, name: str) -> ET.Element:
    """The link called ``name``."""
    links = [ln for ln in root.findall("link") if ln.get("name") == name]
    assert len(links) == 1, name
    return links[0]


def _joint(root: ET.Element, name: str) -> ET.Element:
    """The joint called ``name``."""
    joints = [j for j in root.findall("joint") if j.get("name") == name]
    assert len(joints) == 1, name
    return joints[0]


def _origin(el: ET.Element) -> list[float]:
    """The xyz of an element's <origin>, zero when it has none."""
    origin = el.find("origin")
    return [0.0, 0.0, 0.0] if origin is None else _floats(origin.get("xyz", "0 0 0"))


def test_every_spec_and_only_those_have_a_model() -> None:
    assert set(WHEELS) == set(SPECS)
    for name in NAMES:
        assert urdf_path(name).is_file()
        assert _root(name).get("name") == name


@pytest.mark.parametrize("name", ["forklift", "../spec", ""])
def test_unknown_spec_names_the_spec(name: str) -> None:
    with pytest.raises(RobotModelError, match=repr(name)) as info:
        urdf_path(name)
    assert isinstance(info.value, AisleError)
    with pytest.raises(RobotModelError, match=repr(name)):
        wheel_geometry(name)


@pytest.mark.parametrize("name", NAMES)
def test_body_cylinder_is_the_footprint_disc(name: str) -> None:
    spec, base = SPECS[name], _link(_root(name), "base_link")
    for tag in ("collision", "visual"):
        (el,) = base.findall(tag)
        cylinder = el.find("geometry/cylinder")
        assert cylinder is not None
        assert float(cylinder.get("radius", "nan")) == pytest.approx(spec.radius)
        assert float(cylinder.get("length", "nan")) == pytest.approx(spec.height)
        x, y, z = _origin(el)
        assert (x, y) == (0.0, 0.0)
        assert z - spec.height / 2 == pytest.approx(GROUND_CLEARANCE)


@pytest.mark.parametrize("name", NAMES)
def test_wheels_match_the_table(name: str) -> None:
    root, wheels, spec = _root(name), WHEELS[name], SPECS[name]
    ys = []
    for joint_name in WHEEL_JOINTS:
        joint = _joint(root, joint_name)
        assert joint.get("type") == "continuous"
        assert _floats(joint.find("axis").get("xyz")) == [0.0, 1.0, 0.0]
        assert float(joint.find("limit").get("effort")) == pytest.approx(wheels.max_torque)
        x, y, z = _origin(joint)
        assert x == 0.0 and z == pytest.approx(wheels.radius)  # axle at wheel-radius height
        child = _link(root, joint.find("child").get("link"))
        cylinder = child.find("collision/geometry/cylinder")
        assert float(cylinder.get("radius")) == pytest.approx(wheels.radius)
        assert abs(y) + float(cylinder.get("length")) / 2 < spec.radius  # inside the footprint
        ys.append(y)
    left, right = ys
    assert left > 0 > right  # left wheel on +y
    assert left - right == pytest.approx(wheels.track)


@pytest.mark.parametrize("name", NAMES)
def test_casters_sit_just_clear_of_the_floor_front_and_rear(name: str) -> None:
    root = _root(name)
    xs = []
    for end in ("front", "rear"):
        joint = _joint(root, f"{end}_caster_joint")
        assert joint.get("type") == "fixed"
        x, y, z = _origin(joint)
        assert y == 0.0
        sphere = _link(root, joint.find("child").get("link")).find("collision/geometry/sphere")
        # A few mm up, so the wheels carry the robot and only a tilt lands it on a caster.
        assert 0.0 < z - float(sphere.get("radius")) <= 0.005
        assert abs(x) + float(sphere.get("radius")) < SPECS[name].radius
        xs.append(x)
    assert xs[0] > 0 > xs[1]


@pytest.mark.parametrize("name", NAMES)
def test_lidar_at_the_mount_height(name: str) -> None:
    joint = _joint(_root(name), "lidar_joint")
    assert joint.get("type") == "fixed"
    assert joint.find("child").get("link") == "lidar_link"
    assert _origin(joint) == pytest.approx([0.0, 0.0, SPECS[name].lidar.mount_height])


@pytest.mark.parametrize("name", NAMES)
def test_every_link_has_mass_and_a_physical_inertia(name: str) -> None:
    root = _root(name)
    links = root.findall("link")
    assert len(links) == 6
    for link in links:
        mass = float(link.find("inertial/mass").get("value"))
        assert mass > 0, link.get("name")
        inertia = link.find("inertial/inertia")
        ixx, iyy, izz = (float(inertia.get(k)) for k in ("ixx", "iyy", "izz"))
        assert min(ixx, iyy, izz) > 0
        # Principal moments of a real body obey the triangle inequality.
        assert ixx + iyy >= izz and iyy + izz >= ixx and izz + ixx >= iyy
    base = _link(root, "base_link")
    assert _origin(base.find("inertial"))[:2] == [0.0, 0.0]  # centre of mass over the centre
    for joint in root.findall("joint"):
        assert joint.find("parent").get("link") == "base_link"
