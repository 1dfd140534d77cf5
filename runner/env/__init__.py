"""The fleet environment (PettingZoo's parallel API) and the per-episode state it owns."""

from runner.env.fleet_env import GOAL_TOLERANCE, EnvError, FleetEnv

__all__ = ["GOAL_TOLERANCE", "EnvError", "FleetEnv"]
