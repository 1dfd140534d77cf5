"""Every number on the command line is finite and within its range, else one line naming the
flag and exit 2. The numeric flags are found in the parser, so a new one is covered at once."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import pytest

from aisle.arg_types import InRange, xy_cells
from aisle.cli import build_parser, main

MAP = Path(__file__).parent / "data" / "tiny-layout.txt"
#: A command line per subcommand that parses, to which one flag is added.
BASE = {
    "plan": ["plan", str(MAP), "--start", "0,0", "--goal", "1,0"],
    "run": ["run", "trap_single", "--quiet"],
    "local": ["local", "trap_single"],
    "fleet-ideal": ["fleet-ideal", "warehouse_shift"],
    "sweep": ["sweep", "sweep.yaml", "--out", "sweep-out"],
    "smoke": ["smoke", "no_such_scenario"],
    "reproduce": ["reproduce", "--out", "reproduce-out"],
}
BAD = ("1e308", "-1e308", "nan", "inf", "-inf", "1e-308", "-1", "0", "1.5", "ten", "")
BAD_CELLS = ("1e308,0", "0,nan", "-1,0", "0,inf", "99999999999,0", "1,2,3", "1.5,0")


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    """Each subcommand's parser by name."""
    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _numeric_flags() -> list[tuple[str, str, object]]:
    """(subcommand, flag, argument type) of every flag that takes a number."""
    out = []
    for name, parser in _subparsers().items():
        for action in parser._actions:
            if action.option_strings and isinstance(action.type, InRange):
                out.append((name, action.option_strings[0], action.type))
            if action.type is xy_cells:
                out.append((name, action.option_strings[0], action.type))
    return out


FLAGS = _numeric_flags()


def test_no_flag_takes_an_unbounded_number():
    for parser in _subparsers().values():
        for action in parser._actions:
            assert action.type not in (int, float), (parser.prog, action.option_strings)
    found = {(name, flag) for name, flag, _ in FLAGS}
    assert {("plan", "--resolution"), ("plan", "--radius"), ("plan", "--start")} <= found
    assert {("run", "--seed"), ("run", "--max-time"), ("local", "--runs")} <= found


@pytest.mark.parametrize(("command", "flag", "kind"), FLAGS)
def test_each_number_is_in_range_or_one_line_naming_the_flag(capsys, command, flag, kind):
    for text in BAD_CELLS if kind is xy_cells else BAD:
        try:
            value = kind(text)  # type: ignore[operator]
        except argparse.ArgumentTypeError:
            value = None
        if value is not None:
            assert isinstance(kind, InRange), (flag, text)
            assert math.isfinite(value) and kind.low <= value <= kind.high
            continue
        assert main([*BASE[command], f"{flag}={text}"]) == 2, (flag, text)
        out, err = capsys.readouterr()
        assert out == ""
        lines = err.splitlines()
        assert len(lines) == 1 and f"argument {flag}: expected " in lines[0], (flag, text, err)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--seed=-1"], "argument --seed: expected a whole number from 0 to 9223372036854775807"),
        (["--seed=1e3"], "argument --seed: expected a whole number"),
        (["--max-time=1e308"], "argument --max-time: expected a number from 0.01 to 86400"),
        (["--progress-every=inf"], "argument --progress-every: expected a number from 0 to"),
    ],
)
def test_run_numbers(capsys, args, needle):
    assert main([*BASE["run"], *args]) == 2
    assert needle in capsys.readouterr().err


def test_a_negative_seed_never_reaches_the_generator(capsys):
    assert main([*BASE["local"], "--seed", "-5"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "aisle: error: aisle local: argument --seed: expected a whole number from 0 to "
        "9223372036854775807, got '-5'"
    ]
