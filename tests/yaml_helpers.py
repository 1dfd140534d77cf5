"""Walking parsed YAML documents by key path, shared by the scenario fuzz tests."""

from __future__ import annotations

from collections.abc import Iterator

from worlds.yaml_lines import KeyPath


def key_paths(node: object, prefix: KeyPath = ()) -> Iterator[tuple[KeyPath, object]]:
    """Every key path in a parsed value with the value found there, the whole value first."""
    yield prefix, node
    if isinstance(node, dict):
        for key, value in node.items():
            yield from key_paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from key_paths(value, (*prefix, i))
