"""YAML to plain Python values, remembering the line of every key and item.

Validation messages name ``file:line key.path``; pyyaml's composed node tree has the marks,
so the conversion walks it once and records a line per key path.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import yaml

KeyPath = tuple[str | int, ...]


@dataclass(frozen=True)
class YamlDocument:
    """The parsed value and the 1-based line of each key path (``()`` is the document).

    ``overrides`` maps each key path whose value came from the command line instead of the
    file to the key as given there (``fleet.count`` of ``--set fleet.count=120``).
    """

    value: object
    lines: dict[KeyPath, int]
    overrides: dict[KeyPath, str] = field(default_factory=dict)

    def line(self, path: KeyPath) -> int:
        """The line of ``path``, or of its nearest ancestor that has one."""
        while path not in self.lines and path:
            path = path[:-1]
        return self.lines.get(path, 1)

    def override_of(self, path: KeyPath) -> tuple[KeyPath, str] | None:
        """The overridden key path at or above ``path`` and its key as given, or None."""
        for end in range(len(path), 0, -1):
            key = self.overrides.get(path[:end])
            if key is not None:
                return path[:end], key
        return None


class YamlSyntaxError(ValueError):
    """The text is not valid YAML; ``line`` is 1-based."""

    def __init__(self, line: int, message: str) -> None:
        super().__init__(message)
        self.line = line


def format_path(path: KeyPath) -> str:
    """``("robots", 2, "start")`` -> ``robots[2].start``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(document)"


def parse_yaml(text: str) -> YamlDocument:
    """Parse one YAML document; duplicate keys and non-string keys are syntax errors."""
    try:
        loader = yaml.SafeLoader(text)
    except yaml.reader.ReaderError as exc:
        line = text[: max(exc.position, 0)].count("\n") + 1
        raise YamlSyntaxError(line, f"character #x{exc.character:04x} is not allowed") from None
    try:
        node = loader.get_single_node()
        lines: dict[KeyPath, int] = {}
        value = None if node is None else _convert(loader, node, (), lines, set())
    except yaml.reader.ReaderError as exc:
        line = text[: max(exc.position, 0)].count("\n") + 1
        raise YamlSyntaxError(line, f"character #x{exc.character:04x} is not allowed") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else 1
        raise YamlSyntaxError(line, str(exc.problem or exc.context or "invalid YAML")) from None
    except yaml.YAMLError as exc:
        raise YamlSyntaxError(1, str(exc)) from None
    except RecursionError:
        raise YamlSyntaxError(1, "nested too deeply") from None
    finally:
        loader.dispose()
    return YamlDocument(value, lines)


#: Most values one document may expand to, aliases included (guards against alias bombs).
MAX_VALUES = 200_000


def _convert(
    loader: yaml.SafeLoader,
    node: yaml.Node,
    path: KeyPath,
    lines: dict[KeyPath, int],
    active: set[int],
) -> object:
    if id(node) in active:
        raise YamlSyntaxError(node.start_mark.line + 1, "an alias refers to itself")
    if len(lines) > MAX_VALUES:
        raise YamlSyntaxError(node.start_mark.line + 1, f"more than {MAX_VALUES} values")
    lines[path] = node.start_mark.line + 1
    if isinstance(node, yaml.ScalarNode):
        return loader.construct_object(node)
    active.add(id(node))
    try:
        return _convert_collection(loader, node, path, lines, active)
    finally:
        active.discard(id(node))


def _convert_collection(
    loader: yaml.SafeLoader,
    node: yaml.Node,
    path: KeyPath,
    lines: dict[KeyPath, int],
    active: set[int],
) -> object:
    if isinstance(node, yaml.MappingNode):
        loader.flatten_mapping(node)
        out: dict[str, object] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise YamlSyntaxError(key_node.start_mark.line + 1, "keys must be plain names")
            key = str(loader.construct_object(key_node))
            if key in out:
                raise YamlSyntaxError(key_node.start_mark.line + 1, f"duplicate key {key!r}")
            out[key] = _convert(loader, value_node, (*path, key), lines, active)
            lines[(*path, key)] = key_node.start_mark.line + 1
        return out
    if isinstance(node, yaml.SequenceNode):
        return [
            _convert(loader, item, (*path, i), lines, active) for i, item in enumerate(node.value)
        ]
    return None
