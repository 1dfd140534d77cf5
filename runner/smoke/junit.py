"""JUnit XML of a smoke run, as CI systems read it: one testcase per scenario with its wall
time and log, a failure per missed check, an error for an episode that did not run."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from runner.smoke.verdict import Status, Verdict

SUITE_NAME = "aisle smoke"


def junit_tree(verdicts: list[Verdict], out_dir: Path) -> ET.ElementTree:
    """The report's XML tree; log paths are absolute, under ``out_dir``."""
    failures = sum(v.status is Status.FAIL for v in verdicts)
    errors = sum(v.status is Status.ERROR for v in verdicts)
    total = sum(float(v.row.get("wall_s") or 0.0) for v in verdicts)
    suite = ET.Element(
        "testsuite",
        name=SUITE_NAME,
        tests=str(len(verdicts)),
        failures=str(failures),
        errors=str(errors),
        skipped="0",
        time=f"{total:.3f}",
    )
    for v in verdicts:
        case = ET.SubElement(
            suite,
            "testcase",
            classname="aisle.smoke",
            name=v.case.name,
            time=f"{float(v.row.get('wall_s') or 0.0):.3f}",
        )
        props = ET.SubElement(case, "properties")
        ET.SubElement(props, "property", name="log", value=str(v.case.log_path(out_dir)))
        ET.SubElement(props, "property", name="max_time_s", value=f"{v.case.limit_s:g}")
        if v.status is Status.FAIL:
            failure = ET.SubElement(
                case, "failure", message="; ".join(v.failures), type="threshold"
            )
            failure.text = "\n".join(v.failures)
        elif v.status is Status.ERROR:
            error = ET.SubElement(case, "error", message=v.error or "", type="episode")
            error.text = v.error or ""
    ET.indent(suite)
    return ET.ElementTree(suite)


def write_junit(verdicts: list[Verdict], out_dir: Path, path: Path) -> None:
    """Write the report to ``path`` (its folder is made)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    junit_tree(verdicts, out_dir).write(path, encoding="utf-8", xml_declaration=True)
