"""Random and mutated YAML: the loader returns a world or raises ScenarioError, nothing else."""

from __future__ import annotations

import contextlib
import copy
from pathlib import Path

import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from runner.scenarios import catalog
from tests.yaml_helpers import key_paths
from worlds.scenario_checks import load_world
from worlds.scenario_fields import ScenarioError
from worlds.world import World

SEED_FILE = Path(__file__).parents[1] / "worlds" / "scenarios" / "warehouse_small.yaml"

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=10), inner, max_size=5)
    ),
    max_leaves=25,
)
keys = st.sampled_from(
    ["name", "seed", "floor", "size", "resolution", "robots", "id", "spec", "start", "goal",
     "tasks", "obstacles", "box", "cylinder", "polygon", "mesh", "pose", "warehouse", "moving",
     "episode", "planner", "stations", "waypoints", "speed", "radius", "height", "points"]
)  # fmt: skip


def _load(tmp_path: Path, text: str) -> None:
    path = tmp_path / "fuzz.yaml"
    path.write_text(text)
    try:
        result = load_world(path, catalog())
    except ScenarioError as exc:
        assert exc.problems, "a ScenarioError always carries problems"
        assert all(str(p).startswith(str(path)) for p in exc.problems)
        return
    assert isinstance(result, World)


@settings(max_examples=80)
@given(st.dictionaries(keys, values, max_size=8))
def test_random_documents(tmp_path_factory, doc):
    _load(tmp_path_factory.mktemp("fuzz"), yaml.safe_dump(doc))


@settings(max_examples=30)
@given(st.binary(max_size=200))
def test_random_bytes(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("fuzz") / "bytes.yaml"
    path.write_bytes(data)
    with contextlib.suppress(ScenarioError):
        load_world(path, catalog())


def _mutate(doc, path, how, value):
    doc = copy.deepcopy(doc)
    if not path:
        return value
    parent = doc
    for part in path[:-1]:
        parent = parent[part]
    last = path[-1]
    if how == "delete":
        del parent[last]
    elif how == "replace":
        parent[last] = value
    elif how == "duplicate" and isinstance(parent, list):
        parent.append(copy.deepcopy(parent[last]))
    else:
        parent[last] = [parent[last], value]
    return doc


BASE_DOC = yaml.safe_load(SEED_FILE.read_text())
ALL_PATHS = [path for path, _ in key_paths(BASE_DOC)]


@settings(max_examples=120)
@given(
    st.sampled_from(ALL_PATHS),
    st.sampled_from(["delete", "replace", "duplicate", "wrap"]),
    values,
)
def test_mutations_of_a_shipped_scenario(tmp_path_factory, path, how, value):
    doc = _mutate(BASE_DOC, path, how, value)
    _load(tmp_path_factory.mktemp("fuzz"), yaml.safe_dump(doc))
