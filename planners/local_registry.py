"""Named local planners: the improved APF stack, its ablations, and DWA, built the same way."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from planners.apf import ApfParams, ApfPlanner, default_field_params
from planners.dwa import DwaParams, DwaPlanner
from planners.fields import FieldParams
from planners.interfaces import LocalPlanner
from planners.local_types import Command, LocalObservation
from robots.kinematics import UnicycleLimits
from worlds.errors import AisleError


class UnknownLocalPlannerError(AisleError):
    """A local planner name that is not in the registry, or a parameter it does not have."""


@dataclass(frozen=True)
class _Robot:
    """What a planner is built for: the robot's limits and radius, the control period (s),
    and the generator of its random draws."""

    limits: UnicycleLimits
    dt: float
    rng: np.random.Generator
    radius: float


#: How a registry entry builds its planner, given the parameters to override.
Builder = Callable[[_Robot, dict[str, Any]], LocalPlanner]


@dataclass(frozen=True)
class LocalPlannerInfo:
    """A registry entry: a one-line summary and how to build the planner."""

    name: str
    summary: str
    build: Builder


def _apf(repulsion: str, annealing: bool, virtual: bool) -> Builder:
    """The builder of one APF variant: its repulsion and escapes on the APF defaults, with
    ``field_*`` overrides going to the field and the rest to :class:`ApfParams`."""

    def build(robot: _Robot, overrides: dict[str, Any]) -> LocalPlanner:
        """The variant for ``robot``, with ``overrides`` applied."""
        field_kw = {k[6:]: v for k, v in overrides.items() if k.startswith("field_")}
        rest = {k: v for k, v in overrides.items() if not k.startswith("field_")}
        _check(ApfParams, rest)
        _check(FieldParams, field_kw)
        fp = dataclasses.replace(
            default_field_params(), **{"repulsion": repulsion, "radius": robot.radius, **field_kw}
        )
        params = ApfParams(
            **{"field_params": fp, "annealing": annealing, "virtual_target": virtual, **rest}
        )
        return ApfPlanner(params, robot.limits, robot.dt, robot.rng)

    return build


def _dwa(robot: _Robot, overrides: dict[str, Any]) -> LocalPlanner:
    """DWA for ``robot`` (it draws no random numbers, so the generator is unused)."""
    _check(DwaParams, overrides)
    return DwaPlanner(DwaParams(**{"radius": robot.radius, **overrides}), robot.limits, robot.dt)


def _check(cls: type, overrides: dict[str, Any]) -> None:
    """Reject an override that names no field of ``cls``, listing the fields it has."""
    names = {f.name for f in dataclasses.fields(cls)}
    for key in overrides:
        if key not in names:
            raise UnknownLocalPlannerError(
                f"no parameter {key!r} (known: {', '.join(sorted(names))})"
            )


_REGISTRY: dict[str, LocalPlannerInfo] = {
    p.name: p
    for p in (
        LocalPlannerInfo("apf", "classic APF (eqs. 7-11)", _apf("classic", False, False)),
        LocalPlannerInfo(
            "apf-improved",
            "APF with exponential repulsion (eq. 15)",
            _apf("improved", False, False),
        ),
        LocalPlannerInfo(
            "apf-sa", "classic APF + simulated annealing", _apf("classic", True, False)
        ),
        LocalPlannerInfo(
            "apf-improved-sa", "improved APF + simulated annealing", _apf("improved", True, False)
        ),
        LocalPlannerInfo(
            "apf-improved-sa-vtp",
            "improved APF + annealing + virtual target point (the paper's full stack)",
            _apf("improved", True, True),
        ),
        LocalPlannerInfo("dwa", "dynamic window approach (baseline)", _dwa),
    )
}


def local_planner_names() -> list[str]:
    """Registered local planner names, in registry order."""
    return list(_REGISTRY)


def make_local_planner(
    name: str,
    limits: UnicycleLimits,
    dt: float,
    rng: np.random.Generator,
    radius: float,
    **overrides: Any,
) -> LocalPlanner:
    """Build a registered local planner for a robot of ``radius`` with its limits."""
    try:
        info = _REGISTRY[name]
    except KeyError:
        known = ", ".join(_REGISTRY)
        raise UnknownLocalPlannerError(f"unknown local planner {name!r} (known: {known})") from None
    try:
        return info.build(_Robot(limits, dt, rng, radius), overrides)
    except (TypeError, ValueError) as exc:
        raise UnknownLocalPlannerError(f"local planner {name!r}: {exc}") from None


def local_planner_summary(name: str) -> str:
    """The one-line description of a registered local planner."""
    return _REGISTRY[name].summary


def warm_up_local_planner(name: str, limits: UnicycleLimits, radius: float) -> None:
    """Step a throwaway planner once on a small scene, so every compiled kernel is loaded
    before anything is timed (its generator is its own, not an episode's)."""
    from worlds.scenario import Pose2D

    points = np.array([[1.0, 0.5], [1.0, 0.6], [1.0, 0.7], [-1.0, 0.0]])
    obs = LocalObservation(
        0.0, Pose2D(0.0, 0.0, 0.0), Command(0.0, 0.0), (3.0, 0.0), (3.0, 0.0), points,
        np.array([0, 0, 0, 1]),
    )  # fmt: skip
    make_local_planner(name, limits, 0.05, np.random.default_rng(0), radius).step(obs)
