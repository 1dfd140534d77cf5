"""`aisle smoke`: every scenario briefly, in parallel, checked against pass criteria, with a
line per scenario and JUnit XML for CI."""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

from aisle.arg_types import InRange, add_workers_flag, check_writable, seed_number
from runner.env.backends import BACKENDS
from runner.smoke.criteria import load_criteria
from runner.smoke.engine import run_smoke
from runner.smoke.junit import write_junit
from runner.smoke.plan import LIFELONG_LIMIT_S, TASK_LIMIT_S, shipped_names, smoke_cases
from runner.smoke.verdict import Status, Verdict
from runner.sweep.engine import default_workers
from worlds.limits import MAX_EPISODE_S, MIN_EPISODE_S

EXIT_FAILED = 1
EXIT_INTERRUPTED = 130


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Register `aisle smoke`."""
    p = sub.add_parser(
        "smoke",
        help="run scenarios briefly in parallel and check pass criteria (JUnit XML for CI)",
        description=(
            "Run each scenario (default: every shipped one) once with a short sim-time limit "
            f"(its own, capped at {TASK_LIMIT_S:g} s; {LIFELONG_LIMIT_S:g} s for a lifelong "
            "one), on a pool of worker processes, and check it: no collision, no unresolved "
            "deadlock, and every robot arrived (or, when the limit is cut short, none stuck), "
            "or for a lifelong scenario an order done. Exit 0 when all pass, 1 when any fails "
            "or errors, 2 for bad input. See docs/smoke.md."
        ),
    )
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO", help="shipped names or paths")
    p.add_argument("--junit", type=Path, metavar="PATH", help="write a JUnit XML report here")
    p.add_argument("--criteria", type=Path, metavar="FILE", help="per-scenario thresholds (YAML)")
    add_workers_flag(p, default_workers())
    p.add_argument(
        "--max-time",
        type=InRange(MIN_EPISODE_S, MAX_EPISODE_S),
        default=None,
        metavar="S",
        help="one sim-time limit for every scenario instead of the per-scenario defaults",
    )
    p.add_argument(
        "--seed",
        type=seed_number,
        default=None,
        metavar="N",
        help="one seed for every scenario instead of each scenario's own",
    )
    p.add_argument(
        "--backend",
        choices=BACKENDS,
        default="pybullet",
        help="pybullet: the full simulation (default); planar: a plane with a geometric "
        "lidar and the kinematic drive, as `aisle run --backend`",
    )
    p.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="keep the logs in DIR/logs (default: a temporary folder, kept only on failure)",
    )
    p.set_defaults(func=run)


def _figures(v: Verdict) -> str:
    """The key figures of a verdict's row, for its line."""
    r = v.row
    if v.status is Status.ERROR:
        return v.error or "error"
    head = f"{r.get('arrived')}/{r.get('robots')} arrived"
    if v.case.lifelong:
        head = f"{r.get('orders_done')} orders, {float(r.get('throughput_per_hour') or 0):.0f}/h"
    text = (
        f"{head}, {r.get('collisions')} collisions, {r.get('unresolved_deadlocks')} "
        f"unresolved deadlocks, sim {float(r.get('sim_time_s') or 0):.1f}/"
        f"{v.case.limit_s:g} s, wall {float(r.get('wall_s') or 0):.1f} s"
    )
    return text + (f" -- {'; '.join(v.failures)}" if v.failures else "")


def _print_verdict(v: Verdict) -> None:
    """One line per scenario as it ends."""
    print(f"{v.status.value:5} {v.case.name}: {_figures(v)}", flush=True)


def run(args: argparse.Namespace) -> int:
    """Run the smoke cases; 0 when all pass, 1 when any fails or errors, 130 when stopped."""
    cases = smoke_cases(list(args.scenarios), args.max_time, seed=args.seed, backend=args.backend)
    criteria = {}
    if args.criteria is not None:
        criteria = load_criteria(args.criteria, {*shipped_names(), *(c.name for c in cases)})
    if args.junit is not None:
        check_writable(args.junit, "--junit")
    out = args.out if args.out is not None else Path(tempfile.mkdtemp(prefix="aisle-smoke-"))
    start = time.perf_counter()
    result = run_smoke(cases, out, args.workers or default_workers(), criteria, _print_verdict)
    counts = {s: sum(v.status is s for v in result.verdicts) for s in Status}
    if args.junit is not None:
        write_junit(list(result.verdicts), out, args.junit)
    keep = args.out is not None or not result.passed
    if not keep:
        shutil.rmtree(out, ignore_errors=True)
    print(
        f"smoke: {counts[Status.PASS]} passed, {counts[Status.FAIL]} failed, "
        f"{counts[Status.ERROR]} errors of {len(cases)} in {time.perf_counter() - start:.1f} s"
        + (", interrupted" if result.interrupted else "")
        + (f"; logs: {out / 'logs'}" if keep else "; logs removed (all passed)")
        + (f"; report: {args.junit}" if args.junit is not None else "")
    )
    if result.interrupted:
        return EXIT_INTERRUPTED
    return 0 if result.passed else EXIT_FAILED
