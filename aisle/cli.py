"""The `aisle` command line: subcommands, and turning AisleError into one line and exit 2.

Only the module of the subcommand asked for is imported, so `aisle run` does not pay for the
analysis and planning imports of the others; help and unknown commands load them all.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from worlds.errors import AisleError

#: Each subcommand and the module under aisle.commands that registers and runs it.
COMMANDS: dict[str, str] = {
    "plan": "plan",
    "validate": "validate",
    "world": "world",
    "local": "local",
    "run": "run",
    "fleet-ideal": "fleet_ideal",
    "analyse": "analyse",
    "compare": "compare",
    "planners": "planners",
    "sweep": "sweep",
    "smoke": "smoke",
    "reproduce": "reproduce",
}

EXIT_USAGE = 2


class UsageError(AisleError):
    """A malformed command line."""


class _Parser(argparse.ArgumentParser):
    """An argparse parser whose errors are one line, not usage plus a message."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Raise the message as a UsageError, which main() prints as one line."""
        raise UsageError(f"{self.prog}: {message}")


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The parser of every subcommand, or of the one named ``only``."""
    parser = _Parser(prog="aisle", description="Aisle: a testbed for warehouse robot fleets.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name, module in COMMANDS.items():
        if only is None or name == only:
            importlib.import_module(f"aisle.commands.{module}").add_parser(sub)
    return parser


def _command(argv: Sequence[str]) -> str | None:
    """The subcommand the arguments name (their first word), or None for anything else."""
    first = next(iter(argv), None)
    return first if first in COMMANDS else None


def main(argv: Sequence[str] | None = None) -> int:
    """Run one subcommand; return its exit status (2 for bad input, with one line on stderr)."""
    try:
        words = sys.argv[1:] if argv is None else list(argv)
        args = build_parser(_command(words)).parse_args(words)
        return int(args.func(args))
    except AisleError as exc:
        for line in str(exc).splitlines() or [type(exc).__name__]:
            print(f"aisle: error: {line}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("aisle: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (`aisle ... | head`): stop quietly, as Unix tools do.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
