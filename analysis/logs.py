"""Which files a list of LOG arguments names, and reading each without stopping at a bad one."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from analysis.episode import Episode
from analysis.load import load
from worlds.errors import AisleError


@dataclass(frozen=True)
class Problem:
    """A log argument that gave no episode, and the one line that says why."""

    path: Path
    message: str


def expand(args: Sequence[str | Path]) -> list[Path | Problem]:
    """Each argument in order; a folder stands for every ``*.mcap`` in it, sorted by name."""
    out: list[Path | Problem] = []
    for arg in args:
        path = Path(arg)
        if path.is_dir():
            found = sorted(p for p in path.glob("*.mcap") if p.is_file())
            out += found or [Problem(path, f"folder '{path}' holds no .mcap logs")]
        else:
            out.append(path)
    return out


def read(item: Path | Problem) -> Episode | Problem:
    """The episode of one expanded argument, or the Problem that stopped it."""
    if isinstance(item, Problem):
        return item
    try:
        return load(item)
    except AisleError as err:
        return Problem(item, str(err).splitlines()[0] if str(err) else type(err).__name__)


def unique_stems(paths: Sequence[Path]) -> list[str]:
    """File stems for output names, made unique with their folder names where they clash."""
    stems = [p.stem for p in paths]
    return [
        f"{i + 1}-{p.parent.name or 'log'}-{p.stem}" if stems.count(p.stem) > 1 else p.stem
        for i, p in enumerate(paths)
    ]
