"""The `aisle` command line: subcommands, and turning AisleError into one line and exit 2."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from aisle.commands import (
    analyse,
    compare,
    fleet_ideal,
    local,
    plan,
    planners,
    run,
    validate,
    world,
)
from worlds.errors import AisleError

EXIT_USAGE = 2


class UsageError(AisleError):
    """A malformed command line."""


class _Parser(argparse.ArgumentParser):
    """An argparse parser whose errors are one line, not usage plus a message."""

    def error(self, message: str) -> None:  # type: ignore[override]
        """Raise the message as a UsageError, which main() prints as one line."""
        raise UsageError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    """The parser of every subcommand."""
    parser = _Parser(prog="aisle", description="Aisle: a testbed for warehouse robot fleets.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for command in (plan, validate, world, local, run, fleet_ideal, analyse, compare, planners):
        command.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one subcommand; return its exit status (2 for bad input, with one line on stderr)."""
    try:
        args = build_parser().parse_args(argv)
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
