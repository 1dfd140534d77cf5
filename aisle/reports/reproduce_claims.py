"""Each claim of the seed paper judged on the reproduction's figures, with one line why."""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass

from aisle.reports.reproduce_summary import Summaries
from runner.reproduce.experiments import TABLE2_MAPS, Reproduction
from runner.reproduce.global_runs import IMPROVED, ORIGINAL

#: The field planners the timing claims compare, as the paper's Fig. 12 names them.
FIELDS: tuple[str, ...] = ("apf", "apf-improved", "apf-sa", "apf-improved-sa")
FULL_STACK = "apf-improved-sa-vtp"


class Verdict(enum.Enum):
    """What the reproduction says of a claim."""

    REPRODUCED = "reproduced"
    NOT_REPRODUCED = "not reproduced"
    NOT_TESTABLE = "not testable"


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, where it makes it, the verdict and why."""

    claim: str
    source: str
    verdict: Verdict
    why: str


def _judged(ok: bool) -> Verdict:
    """Reproduced when the figures agree with the claim."""
    return Verdict.REPRODUCED if ok else Verdict.NOT_REPRODUCED


def _unless(verdict: Verdict, reason: str) -> str:
    """A reason the claim fails, said only when it does."""
    return reason if verdict is Verdict.NOT_REPRODUCED else ""


def _slash(values: list[float] | list[int], spec: str = "d") -> str:
    """Figures per pair or map, as the paper lists them: ``a / b / c``."""
    return " / ".join(format(v, spec) for v in values)


def _global_claims(r: Reproduction) -> list[Claim]:
    """Experiment 1: lengths, turns, iterations, time, CPU and memory."""
    orig = [p.plans[ORIGINAL] for p in r.exp1]
    best = [p.plans[IMPROVED] for p in r.exp1]
    shorter = [o.length_m - b.length_m for o, b in zip(orig, best, strict=True)]
    never_longer = all(d > -1e-6 for d in shorter) and r.turns.pairs_longer(IMPROVED, ORIGINAL) == 0
    pairs = 4 * r.turns.maps
    t_orig, t_best = r.turns.total(ORIGINAL), r.turns.total(IMPROVED)
    more = r.turns.pairs_with_more_turns(IMPROVED, ORIGINAL)
    exp_o, exp_b = [f.expansions for f in orig], [f.expansions for f in best]
    last = r.times[-1]
    ms_o, ms_b = last.solve_s[ORIGINAL] * 1e3, last.solve_s[IMPROVED] * 1e3
    per_pair = _judged(all(b.turns < o.turns for o, b in zip(orig, best, strict=True)))
    fewer = _judged(sum(exp_b) < sum(exp_o))
    faster = _judged(ms_b < ms_o)
    greedy = ": Manhattan's overestimate makes the original greedy, so it expands fewer nodes"
    return [
        Claim(
            "Improved A* finds shorter paths than the original A*",
            "Table I, conclusion: 59.56/42.49/53.15/53.32 -> 56.39/40.83/50.56/50.83 m",
            _judged(never_longer and any(d > 1e-6 for d in shorter)),
            f"never longer; shorter on {sum(d > 1e-6 for d in shorter)} of 4 stand-in pairs "
            f"(by up to {max(shorter):.2f} m) and longer on none of {pairs} random pairs: "
            "improved A* is optimal, Manhattan overestimates on the 8-grid",
        ),
        Claim(
            "Improved A* turns less on each of the four pairs",
            "Fig. 7: 13/8/16/8 -> 8/5/9/5 turns",
            per_pair,
            f"turns {_slash([o.turns for o in orig])} -> {_slash([b.turns for b in best])} "
            "on the stand-in" + _unless(per_pair, ": per pair it goes either way"),
        ),
        Claim(
            "Improved A* turns less overall",
            "Figs. 7-8, conclusion",
            _judged(t_best < t_orig),
            f"{t_orig} -> {t_best} turns ({100 * (t_best - t_orig) / max(t_orig, 1):+.1f} %) "
            f"over {pairs} pairs on {r.turns.maps} random stand-ins, but more turns on {more} "
            "pairs: far smaller than the paper's 40 %",
        ),
        Claim(
            "Improved A* converges in fewer iterations",
            "Fig. 9: about 180-210 -> 85-100 iterations",
            fewer,
            f"expansions {_slash(exp_o)} -> {_slash(exp_b)}" + _unless(fewer, greedy),
        ),
        Claim(
            "Improved A* plans faster than the original A*",
            "Table I: 2.37-2.44 s -> 1.73-1.78 s (MATLAB)",
            faster,
            f"{ms_o:.2f} ms -> {ms_b:.2f} ms for {last.runs} plans of the four pairs (the "
            "searches alone)" + _unless(faster, "; the greedier original expands fewer nodes"),
        ),
        Claim(
            "Improved A* uses less CPU and memory",
            "Table III: 27-38 % -> 12-19 % CPU, 26-37 % -> 14-18 % memory",
            Verdict.NOT_TESTABLE,
            "shares of an unstated budget; a search on these maps takes microseconds and "
            "kilobytes here",
        ),
    ]


def _mean_wall(s: Summaries, planner: str) -> float | None:
    """Mean planning wall time per run over the Table II maps (ms), planner alone."""
    return s.mean_over_maps(planner, "wall_ms")


def _timing_claims(s: Summaries) -> list[Claim]:
    """Fig. 12: the field variants' planning times."""
    walls = {p: _mean_wall(s, p) for p in FIELDS}
    if any(v is None for v in walls.values()):
        why = "not every field variant was run"
        return [
            Claim("Exponential repulsion plans faster", "Fig. 12a", Verdict.NOT_TESTABLE, why),
            Claim("Improved APF + SA plans fastest", "Fig. 12b", Verdict.NOT_TESTABLE, why),
        ]
    w = {p: float(v) for p, v in walls.items() if v is not None}
    listed = ", ".join(f"{p} {w[p]:.1f} ms" for p in FIELDS)
    fastest = _judged(min(w, key=lambda p: w[p]) == "apf-improved-sa")
    extra = (
        "annealing is extra work done only in minima, so it cannot make a run plan faster "
        "than the same field without it; "
    )
    return [
        Claim(
            "Exponential repulsion plans faster than classic APF",
            "Fig. 12a: 0.38-0.47 s -> 0.27-0.36 s",
            _judged(w["apf-improved"] < w["apf"]),
            f"mean planning time per run on the Table II maps: {listed}",
        ),
        Claim(
            "Improved APF + SA plans fastest of the four",
            "Fig. 12b: 0.11-0.17 s, under APF + SA's 0.21-0.28 s",
            fastest,
            _unless(fastest, extra) + "all are 10-100x under MATLAB's times",
        ),
    ]


def _rate(summary: object) -> float | None:
    """A summary's arrival rate, or None when it did not run."""
    return getattr(summary, "arrival_rate", None)


def _trap_claims(s: Summaries) -> list[Claim]:
    """Figs. 14-15: the single and multi-obstacle minima."""
    single = {p: s.trap("trap_single", p) for p in ("apf", "apf-improved", "apf-sa",
                                                    "apf-improved-sa")}  # fmt: skip
    multi = {p: s.trap("trap_multi", p) for p in ("apf-improved-sa", FULL_STACK)}
    out = []
    if single["apf"] and single["apf-improved"]:
        rates = [single["apf"].arrival_rate, single["apf-improved"].arrival_rate]
        out.append(Claim(
            "A single obstacle traps classic and improved APF", "Fig. 14a-b",
            _judged(max(rates) == 0.0),
            f"arrived in {_slash([100 * x for x in rates], '.0f')} % of runs on trap_single",
        ))  # fmt: skip
    sa, isa = single["apf-sa"], single["apf-improved-sa"]
    if sa and isa:
        its = [sa.annealing_iterations, isa.annealing_iterations]
        shown = " and ".join("-" if v is None else f"{v:.1f}" for v in its)
        # "Far fewer": the paper's figures are 60 against 8; at most half is the test.
        ok = None not in its and isa.arrival_rate == 1.0 and its[1] <= 0.5 * its[0]  # type: ignore[operator]
        out.append(Claim(
            "Annealing escapes it, the improved field in far fewer iterations (at most half)",
            "Fig. 14c-d: about 60 (APF + SA) and 8 (improved APF + SA)",
            _judged(bool(ok)),
            f"{shown} iterations per escape, arrival {100 * sa.arrival_rate:.0f} and "
            f"{100 * isa.arrival_rate:.0f} % on trap_single",
        ))  # fmt: skip
    full, plain = multi[FULL_STACK], multi["apf-improved-sa"]
    if full:
        without = f", without it {100 * plain.arrival_rate:.0f} %" if plain else ""
        out.append(Claim(
            "A virtual target point escapes a multi-obstacle minimum",
            "Fig. 15: about 10 iterations",
            _judged(full.arrival_rate == 1.0),
            f"the full stack arrived in {100 * full.arrival_rate:.0f} % of runs on "
            f"trap_multi{without}",
        ))  # fmt: skip
    return out


def _table2_claims(s: Summaries) -> list[Claim]:
    """Fig. 13 and Tables IV-V: arrival, turns, running time and length on the Table II maps."""
    out = []
    rates = {p: s.mean_over_maps(p, "arrival_rate") for p in (FULL_STACK, "apf", "dwa")}
    if all(v is not None for v in rates.values()):
        r = {p: float(v) for p, v in rates.items() if v is not None}
        out.append(Claim(
            "The full stack arrives more often than APF and DWA",
            "Fig. 13: 72.3 % against 58.12 % (APF) and 55.37 % (DWA)",
            _judged(r[FULL_STACK] > max(r["apf"], r["dwa"])),
            f"{100 * r[FULL_STACK]:.1f} % against {100 * r['apf']:.1f} % and "
            f"{100 * r['dwa']:.1f} % over the three maps alone; the paper's rates are over "
            "training iterations it does not define, so only the order compares",
        ))  # fmt: skip
    turns = {p: [getattr(s.alone(m, p), "turns", None) for m in TABLE2_MAPS]
             for p in (FULL_STACK, "dwa")}  # fmt: skip
    if all(None not in v for v in turns.values()):
        mine, dwa = turns[FULL_STACK], turns["dwa"]
        less = _judged(all(a < b for a, b in zip(mine, dwa, strict=True)))  # type: ignore[operator]
        out.append(Claim(
            "The full stack's paths turn less than DWA's",
            "Table IV: 6/8/10 turns against 10/13/14",
            less,
            f"{_slash(mine, '.1f')} against {_slash(dwa, '.1f')} turns per arrived run "  # type: ignore[arg-type]
            "(driven trajectories, resampled)"
            + _unless(less, ": the field weaves where DWA's arcs do not"),
        ))  # fmt: skip
    out.append(Claim(
        "Running time and path length on the Table II maps",
        "Table V: 1.94-4.73 s, 30.4-68.2 cm",
        Verdict.NOT_TESTABLE,
        "paths of 30-68 cm cannot cross a 10 m map, and what the running time covers is "
        "not stated",
    ))  # fmt: skip
    return out


def claims(repro: Reproduction, s: Summaries) -> list[Claim]:
    """Every claim, in the paper's order."""
    sections: list[Callable[[], list[Claim]]] = [
        lambda: _global_claims(repro),
        lambda: _timing_claims(s),
        lambda: _trap_claims(s),
        lambda: _table2_claims(s),
    ]
    out = [c for section in sections for c in section()]
    out.append(Claim(
        "Smoother paths than earlier studies, and diverse ones",
        "Table VII: smoothness 0.960 (A*) and 0.966 (APF); diversity 0.875-0.967",
        Verdict.NOT_TESTABLE,
        "the compared studies' paths are not given, and a grid search returns one path; "
        f"Aisle's improved A* scores {_smooth(repro):.3f} on the stand-in's four pairs",
    ))  # fmt: skip
    return out


def _smooth(repro: Reproduction) -> float:
    """Mean smoothness of the improved A*'s four stand-in paths."""
    return sum(p.plans[IMPROVED].smoothness for p in repro.exp1) / len(repro.exp1)
