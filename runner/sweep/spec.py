"""Sweep files: YAML to a :class:`SweepSpec`, every problem one ``FILE:LINE key: ...`` line.

The grid's keys are the dotted scenario paths of ``aisle run --set``; each is applied to
every scenario here, so a key that cannot apply stops the sweep before it starts. Whether a
value passes the scenario's validation is left to the episode, whose row records it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import get_args

from runner.env.backends import BACKENDS, BackendName
from runner.scenarios import resolve
from worlds.errors import AisleError
from worlds.limits import MAX_EPISODE_S, MAX_SEED, MIN_EPISODE_S
from worlds.overrides import OverrideError, apply_overrides
from worlds.scenario import LOG_DETAILS, LogDetail
from worlds.scenario_fields import Fields, ScenarioError
from worlds.scenario_file import read_document
from worlds.yaml_lines import YamlDocument

TOP_KEYS = ("name", "scenarios", "seeds", "grid", "episode")
EPISODE_KEYS = ("max_time", "log", "backend")
SEED_RANGE_KEYS = ("from", "count")
#: The log detail a sweep's episodes write unless its file says otherwise.
DEFAULT_LOG: LogDetail = "fleet"
#: Grid keys a sweep sets itself.
RESERVED_KEYS = ("seed",)


class SweepSpecError(AisleError):
    """Every problem of one sweep file, a ``FILE:LINE key: what is wrong`` line each."""


@dataclass(frozen=True)
class EpisodeSettings:
    """What every episode of a sweep shares: its sim-time limit, log detail and backend."""

    max_time: float | None = None
    log: LogDetail = DEFAULT_LOG
    backend: BackendName = "pybullet"


@dataclass(frozen=True)
class SweepSpec:
    """A checked sweep file: scenarios (as written, and their files), seeds, the grid."""

    name: str
    source: Path
    scenarios: tuple[str, ...]
    scenario_files: tuple[Path, ...]
    seeds: tuple[int, ...]
    #: Each grid key and its values, in file order.
    grid: tuple[tuple[str, tuple[object, ...]], ...]
    episode: EpisodeSettings

    @property
    def grid_keys(self) -> tuple[str, ...]:
        """The grid's keys, in file order (one results column each)."""
        return tuple(key for key, _ in self.grid)


def load_spec(path: Path) -> SweepSpec:
    """Read and check a sweep file; a SweepSpecError with every problem found."""
    try:
        label, doc = read_document(path, "sweep file")
    except ScenarioError as exc:
        raise SweepSpecError(str(exc)) from None
    f = Fields(label, doc, path.parent)
    spec = _parse(f, path)
    if f.problems or spec is None:
        raise SweepSpecError("\n".join(str(p) for p in sorted(f.problems, key=lambda p: p.line)))
    return spec


def _parse(f: Fields, path: Path) -> SweepSpec | None:
    """The spec of the document in ``f``, or None with its problems added to ``f``."""
    top = f.mapping((), f.doc.value, TOP_KEYS, ("name", "scenarios", "seeds"))
    if top is None:
        return None
    name = f.text(("name",), top.get("name")) if "name" in top else None
    scenarios = _scenarios(f, top.get("scenarios"), path.parent) if "scenarios" in top else []
    seeds = _seeds(f, top.get("seeds")) if "seeds" in top else []
    grid = _grid(f, top.get("grid", {}))
    episode = _episode(f, top.get("episode", {}))
    if f.problems or name is None or episode is None:
        return None
    _check_grid_keys(f, grid, [file for _, file in scenarios])
    if f.problems:
        return None
    return SweepSpec(
        name=name,
        source=path,
        scenarios=tuple(s for s, _ in scenarios),
        scenario_files=tuple(file for _, file in scenarios),
        seeds=tuple(seeds),
        grid=tuple((k, tuple(v)) for k, v in grid.items()),
        episode=episode,
    )


def scenario_file(name: str, base: Path) -> Path:
    """A shipped scenario's file, or a path (relative to the sweep file's folder)."""
    if "/" in name or Path(name).suffix:
        p = Path(name)
        return p if p.is_absolute() else base / p
    return resolve(name)


def _scenarios(f: Fields, value: object, base: Path) -> list[tuple[str, Path]]:
    """Each scenario as written and its file; a name or path with no file is a problem."""
    items = f.sequence(("scenarios",), value, min_len=1) or []
    out: list[tuple[str, Path]] = []
    for i, item in enumerate(items):
        name = f.text(("scenarios", i), item)
        if name is None:
            continue
        file = scenario_file(name, base)
        if not file.is_file():
            f.add(("scenarios", i), f"no shipped scenario or scenario file {name!r}")
            continue
        out.append((name, file))
    return out


def _seeds(f: Fields, value: object) -> list[int]:
    """A list of seeds, or ``{from: A, count: N}`` for A .. A + N - 1."""
    if isinstance(value, dict):
        f.mapping(("seeds",), value, SEED_RANGE_KEYS)
        first = (
            f.integer(("seeds", "from"), value["from"], 0, MAX_SEED) if "from" in value else None
        )
        count = f.integer(("seeds", "count"), value["count"], 1) if "count" in value else None
        if first is None or count is None:
            return []
        if first + count - 1 > MAX_SEED:
            f.add(("seeds", "count"), f"the last seed would pass {MAX_SEED}")
            return []
        return list(range(first, first + count))
    if not isinstance(value, list):
        f.add(("seeds",), "expected a list of seeds or {from: N, count: N}")
        return []
    items = f.sequence(("seeds",), value, min_len=1) or []
    seeds = [f.integer(("seeds", i), item, 0, MAX_SEED) for i, item in enumerate(items)]
    for i, seed in enumerate(seeds):
        if seed is not None and seed in seeds[:i]:
            f.add(("seeds", i), f"seed {seed} is listed twice")
    return [s for s in seeds if s is not None]


def _grid(f: Fields, value: object) -> dict[str, list[object]]:
    """Each grid key and its non-empty list of values."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        f.add(("grid",), "expected a mapping of scenario keys to lists of values")
        return {}
    out: dict[str, list[object]] = {}
    for key, values in value.items():
        if key in RESERVED_KEYS:
            f.add(("grid", key), f"'{key}' is set by the sweep's seeds, not the grid")
            continue
        items = f.sequence(("grid", key), values, min_len=1)
        if items is not None:
            out[key] = items
    return out


def _episode(f: Fields, value: object) -> EpisodeSettings | None:
    """The episode settings; an absent one keeps its default."""
    top = f.mapping(("episode",), value, EPISODE_KEYS)
    if top is None:
        return None
    max_time = None
    if "max_time" in top:
        max_time = f.number(("episode", "max_time"), top["max_time"], MIN_EPISODE_S, MAX_EPISODE_S)
    log = f.text(("episode", "log"), top.get("log", DEFAULT_LOG), LOG_DETAILS)
    backend = f.text(("episode", "backend"), top.get("backend", "pybullet"), BACKENDS)
    if log not in get_args(LogDetail) or backend not in BACKENDS:
        return None
    return EpisodeSettings(max_time, log, backend)  # type: ignore[arg-type]


def _check_grid_keys(f: Fields, grid: dict[str, list[object]], files: list[Path]) -> None:
    """Apply every grid key and value to every scenario the way ``--set`` does; a key that
    cannot apply is a problem at its line of the sweep file."""
    reported: set[str] = set()
    for file in files:
        try:
            _, doc = read_document(file)
        except ScenarioError as exc:
            f.add(("scenarios",), f"{file}: {exc}")
            continue
        for key, values in grid.items():
            for i, value in enumerate(values):
                message = None if key in reported else _override_problem(doc, key, value)
                if message is not None:
                    f.add(("grid", key, i), f"{message} (in {file.name})")
                    reported.add(key)


def _override_problem(doc: YamlDocument, key: str, value: object) -> str | None:
    """Why ``key: value`` cannot be set in ``doc``, or None when it can."""
    try:
        apply_overrides(doc, {key: value})
    except OverrideError as exc:
        text = str(exc)
        prefix = f"--set {key}: "
        return text[len(prefix) :] if text.startswith(prefix) else text
    return None
