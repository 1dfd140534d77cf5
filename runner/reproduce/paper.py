"""The seed paper's own figures, as printed, for the report to set beside Aisle's."""

from __future__ import annotations

#: Experiment 1 (Figs. 7-9 and the conclusion): per start/goal pair, original A* then improved.
EXP1_TURNS: dict[str, tuple[int, ...]] = {
    "original": (13, 8, 16, 8),
    "improved": (8, 5, 9, 5),
}
EXP1_LENGTHS_M: dict[str, tuple[float, ...]] = {
    "original": (59.56, 42.49, 53.15, 53.32),
    "improved": (56.39, 40.83, 50.56, 50.83),
}
#: Iterations to converge (Fig. 9), read off the figure: "nearly 180", "around 200", ...
EXP1_ITERATIONS: dict[str, tuple[int, ...]] = {
    "original": (180, 200, 210, 190),
    "improved": (95, 90, 100, 85),
}

#: Table I: path planning time in seconds (MATLAB) for 10, 20, 30 and 40 runs.
TABLE1_RUNS: tuple[int, ...] = (10, 20, 30, 40)
TABLE1_TIMES_S: dict[str, tuple[float, ...]] = {
    "original": (2.371, 2.397, 2.412, 2.435),
    "improved": (1.732, 1.755, 1.773, 1.782),
}

#: Fig. 12: planning time ranges in seconds (MATLAB, 10 m map) of the four field variants.
LOCAL_TIMES_S: dict[str, tuple[float, float]] = {
    "apf": (0.38, 0.47),
    "apf-improved": (0.27, 0.36),
    "apf-sa": (0.21, 0.28),
    "apf-improved-sa": (0.11, 0.17),
}

#: Fig. 13: the highest arrival rate of each method (%), by the Aisle planner standing for it.
ARRIVAL_PERCENT: dict[str, float] = {
    "apf": 58.12,
    "apf-improved-sa": 72.3,
    "apf-improved-sa-vtp": 72.3,
    "dwa": 55.37,
}

#: Fig. 14: annealing iterations to escape the single-obstacle minimum (about).
TRAP_SINGLE_ITERATIONS: dict[str, int] = {"apf-sa": 60, "apf-improved-sa": 8}
#: Fig. 15: iterations of the full stack out of the multi-obstacle minimum (about).
TRAP_MULTI_ITERATIONS: dict[str, int] = {"apf-improved-sa-vtp": 10}

#: Table IV: path turns of the combined algorithm on the minor, moderate and multiple maps.
TABLE4_TURNS: dict[str, tuple[int, ...]] = {
    "apf-improved-sa-vtp": (6, 8, 10),
    "apf": (9, 10, 13),
    "dwa": (10, 13, 14),
}
