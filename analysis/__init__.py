"""Metrics, tables and plots from episode logs, recomputed from the log alone.

``load(path)`` reads a log into an :class:`Episode` (trajectories, events, timings, map);
``analyse(episode)`` recomputes every robot's and the fleet's figures with the runner's own
metric functions. Tables, JSON and CSV are in :mod:`analysis.report`, side-by-side comparison
in :mod:`analysis.compare`, plots in :mod:`analysis.plots` (imported on demand: matplotlib)
and the numbers they draw in :mod:`analysis.series`, the plain-text table renderer in
:mod:`analysis.text_table`.
"""

from analysis.episode import Episode, LoggedEvent, PlanningCalls, RobotInfo, Trajectory
from analysis.load import load
from analysis.metrics import Analysis, PlanningTimes, analyse

__all__ = [
    "Analysis",
    "Episode",
    "LoggedEvent",
    "PlanningCalls",
    "PlanningTimes",
    "RobotInfo",
    "Trajectory",
    "analyse",
    "load",
]
