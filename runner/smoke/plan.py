"""What a smoke run runs: each scenario once, with a short sim-time limit, as an episode of
the sweep's worker pool (its log named after the scenario)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from runner.env.backends import BackendName
from runner.scenarios import shipped_scenarios
from runner.sweep.episodes import SweepEpisode
from runner.sweep.spec import EpisodeSettings, scenario_file
from worlds.errors import AisleError
from worlds.scenario import EpisodeSettings as ScenarioEpisode
from worlds.scenario_fields import ScenarioError
from worlds.scenario_file import read_document

#: The longest sim time a smoke episode of a scenario with a fixed set of tasks runs.
TASK_LIMIT_S = 60.0
#: The sim time of a smoke episode of a lifelong scenario (orders for the whole episode):
#: long enough for the first orders to be dropped.
LIFELONG_LIMIT_S = 30.0
#: The seed of a scenario that names none (a scenario's own seed is used otherwise, so a
#: smoke episode is the run `aisle run SCENARIO` makes).
DEFAULT_SEED = 0


class SmokeInputError(AisleError):
    """A scenario a smoke run cannot find or read."""


@dataclass(frozen=True)
class SmokeCase:
    """One scenario of a smoke run: its name, its own limit, and the episode that runs it."""

    name: str
    lifelong: bool
    #: The scenario's own sim-time limit; the episode's is ``episode.settings.max_time``.
    own_limit_s: float
    episode: SweepEpisode

    @property
    def limit_s(self) -> float:
        """The sim-time limit the smoke episode runs with."""
        limit = self.episode.settings.max_time
        assert limit is not None
        return limit

    @property
    def cut_short(self) -> bool:
        """True when the smoke limit is under the scenario's own, so robots may still run."""
        return self.limit_s < self.own_limit_s

    def log_path(self, out_dir: Path) -> Path:
        """Where the episode's log goes under the smoke run's folder."""
        return self.episode.log_path(out_dir)


def default_limit(lifelong: bool, own_limit_s: float) -> float:
    """The smoke limit of a scenario: its own limit capped at TASK_LIMIT_S, or
    LIFELONG_LIMIT_S for a lifelong one."""
    return min(own_limit_s, LIFELONG_LIMIT_S if lifelong else TASK_LIMIT_S)


def shipped_names() -> list[str]:
    """The shipped scenarios' names, sorted."""
    return [p.stem for p in shipped_scenarios()]


def smoke_cases(
    names: list[str],
    max_time: float | None,
    log: str = "fleet",
    seed: int | None = None,
    backend: BackendName = "pybullet",
) -> list[SmokeCase]:
    """One case per scenario named (shipped names or paths; none: every shipped one), each
    with ``max_time`` or its default limit, ``seed`` or its own, on ``backend``; a name with
    no file is a SmokeInputError."""
    cases: list[SmokeCase] = []
    taken: set[str] = set()
    for name in names or shipped_names():
        file = scenario_file(name, Path.cwd())
        if not file.is_file():
            raise SmokeInputError(f"no shipped scenario or scenario file {name!r}")
        try:
            _, doc = read_document(file)
        except ScenarioError as exc:
            raise SmokeInputError(str(exc).splitlines()[0]) from None
        lifelong, own, own_seed = _scenario_facts(doc.value)
        limit = max_time if max_time is not None else default_limit(lifelong, own)
        case_name = _unique(file.stem, taken)
        settings = EpisodeSettings(max_time=limit, log=log, backend=backend)  # type: ignore[arg-type]
        episode_seed = own_seed if seed is None else seed
        episode = SweepEpisode(case_name, case_name, file, (), episode_seed, settings)
        cases.append(SmokeCase(case_name, lifelong, own, episode))
    return cases


def _scenario_facts(value: object) -> tuple[bool, float, int]:
    """Whether a scenario document has an order stream, its own sim-time limit and its seed
    (its validation is the episode's business: a scenario that fails it is an ERROR case)."""
    top = value if isinstance(value, dict) else {}
    seed = top.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        seed = DEFAULT_SEED
    episode = top.get("episode")
    own = episode.get("max_time") if isinstance(episode, dict) else None
    if isinstance(own, bool) or not isinstance(own, (int, float)) or own <= 0:
        own = ScenarioEpisode().max_time
    return top.get("orders") is not None, float(own), seed


def _unique(name: str, taken: set[str]) -> str:
    """``name``, or ``name-2``, ``name-3`` ... when a case of that name exists already."""
    out, n = name, 1
    while out in taken:
        n += 1
        out = f"{name}-{n}"
    taken.add(out)
    return out
