"""The simulation's error, apart from pybullet so the numpy-only ray bookkeeping can raise it."""

from __future__ import annotations

from worlds.errors import AisleError


class SimError(AisleError):
    """Misuse of the simulation: an unknown or repeated name, a wrong mode, a closed client."""
