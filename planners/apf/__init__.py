"""The improved artificial potential field local planner, split by job.

- :mod:`.params`: every tuning value and :class:`ApfParams`;
- :mod:`.machine`: :class:`ApfPlanner`, the mode machine APF -> annealing -> virtual target;
- :mod:`.shaping`: the field as the robot drives by it, and braking;
- :mod:`.escape`: walks down the field and the annealing escape;
- :mod:`.virtual_target`: the virtual target point and boundary following;
- :mod:`.scan_geometry` and :mod:`.kernels`: questions about the sensed scan;
- :mod:`.tick_kernel`: the plain ``APF`` tick (field and braked command) as one compiled call.
"""

from planners.apf.machine import ApfPlanner, Mode
from planners.apf.params import (
    DEFAULT_ANNEAL,
    DEFAULT_INFLUENCE,
    DEFAULT_K_REP,
    DEFAULT_SIGMA,
    ApfParams,
    default_field_params,
)

__all__ = [
    "DEFAULT_ANNEAL",
    "DEFAULT_INFLUENCE",
    "DEFAULT_K_REP",
    "DEFAULT_SIGMA",
    "ApfParams",
    "ApfPlanner",
    "Mode",
    "default_field_params",
]
