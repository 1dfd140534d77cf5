"""The README's Python example of stepping the fleet runs as written."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_the_fleet_environment_example_runs(capsys):
    text = README.read_text(encoding="utf-8")
    section = text[text.index("### Stepping the fleet from Python") :]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert len(code.strip().splitlines()) <= 10
    exec(compile(code, str(README), "exec"), {})
    printed = capsys.readouterr().out
    assert "'r1':" in printed and "'r3':" in printed  # every robot ended, each named
    assert "None" not in printed
