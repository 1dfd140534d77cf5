"""Fleet speed: whole `aisle run` processes, start-up, and the cost per robot-tick by stage.

Run as ``python bench/fleet_speed.py [--before REF] [--counts 25 50 100 200] [--json PATH]
[--plot PATH]``. Every figure comes from a fresh process, so imports, numba's cache loads and
the log's closing are in it. With ``--before REF`` the same figures are measured, in the same
run and interleaved, on a checkout of that git revision (a temporary worktree), and the table
shows both and their ratio. It prints, and never fails on timing.

- **whole process**: `aisle run warehouse_large --max-time T` and `aisle run warehouse_shift
  --set fleet.count=200 --max-time T`, wall time of the process, as sim time over wall time;
  the log's size per robot-hour of sim time.
- **start-up**: a one-tick `aisle run warehouse_small` process (imports, scenario, world,
  reset, warm-up, one tick, the log closed): an upper bound on the time to the first tick.
- **stages**: warehouse_shift at each fleet size, one episode per size in its own process,
  wall time per robot-tick in each stage (physics, sensing, planning less its coordinator
  and safety layer, coordination, safety, FCL checks, logging, the rest of the tick), the
  setup before the first tick apart (bodies loaded, the shift's distance fields).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

from timing import environment, progress, save_json

ROOT = Path(__file__).resolve().parents[1]

#: The issue's targets.
TARGET_LARGE_X = 15.0
TARGET_SHIFT_X = 4.0
TARGET_STARTUP_S = 0.5
TARGET_FLAT = 1.5
TARGET_LOG_SHARE = 0.10
TARGET_MB_PER_ROBOT_HOUR = 3.0

#: One episode in-process, its stage times printed as JSON: run with a tree on PYTHONPATH.
STAGES_CHILD = """
import json, sys, time
from dataclasses import asdict
from pathlib import Path
from runner.episode import EpisodeOptions, run_episode
from runner.scenarios import load, resolve
name, count, horizon, out = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
path = resolve(name)
world = load(path, overrides={"fleet.count": count})
t0 = time.perf_counter()
r = run_episode(world, EpisodeOptions(max_time=horizon), Path(out), path.read_text())
wall = time.perf_counter() - t0
print(json.dumps({"wall_s": wall, "ticks": r.ticks, "sim_s": r.sim_time,
                  "robots": len(r.robots), "stages": asdict(r.stages),
                  "messages": r.messages, "log_bytes": Path(out).stat().st_size}))
"""


@dataclass
class Tree:
    """A checkout to measure: a label and the folder on PYTHONPATH."""

    label: str
    root: Path


@dataclass
class Process:
    """One whole `aisle run` process."""

    what: str
    tree: str
    robots: int
    sim_s: float
    wall_s: float
    realtime: float
    log_mb_per_robot_hour: float
    fleet: str  # the run's own fleet line: arrivals, orders, collisions, deadlocks


@dataclass
class Analysis:
    """One `aisle analyse` process over a run's log."""

    tree: str
    log: str
    messages: int
    robot_ticks: int
    wall_s: float
    messages_per_s: float
    robot_ticks_per_s: float


@dataclass
class Stages:
    """One warehouse_shift episode's cost per robot-tick by stage (microseconds)."""

    tree: str
    robots: int
    ticks: int
    wall_s: float
    setup_s: float  # before the first tick (0 where the tree does not report it)
    realtime: float  # whole episode, setup included
    loop_realtime: float  # the ticks alone
    log_share: float  # of the ticks' wall time
    log_mb_per_robot_hour: float
    us_per_robot_tick: dict[str, float] = field(default_factory=dict)


def _env(tree: Tree) -> dict[str, str]:
    """The environment of a child process running ``tree``'s code (run from its folder too:
    ``-m`` and ``-c`` put the working folder first on the path)."""
    return {**os.environ, "PYTHONPATH": str(tree.root)}


def aisle_run(tree: Tree, args: Sequence[str], out: Path) -> tuple[float, str]:
    """Wall seconds of one `aisle run` process (its exit status 0 or 1: robots unfinished)
    and the fleet line it printed."""
    cmd = [sys.executable, "-m", "aisle", "run", *args, "--out", str(out)]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=_env(tree), cwd=tree.root, capture_output=True, text=True,
                          check=False)  # fmt: skip
    wall = time.perf_counter() - t0
    if done.returncode not in (0, 1):
        raise RuntimeError(f"{tree.label}: {' '.join(cmd)} failed:\n{done.stderr[-2000:]}")
    fleet = [line for line in done.stdout.splitlines() if line.startswith("fleet:")]
    return wall, fleet[0] if fleet else ""


def whole(tree: Tree, what: str, args: list[str], robots: int, sim_s: float, folder: Path
          ) -> Process:  # fmt: skip
    """One whole process and its log's size."""
    out = folder / f"{tree.label}-{what}.mcap"
    wall, fleet = aisle_run(tree, args, out)
    mb = out.stat().st_size / 1e6 / (robots * sim_s / 3600.0)
    return Process(what, tree.label, robots, sim_s, wall, sim_s / wall, mb, fleet)


def analyse(tree: Tree, proc: Process, folder: Path) -> Analysis:
    """`aisle analyse --json` of a run's log, as a whole process, against its messages."""
    from mcap.reader import make_reader

    log = folder / f"{proc.tree}-{proc.what}.mcap"
    with log.open("rb") as f:
        summary = make_reader(f).get_summary()
    messages = summary.statistics.message_count if summary and summary.statistics else 0
    cmd = [sys.executable, "-m", "aisle", "analyse", str(log), "--json"]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=_env(tree), cwd=tree.root, capture_output=True, text=True,
                          check=False)  # fmt: skip
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{tree.label}: aisle analyse failed:\n{done.stderr[-2000:]}")
    ticks = round(proc.robots * proc.sim_s * 20)
    return Analysis(tree.label, proc.what, messages, ticks, wall, messages / wall, ticks / wall)


def startup(tree: Tree, folder: Path, repeats: int) -> float:
    """Median wall seconds of a one-tick warehouse_small process."""
    out = folder / f"{tree.label}-startup.mcap"
    args = ["warehouse_small", "--max-time", "0.05"]
    return statistics.median(aisle_run(tree, args, out)[0] for _ in range(repeats))


def stages(tree: Tree, count: int, horizon: float, folder: Path) -> Stages:
    """warehouse_shift with ``count`` robots in a child process, by stage."""
    out = folder / f"{tree.label}-shift{count}.mcap"
    cmd = [sys.executable, "-c", STAGES_CHILD, "warehouse_shift", str(count), str(horizon),
           str(out)]  # fmt: skip
    done = subprocess.run(cmd, env=_env(tree), cwd=tree.root, capture_output=True, text=True,
                          check=False)  # fmt: skip
    if done.returncode != 0:
        raise RuntimeError(f"{tree.label}: shift at {count} robots failed:\n{done.stderr[-2000:]}")
    r = json.loads(done.stdout.strip().splitlines()[-1])
    s, n, ticks = r["stages"], r["robots"], max(r["ticks"], 1)
    named = {
        "physics": s["physics"],
        "sensing": s["sensing"],
        "planning": s["planning"] - s["safety"] - s.get("coordination", 0.0),
        "coordination": s.get("coordination", 0.0),
        "safety": s["safety"],
        "checks": s["checks"],
        "logging": s["logging"],
    }
    setup = s.get("setup", 0.0)
    named["other"] = max(r["wall_s"] - setup - sum(named.values()), 0.0)
    per = {k: 1e6 * v / (n * ticks) for k, v in named.items()}
    mb = r["log_bytes"] / 1e6 / (n * r["sim_s"] / 3600.0)
    loop = r["wall_s"] - setup
    return Stages(tree.label, n, r["ticks"], r["wall_s"], setup, r["sim_s"] / r["wall_s"],
                  r["sim_s"] / loop, s["logging"] / loop, mb, per)  # fmt: skip


@contextlib.contextmanager
def checkout(ref: str) -> Iterator[Path]:
    """A temporary git worktree of ``ref``, removed afterwards."""
    folder = Path(tempfile.mkdtemp(prefix="aisle-before-"))
    made = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(folder),
                           ref], check=False, capture_output=True)  # fmt: skip
    if made.returncode != 0:
        folder.rmdir()
        raise SystemExit(f"--before {ref}: not a revision of this repository")
    try:
        yield folder
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(folder)],
                       check=False, capture_output=True)  # fmt: skip


def report(
    procs: list[Process], reads: list[Analysis], ups: dict[str, float], rows: list[Stages]
) -> str:
    """The whole-process table, analysis, start-up and the stage profile."""
    lines = ["whole `aisle run` processes (x real = sim s / wall s; log MB per robot-hour)"]
    lines.append(f"{'run':28} {'tree':8} {'robots':>6} {'sim s':>6} {'wall s':>7} {'x real':>7}"
                 f" {'MB/robot-h':>10}")  # fmt: skip
    for p in procs:
        lines.append(f"{p.what:28} {p.tree:8} {p.robots:6d} {p.sim_s:6.0f} {p.wall_s:7.2f}"
                     f" {p.realtime:7.2f} {p.log_mb_per_robot_hour:10.2f}")  # fmt: skip
    lines.append("")
    lines.extend(f"{p.what} ({p.tree}): {p.fleet}" for p in procs)
    lines.append("")
    lines.append("`aisle analyse --json` of the warehouse_large log, whole process")
    for a in reads:
        rate = f"{a.messages_per_s:9.0f} msg/s {a.robot_ticks_per_s:9.0f} robot-ticks/s"
        lines.append(f"{a.tree:8} {a.messages:8d} messages {a.wall_s:6.2f} s {rate}")
    lines.append("")
    ups_text = ", ".join(f"{k} {v:.2f} s" for k, v in ups.items())
    lines.append(f"start-up, one-tick warehouse_small process (median): {ups_text}"
                 f" (target <= {TARGET_STARTUP_S} s)")  # fmt: skip
    lines.append("")
    lines.append("warehouse_shift, us per robot-tick by stage")
    keys = list(rows[0].us_per_robot_tick) if rows else []
    lines.append(f"{'tree':8} {'robots':>6} " + " ".join(f"{k[:8]:>8}" for k in keys)
                 + f" {'total':>8} {'setup s':>7} {'x real':>7} {'ticks x':>7} {'log %':>6}"
                 f" {'MB/r-h':>7}")  # fmt: skip
    for r in rows:
        total = sum(r.us_per_robot_tick.values())
        lines.append(f"{r.tree:8} {r.robots:6d} " + " ".join(
            f"{r.us_per_robot_tick[k]:8.1f}" for k in keys) + f" {total:8.1f} {r.setup_s:7.2f}"
            f" {r.realtime:7.2f} {r.loop_realtime:7.2f} {100 * r.log_share:6.1f}"
            f" {r.log_mb_per_robot_hour:7.2f}")  # fmt: skip
    for tree in dict.fromkeys(r.tree for r in rows):
        totals = [sum(r.us_per_robot_tick.values()) for r in rows if r.tree == tree]
        lines.append(f"{tree}: largest over smallest cost per robot-tick "
                     f"{max(totals) / min(totals):.2f} (target <= {TARGET_FLAT})")  # fmt: skip
    return "\n".join(lines)


def plot(rows: list[Stages], path: Path) -> None:
    """Cost per robot-tick against fleet size, stacked by stage, one panel per tree."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trees = list(dict.fromkeys(r.tree for r in rows))
    fig, axes = plt.subplots(1, len(trees), figsize=(6 * len(trees), 4), sharey=True,
                             squeeze=False)  # fmt: skip
    for ax, tree in zip(axes[0], trees, strict=True):
        mine = [r for r in rows if r.tree == tree]
        xs = [str(r.robots) for r in mine]
        bottom = [0.0] * len(mine)
        for key in mine[0].us_per_robot_tick:
            ys = [r.us_per_robot_tick[key] for r in mine]
            ax.bar(xs, ys, bottom=bottom, label=key)
            bottom = [b + y for b, y in zip(bottom, ys, strict=True)]
        ax.set_title(f"warehouse_shift ({tree})")
        ax.set_xlabel("robots")
        ax.grid(axis="y", alpha=0.3)
    axes[0][0].set_ylabel("wall time per robot-tick (us)")
    axes[0][-1].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Measure, print, and optionally write JSON and the plot."""
    parser = argparse.ArgumentParser(description="Benchmark fleet speed, whole processes.")
    parser.add_argument("--before", metavar="REF", help="also measure this git revision")
    parser.add_argument("--counts", type=int, nargs="+", default=[25, 50, 100, 200])
    parser.add_argument("--time", type=float, default=60.0, help="sim seconds per run (60)")
    parser.add_argument("--repeats", type=int, default=3, help="start-up runs per tree (3)")
    parser.add_argument("--json", type=Path, help="also write every figure as JSON here")
    parser.add_argument("--plot", type=Path, help="write the stage plot (PNG) here")
    args = parser.parse_args(argv)
    with contextlib.ExitStack() as stack:
        trees = [Tree("now", ROOT)]
        if args.before:
            trees.insert(0, Tree("before", stack.enter_context(checkout(args.before))))
        folder = Path(stack.enter_context(tempfile.TemporaryDirectory()))
        procs, reads, ups, rows = [], [], {}, []
        t = args.time
        for tree in trees:
            progress(f"{tree.label}: warm the numba caches")
            aisle_run(tree, ["warehouse_small", "--max-time", "1"], folder / "warm.mcap")
            stages(tree, 5, 1.0, folder)
        for tree in trees:
            progress(f"{tree.label}: start-up")
            ups[tree.label] = startup(tree, folder, args.repeats)
        for what, run_args, robots in (
            ("warehouse_large, first 60 s" if t == 60 else f"warehouse_large, {t:g} s",
             ["warehouse_large", "--max-time", str(t)], 50),
            (f"warehouse_shift 200, {t:g} s",
             ["warehouse_shift", "--set", "fleet.count=200", "--max-time", str(t)], 200),
        ):  # fmt: skip
            for tree in trees:
                progress(f"{tree.label}: {what}")
                procs.append(whole(tree, what, run_args, robots, t, folder))
                if run_args[0] == "warehouse_large":
                    reads.append(analyse(tree, procs[-1], folder))
        for count in args.counts:
            for tree in trees:
                progress(f"{tree.label}: warehouse_shift stages at {count} robots")
                rows.append(stages(tree, count, t, folder))
    print(report(procs, reads, ups, rows))
    if args.plot:
        plot(rows, args.plot)
        progress(f"wrote {args.plot}")
    save_json(args.json, {"environment": environment(["pybullet", "numba", "mcap"]),
                          "processes": [asdict(p) for p in procs], "startup_s": ups,
                          "analysis": [asdict(a) for a in reads],
                          "stages": [asdict(r) for r in rows]})  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
