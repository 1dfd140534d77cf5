"""The command line sits on top: no package below `aisle` imports it."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BELOW_AISLE = ("worlds", "robots", "planners", "runner", "analysis")


def _imported(path: Path) -> set[str]:
    """Top-level package names a module imports, wherever in the module the import stands."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package", BELOW_AISLE)
def test_no_package_below_the_command_line_imports_it(package: str) -> None:
    offenders = [
        str(p.relative_to(ROOT))
        for p in sorted((ROOT / package).rglob("*.py"))
        if "aisle" in _imported(p)
    ]
    assert offenders == []
