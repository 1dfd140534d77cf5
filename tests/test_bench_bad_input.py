"""Benchmarks refuse a bad revision to compare with in one line, not a git traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("script", ["coordination.py", "fleet_speed.py"])
def test_a_before_that_names_no_revision_is_one_line_and_exit_1(script: str) -> None:
    ref = "no-such-revision-0000"
    done = subprocess.run(
        [sys.executable, str(ROOT / "bench" / script), "--before", ref],
        cwd=ROOT, capture_output=True, text=True, timeout=120, check=False,
    )  # fmt: skip
    assert done.returncode == 1
    assert done.stderr.strip() == f"--before {ref}: not a revision of this repository"
    assert "Traceback" not in done.stdout + done.stderr
