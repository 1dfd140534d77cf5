"""runner.log stands alone: none of the rest of runner, and no mesh library to read or record."""

from __future__ import annotations

import pkgutil
import subprocess
import sys

import runner.log


def modules_after(*imports: str) -> set[str]:
    """The modules a fresh interpreter holds after importing ``imports``."""
    code = "; ".join(f"import {name}" for name in imports)
    code += "; import sys; print('\\n'.join(sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_the_log_package_imports_nothing_else_of_runner() -> None:
    names = [f"runner.log.{m.name}" for m in pkgutil.iter_modules(runner.log.__path__)]
    assert "runner.log.recorder" in names and "runner.log.scene" in names
    loaded = modules_after(*names)
    others = {m for m in loaded if m.startswith("runner.") and not m.startswith("runner.log")}
    assert others == set()


def test_reading_and_recording_need_no_mesh_or_physics_library() -> None:
    loaded = modules_after("runner.log.reader", "runner.log.recorder", "runner.log.messages")
    assert loaded.isdisjoint({"trimesh", "scipy", "fcl", "pybullet"})
