"""`aisle reproduce`'s report as Markdown: each table with the paper's figures beside Aisle's."""

from __future__ import annotations

from collections.abc import Sequence

from aisle.reports.local_report import Summary
from aisle.reports.reproduce_claims import Claim
from aisle.reports.reproduce_summary import Summaries
from runner.reproduce import paper
from runner.reproduce.experiments import (
    GLOBAL_PATH,
    PAIR_SEED,
    TABLE2_MAPS,
    TRAP_MAPS,
    Reproduction,
)
from runner.reproduce.global_runs import IMPROVED, ORIGINAL
from worlds.layouts import paper_exp1_cell, paper_exp1_grid

#: The stand-in map's file beside the report, for `aisle plan`.
EXP1_MAP = "paper_exp1.map"
EXP1_FIGURE = "exp1_paths.png"
ARRIVAL_FIGURE = "arrival.png"
_ROLE = {ORIGINAL: "original", IMPROVED: "improved"}


def _row(cells: Sequence[object]) -> str:
    """One Markdown table row."""
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _table(head: Sequence[str], rows: Sequence[Sequence[object]], text: int = 1) -> list[str]:
    """A Markdown table: the head, its rule (the first ``text`` columns left-aligned, the
    numbers after them right-aligned), the rows."""
    rule = [":---"] * text + ["---:"] * (len(head) - text)
    return [_row(head), _row(rule), *(_row(r) for r in rows)]


def _fmt(value: float | None, spec: str) -> str:
    """A figure, or '-' where none is defined."""
    return "-" if value is None else format(value, spec)


def top_left(xy: tuple[int, int]) -> str:
    """A paper cell (1-based) as `aisle plan`'s X,Y (column and row from the top-left)."""
    x, y = paper_exp1_grid().to_top_left(paper_exp1_cell(xy))
    return f"{x},{y}"


def _claims(claims: Sequence[Claim]) -> list[str]:
    """The verdict table."""
    rows = [(k, c.claim, c.source, f"**{c.verdict.value}**", c.why)
            for k, c in enumerate(claims, start=1)]  # fmt: skip
    return ["## Claims", "", *_table(["#", "claim", "paper", "verdict", "why"], rows, 5), ""]


def _exp1(r: Reproduction) -> list[str]:
    """Table I on the stand-in map."""
    rows = []
    for p in r.exp1:
        for name in (ORIGINAL, IMPROVED):
            f, role, k = p.plans[name], _ROLE[name], p.number - 1
            rows.append((
                p.number, f"({p.start[0]}, {p.start[1]}) -> ({p.goal[0]}, {p.goal[1]})", name,
                f"{paper.EXP1_LENGTHS_M[role][k]:.2f}", f"{f.length_m:.2f}",
                paper.EXP1_TURNS[role][k], f.turns,
                paper.EXP1_ITERATIONS[role][k], f.expansions, f"{f.smoothness:.3f}",
            ))  # fmt: skip
    head = ["pair", "start -> goal (paper cells)", "planner", "paper length (m)",
            "Aisle length (m)", "paper turns", "Aisle turns", "paper iterations",
            "Aisle expansions", "Aisle smoothness"]  # fmt: skip
    commands = [
        f"    aisle plan {EXP1_MAP} --start {top_left(p.start)} --goal {top_left(p.goal)} "
        f"--planner {ORIGINAL} --planner {IMPROVED}"
        for p in r.exp1
    ]
    return [
        "## Table I: experiment 1 on the stand-in map",
        "",
        "The paper's 30 m x 30 m map is only a figure; Aisle's deterministic stand-in "
        f"(`worlds/layouts.py`, written beside this report as `{EXP1_MAP}`) keeps its size and "
        'its four start/goal cells. The paper\'s "original A*" is A* with the Manhattan '
        "heuristic on the 8-connected grid, the only reading under which the improved one "
        "can be shorter. Paper iterations are read off Fig. 9.",
        "",
        *_table(head, rows, 3),
        "",
        "The same rows from `aisle plan` (X,Y from the map's top-left):",
        "",
        *commands,
        "",
        f"![both planners' paths on the stand-in]({EXP1_FIGURE})",
        "",
    ]


def _turns(r: Reproduction) -> list[str]:
    """Turn totals over random stand-ins."""
    t = r.turns
    base = t.total(ORIGINAL)
    rows = [
        (name, t.maps, 4 * t.maps, t.total(name),
         f"{100 * (t.total(name) - base) / max(base, 1):+.1f} %",
         t.pairs_with_more_turns(name, ORIGINAL), t.pairs_longer(name, ORIGINAL))
        for name in t.planners
    ]  # fmt: skip
    head = ["planner", "maps", "pairs", "turns", f"vs {ORIGINAL}",
            f"pairs with more turns than {ORIGINAL}", f"pairs longer than {ORIGINAL}"]  # fmt: skip
    return [
        "## Turns over random stand-ins",
        "",
        f"Experiment 1's four pairs on random 30 x 30 maps (seeds 0 to {t.seeds_tried - 1}, "
        "28 rectangles with sides of 1 to 5 cells, the eight cells kept free; "
        "`runner.reproduce.global_runs.random_exp1_grid`); a map counts when the improved A* "
        f"joins all four pairs on it. The paper's four pairs: {sum(paper.EXP1_TURNS['original'])} "
        f"-> {sum(paper.EXP1_TURNS['improved'])} turns.",
        "",
        *_table(head, rows),
        "",
    ]


def _times(r: Reproduction) -> list[str]:
    """Global planning times against Table I's MATLAB seconds."""
    rows = [
        (t.runs, f"{paper.TABLE1_TIMES_S['original'][k]:.3f} s",
         f"{t.solve_s[ORIGINAL] * 1e3:.2f} ms", f"{paper.TABLE1_TIMES_S['improved'][k]:.3f} s",
         f"{t.solve_s[IMPROVED] * 1e3:.2f} ms")
        for k, t in enumerate(r.times)
    ]  # fmt: skip
    head = ["runs", "paper original (MATLAB)", f"Aisle {ORIGINAL}", "paper improved (MATLAB)",
            f"Aisle {IMPROVED}"]  # fmt: skip
    return [
        "## Global planning times",
        "",
        'Table I gives seconds for 10 to 40 "runs" without saying of what; here a run is one '
        "plan of each of the four pairs on the stand-in, and the time is the searches' own "
        "(as `aisle plan` reports it), on this machine.",
        "",
        *_table(head, rows),
        "",
    ]


def _local_cells(s: Summary | None) -> list[str]:
    """Arrival, collisions, turns and planning time of one summary."""
    if s is None:
        return ["-"] * 4
    return [f"{100 * s.arrival_rate:.1f} %", str(s.collisions), _fmt(s.turns, ".1f"),
            f"{s.wall_ms:.2f}"]  # fmt: skip


def _arrival(r: Reproduction, s: Summaries) -> list[str]:
    """Arrival on the Table II maps, alone and following the global path."""
    out = [
        "## Local planners on the Table II maps",
        "",
        f"{r.sizes.pairs} seeded random start/goal pairs per map (seed {PAIR_SEED}), each "
        "planner driving the diffbot alone on the planar backend with the safety layer, "
        f"without a global path and following an `{GLOBAL_PATH}` path. Paper: the best "
        "arrival rate of each method in Fig. 13 and the path turns of Table IV.",
        "",
    ]
    head = ["planner", "paper arrival", "arrival", "collisions", "turns", "wall (ms)",
            f"arrival with {GLOBAL_PATH}", "collisions", "turns", "wall (ms)",
            "paper turns (Table IV)"]  # fmt: skip
    for k, m in enumerate(TABLE2_MAPS):
        rows = []
        for name in r.planners:
            ref = paper.ARRIVAL_PERCENT.get(name)
            turns = paper.TABLE4_TURNS.get(name)
            rows.append([name, _fmt(ref, ".2f") + (" %" if ref else ""),
                         *_local_cells(s.alone(m, name)), *_local_cells(s.following(m, name)),
                         turns[k] if turns else "-"])  # fmt: skip
        out += [f"### {m}", "", *_table(head, rows), ""]
        out += [
            "Rows as `aisle local` prints them:",
            "",
            f"    aisle local {m} --runs {r.sizes.pairs} --seed {PAIR_SEED}",
            f"    aisle local {m} --runs {r.sizes.pairs} --seed {PAIR_SEED} --global {GLOBAL_PATH}",
            "",
        ]
    out += [f"![arrival rate per planner and map]({ARRIVAL_FIGURE})", ""]
    return out


def _traps(r: Reproduction, s: Summaries) -> list[str]:
    """Escapes from the two local-minimum traps."""
    refs = {"trap_single": paper.TRAP_SINGLE_ITERATIONS, "trap_multi": paper.TRAP_MULTI_ITERATIONS}
    rows = []
    for m in TRAP_MAPS:
        for name in r.planners:
            sm = s.trap(m, name)
            ref = refs[m].get(name)
            rows.append([m, name, "-" if ref is None else f"about {ref}",
                         "-" if sm is None else f"{sm.arrivals}/{sm.runs}",
                         _fmt(sm and sm.annealing_iterations, ".1f"),
                         _fmt(sm and sm.wall_ms, ".2f")])  # fmt: skip
    head = ["trap", "planner", "paper SA iterations", "arrived", "SA iters/escape", "wall (ms)"]
    table = _table(head, rows, 2)
    seeds = r.sizes.trap_seeds
    return [
        "## Local minima",
        "",
        f"Each trap's own start and goal, driven once per seed (seeds 0 to {seeds - 1}); "
        "annealing iterations are averaged over the runs that escaped. Figs. 14-15 show one "
        "run each.",
        "",
        *table,
        "",
        "Each seed's row as `aisle local` prints it:",
        "",
        *(f"    aisle local {m} --seed S    # S = 0 .. {seeds - 1}" for m in TRAP_MAPS),
        "",
    ]


def _local_times(r: Reproduction, s: Summaries) -> list[str]:
    """Local planning times against Fig. 12's MATLAB seconds."""
    rows = []
    for name in r.planners:
        ref = paper.LOCAL_TIMES_S.get(name)
        walls = [_fmt(getattr(s.alone(m, name), "wall_ms", None), ".2f") for m in TABLE2_MAPS]
        rows.append([name, "-" if ref is None else f"{ref[0]:.2f}-{ref[1]:.2f} s", *walls])
    head = ["planner", "paper (MATLAB, 10 m map)", *(f"Aisle {m} (ms)" for m in TABLE2_MAPS)]
    return [
        "## Local planning times",
        "",
        "Mean planning wall time per run (the planner's own steps, no sensing or simulation), "
        "planner alone, from the runs above.",
        "",
        *_table(head, rows),
        "",
    ]


def markdown(r: Reproduction, s: Summaries, claims: Sequence[Claim], how: str) -> str:
    """The whole report."""
    z = r.sizes
    head = [
        "# The seed paper's experiments, reproduced",
        "",
        '"Robot Path Planning Model Based on Improved A* Algorithm" ran its experiments in '
        "MATLAB R2019b; this report reruns each on Aisle and sets the paper's figures beside "
        f"Aisle's. {how} Sizes: {z.pairs} random pairs per Table II map, {z.random_maps} random "
        f"stand-ins, {z.trap_seeds} seeds per trap.",
        "",
    ]
    if r.errors:
        head += ["Runs that failed:", "", *(f"- {e}" for e in r.errors), ""]
    sections = [_claims(claims), _exp1(r), _turns(r), _times(r), _arrival(r, s), _traps(r, s),
                _local_times(r, s)]  # fmt: skip
    return "\n".join(head + [line for sec in sections for line in sec])
