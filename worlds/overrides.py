"""Scenario keys set from the command line (``--set fleet.count=120``), for studies and sweeps.

An override replaces the value at a dotted key path of the parsed document before it is
validated, so every check and message of the file's own keys applies to it; a problem in an
overridden value names ``--set KEY`` instead of a file line.
"""

from __future__ import annotations

import copy
import difflib
from collections.abc import Mapping, Sequence
from typing import Any

from worlds.errors import AisleError
from worlds.scenario_file import TOP_KEYS
from worlds.yaml_lines import KeyPath, YamlDocument, YamlSyntaxError, format_path, parse_yaml

#: The help of the ``--set`` flag of the commands that load a scenario.
SET_HELP = (
    "set a scenario key by dotted path before validation, e.g. --set fleet.count=120 "
    "--set coordination=none; VALUE is YAML ([1, 2], true); repeatable"
)


class OverrideError(AisleError):
    """A ``--set`` that is malformed or cannot apply to the document (one line, exit 2)."""


def parse_assignment(text: str) -> tuple[str, object]:
    """``KEY=VALUE`` as the key and the value read as YAML (``120``, ``true``, ``[1, 2]``)."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise OverrideError(f"--set {text}: expected KEY=VALUE, e.g. --set fleet.count=120")
    try:
        value = parse_yaml(raw).value
    except YamlSyntaxError as exc:
        raise OverrideError(f"--set {key}: the value {raw!r} is not valid YAML ({exc})") from None
    return key, value


def parse_assignments(items: Sequence[str] | None) -> dict[str, object]:
    """Every ``--set KEY=VALUE`` of a command line, in order; a later one of a key wins."""
    return dict(parse_assignment(item) for item in items or ())


def apply_overrides(doc: YamlDocument, overrides: Mapping[str, object]) -> YamlDocument:
    """A copy of ``doc`` with each dotted key set to its value, in order.

    Missing mappings on the way are made; an integer part indexes a list. A path through a
    value that is not a mapping (or a list, for an index), or an unknown top-level key, is an
    OverrideError. A document that is not a mapping is left for validation to report.
    """
    if not overrides or not isinstance(doc.value, dict):
        return doc
    value = copy.deepcopy(doc.value)
    lines = dict(doc.lines)
    done = dict(doc.overrides)
    for key, new in overrides.items():
        path, made = _assign(value, _key_path(key), _plain(new), key)
        lines = {p: n for p, n in lines.items() if p[: len(path)] != path}
        done = {p: k for p, k in done.items() if p[: len(path)] != path}
        done.update(dict.fromkeys((*made, path), key))
    return YamlDocument(value, lines, done)


def logged_text(text: str, assignments: Sequence[str]) -> str:
    """A scenario file's text as an episode log keeps it, with the ``--set`` flags applied to
    it named at the end, so the log says which scenario ran."""
    if not assignments:
        return text
    flags = "".join(f"#   --set {a}\n" for a in assignments)
    head = text if text.endswith("\n") or not text else text + "\n"
    return f"{head}# Set on the command line, applied before validation:\n{flags}"


def _key_path(key: str) -> KeyPath:
    """``fleet.count`` -> ``("fleet", "count")``; the top-level key must be a scenario key."""
    parts = key.split(".")
    if any(not p.strip() for p in parts):
        raise OverrideError(f"--set {key}: empty part in the key path")
    if parts[0] not in TOP_KEYS:
        near = difflib.get_close_matches(parts[0], TOP_KEYS, n=1)
        hint = f" (did you mean '{near[0]}'?)" if near else ""
        raise OverrideError(f"--set {key}: unknown top-level key '{parts[0]}'{hint}")
    return tuple(int(p) if p.isdigit() else p for p in parts)


def _assign(
    root: dict[str, object], parts: KeyPath, value: object, key: str
) -> tuple[KeyPath, list[KeyPath]]:
    """Set ``value`` at ``parts`` inside ``root``, making missing mappings on the way: the
    key path set as the document names it (list indexes as integers, keys as text), and
    the paths of the mappings made."""
    node: object = root
    path: KeyPath = ()
    made: list[KeyPath] = []
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        where = format_path(path) or "the document"
        if isinstance(node, list) and isinstance(part, int) and part < len(node):
            index: int | str = part
        elif isinstance(node, list):
            size = f"{len(node)} item{'s' if len(node) != 1 else ''}"
            raise OverrideError(
                f"--set {key}: {where} is a list of {size}; '{part}' is not one of its indexes"
            )
        elif isinstance(node, dict):
            index = str(part)
        else:
            raise OverrideError(f"--set {key}: {where} is {_kind(node)}, not a mapping")
        path = (*path, index)
        container: Any = node
        if last:
            container[index] = value
        elif (container[index] if isinstance(node, list) else node.get(index)) is None:
            container[index] = {}
            made.append(path)
        node = container[index]
    return path, made


def _kind(value: object) -> str:
    """How a value that a key path cannot go through is named."""
    if isinstance(value, bool):
        return "true/false"
    if isinstance(value, (int, float)):
        return f"a number ({value})"
    if isinstance(value, str):
        return f"text ({value!r})"
    return type(value).__name__


def _plain(value: object) -> object:
    """A value as parsed YAML holds it: tuples as lists, inside mappings and lists too."""
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return value
