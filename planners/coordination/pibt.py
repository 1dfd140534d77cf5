"""``pibt``: Priority Inheritance with Backtracking on the roadmap, executed with held places.

Okumura et al. (IJCAI 2019, AIJ 2022) decide one step for every robot at once: in priority
order each robot takes the best free place next to it (nearest its goal in lanes, then the
next place of its improved-A* route, then straight on); a robot on the
place it wants inherits the priority and must move first, or the first robot tries its next
choice.
Priorities grow while a robot has not reached its goal, so every robot gets there on a
roadmap whose lanes all lie on cycles.

Robots drive continuously, so a step is taken only by the robots that are *ready*: within
their braking distance of the last place they are cleared to. The rest hold their places and
cannot be pushed, nor can a robot driving onto its goal's place, for its first ``arrive_s``
there: pushed off it short of the goal, it had to come back (at 100 robots on
warehouse_shift, 1776 orders an hour against 1474 when it could be pushed). A robot never
turns back into a place it is leaving: a robot pushed aside keeps to the place it was pushed
into (turning back while it turned on the spot undid the push, and the two robots stood each
wanting the other's place). The one exception is a robot cleared into a person's way, which
may turn back out of it. A robot is cleared into a place only once that place is free (see
:mod:`planners.coordination.holds`) and a push never closes a cycle (no rotations), so a
clearance never waits on a ring of clearances: robots on the roadmap cannot meet. That does
not make waiting cycle-free: two robots that each want the other's place while every way
round is taken both stay, until priorities or their neighbours change. The wait-for graph
(:mod:`planners.coordination.waitfor`) reports such standoffs, and on warehouse_shift some
are still open when an episode ends. Dead ends (places beyond a lane on no cycle, where
PIBT's guarantee fails) are entered by one robot at a time.

Diagonal lanes cut the staircase a rectilinear roadmap makes of open floor, but a robot on
one passes closer than two radii to the places at its corners: it holds them while it
crosses, and takes a diagonal only in free flow, where holding them costs nobody a place.
On a sparse floor (under 3 robots per 100 places) free corners are enough: a diffbot turns
on the spot at every step of a staircase, and on warehouse_shift 25 robots served 17 %
more orders so; at 75 and 100 robots the held corners cost more than the turns saved.
A robot at a station off every place holds the places its body reaches into in the same
way, and pushes the robots on them aside. No robot steps into the way of a person or
forklift, and those standing where they would stop one plan first: a mover walks its route
and gives way to robots, so a robot in its way that waited for it to pass would wait for
good.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from planners.coordination import kernels, pibt_search
from planners.coordination.base import CoordinationStep, FleetView
from planners.coordination.holds import FREE, Holds
from planners.coordination.kernels import mover_bubbles
from planners.coordination.pibt_search import pibt_step
from planners.registry import make_planner
from worlds.errors import AisleError
from worlds.roadmap import ON_PLACE, Roadmap, dead_ends

#: Sorts after every reachable distance.
_FAR = 1 << 30
#: A place near a mover's way (within ``mover_gap``), and one a robot on it would stop
#: the mover walking on: within this surface gap (m) of its path ahead.
NEAR_WAY, IN_WAY = 1, 2
BLOCK_GAP = 0.1
#: Points along a mover's next ``mover_ahead`` m it is checked at.
MOVER_SAMPLES = 4


@dataclass(frozen=True)
class PibtParams:
    """When a robot asks for its next place and when it lets a place behind it go."""

    #: A robot is ready for its next place within its braking distance plus this (m) of
    #: the last place it is cleared to.
    ready_margin: float = 0.7
    #: A place behind a robot is freed once a robot entering it would keep this surface
    #: gap (m) to it.
    release_gap: float = 0.05
    #: The global planner that gives each robot its preferred route over places.
    route_planner: str = "astar-improved"
    #: Robots may also take the diagonal lanes between places, holding the two places
    #: beside each while they cross; off, they keep to the four straight lanes. A
    #: diagonal is taken only in free flow: into a free place, with no other robot
    #: within ``diagonal_quiet`` lattice steps of it, unless the fleet is sparse (fewer
    #: robots on the floor than this share of the places), when free corners suffice.
    diagonal: bool = True
    diagonal_quiet: int = 1
    diagonal_sparse: float = 0.03
    #: Places within this surface gap (m) of a person or forklift, or of where it will be
    #: after walking on ``mover_ahead`` (m), are left to it: robots take them last and
    #: leave them when they can (a mover gives way to robots, so robots clear its way).
    mover_gap: float = 0.5
    mover_ahead: float = 1.5
    #: A robot driving onto its goal's place is not pushed off it for this long (s) from
    #: when it is ready there; one still short of its goal after that may be pushed again.
    arrive_s: float = 3.0

    def __post_init__(self) -> None:
        """Refuse values that make no rule, naming the field."""
        for name in (
            "ready_margin",
            "release_gap",
            "mover_gap",
            "mover_ahead",
            "diagonal_sparse",
            "arrive_s",
        ):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"PibtParams.{name} must be a number >= 0, got {v!r}")
        if not (isinstance(self.diagonal_quiet, int) and self.diagonal_quiet >= 0):
            raise ValueError(
                f"PibtParams.diagonal_quiet must be a whole number >= 0, got "
                f"{self.diagonal_quiet!r}"
            )


class EmptyRoadmapError(AisleError):
    """PIBT was asked for on a floor without a single place for a robot."""


class PibtCoordinator:
    """PIBT over the roadmap for one episode's robots."""

    name = "pibt"

    def __init__(
        self, roadmap: Roadmap, rng: np.random.Generator, params: PibtParams | None = None
    ) -> None:
        """The roadmap robots move on; ``rng`` breaks ties between equal priorities."""
        if roadmap.size == 0:
            raise EmptyRoadmapError(
                "coordination: pibt: the floor has no place a robot fits on (aisles narrower "
                "than two robot radii plus 0.3 m); use right-of-way or none"
            )
        self.roadmap = roadmap
        self.params = params or PibtParams()
        self.rng = rng
        self.zone = dead_ends(roadmap.neighbours)
        self._planner = make_planner(
            self.params.route_planner, connectivity=8 if self.params.diagonal else 4
        )
        self._lattice = roadmap.lattice_grid()
        # A place's lanes by slot: the four straight ones, then the diagonal ones, each with
        # the places at its corners (-1: none; none at all for a straight lane).
        nb, corners = roadmap.neighbours, np.full((roadmap.size, 4, 2), -1, dtype=np.int64)
        if self.params.diagonal:
            nb = np.hstack([nb, roadmap.diagonals])
            corners = np.concatenate([corners, roadmap.corners], axis=1)
        self._nb = np.ascontiguousarray(nb, dtype=np.int64)
        self._corner_places = np.ascontiguousarray(corners, dtype=np.int64)
        self._has_corners = (corners >= 0).any(axis=2) & (nb >= 0)
        self._neighbours: list[list[int]] = self._nb.tolist()
        self._corners: list[dict[int, tuple[int, ...]]] = [
            {int(v): tuple(int(c) for c in cs if c >= 0)
             for v, cs, on in zip(row, crow, has, strict=True) if on}
            for row, crow, has in zip(self._nb, corners, self._has_corners, strict=True)
        ]  # fmt: skip
        #: Each diagonal lane's surroundings, lane u * slots + k at
        #: ``_around[_around_at[lane]:_around_at[lane + 1]]``: the places within
        #: ``diagonal_quiet`` lattice steps of it, which must be clear of other robots.
        around = [
            self._surroundings(u, int(self._nb[u, k])) if self._has_corners[u, k] else []
            for u in range(roadmap.size)
            for k in range(self._nb.shape[1])
        ]
        self._around_at = np.zeros(len(around) + 1, dtype=np.int64)
        np.cumsum([len(a) for a in around], out=self._around_at[1:])
        self._around = np.array(list(itertools.chain.from_iterable(around)), dtype=np.int64)
        #: Lanes to go from every place, one row per goal place (see :meth:`_distances`).
        self._row_of: dict[int, int] = {}
        self._table = np.zeros((0, roadmap.size), dtype=np.int64)
        self._zones = int(self.zone.max(initial=-1)) + 1
        self._goal_cache: dict[tuple[float, float], int] = {}
        self._beside_cache: dict[tuple[float, float, float], list[int]] = {}
        # Distances to every station's place now, as set-up, so no tick waits for them.
        for place in roadmap.station_places.values():
            self._distances(place)

    # ----------------------------------------------------------------- episode
    def warm_up(self) -> None:
        """Load the compiled loops now, so the first tick does not."""
        kernels.warm_up()
        pibt_search.warm_up()

    def reset(self, view: FleetView) -> None:
        """Each robot on the floor holds the free place nearest it."""
        n = view.count
        self.holds = Holds(self.roadmap, n)
        self.tie = self.rng.random(n)
        self.goal_place = np.full(n, -1, dtype=np.int64)
        #: Each robot's goal's row of the distance table (0 while it has no goal).
        self._dist_row = np.zeros(n, dtype=np.int64)
        self.since = np.zeros(n)
        self.heading = np.full(n, -1, dtype=np.int64)
        self.routes: list[dict[int, int]] = [{} for _ in range(n)]
        on = np.nonzero(view.on_floor)[0]
        for i, place in zip(on, self.roadmap.nearest_free(view.xy[on]), strict=True):
            if place >= 0:
                self.holds.grant(int(i), int(place))
        self._given = np.full(n, -1, dtype=np.int64)
        self._arriving_since = np.full(n, np.inf)
        self._known = np.zeros(n, dtype=bool)
        self._goals = np.full((n, 2), np.nan)
        #: The places beside each robot's goal (see :meth:`_beside`).
        self._beside_of: list[list[int]] = [[] for _ in range(n)]
        self._has_beside = np.zeros(n, dtype=bool)
        self._beside_rows = np.full((n, 1), -1, dtype=np.int64)
        self._clear = view.radius + float(view.radius.max(initial=0.0)) + self.params.release_gap

    # ----------------------------------------------------------------- one tick
    def step(self, view: FleetView) -> CoordinationStep:
        """Release places behind, let the ready robots take one PIBT step, clear them."""
        holds = self.holds
        for i in np.nonzero(~view.on_floor & (holds.counts > 0))[0]:
            holds.release_all(int(i))
        behind = np.nonzero(view.on_floor & (holds.counts > 1))[0]
        holds.release_behind_many(behind, view.xy[behind], self._clear[behind])
        for i in [k for k, side in enumerate(holds.side) if side]:
            holds.release_side(i, view.xy[i], float(self._clear[i]))
        self._update_goals(view)
        target = holds.targets.copy()
        ready = self._ready(view, target)
        self._plan(view, target, ready)
        return self._execute(view, target, ready)

    def _update_goals(self, view: FleetView) -> None:
        """Each robot's goal place; a new goal restarts its priority and its route."""
        known = np.isfinite(view.goals).all(axis=1)
        same = (known == self._known) & (~known | (view.goals == self._goals).all(axis=1))
        self._known, self._goals = known, view.goals.copy()
        for i in np.nonzero(~same)[0]:
            place = self._goal_for(view.goals[i]) if known[i] else -1
            if place != self.goal_place[i]:
                self.goal_place[i] = place
                self._dist_row[i] = self._distances(place) if place >= 0 else 0
                self.since[i] = view.time
                self.routes[i] = {}
            beside = self._beside_of[i] = self._beside(int(i), view)
            self._has_beside[i] = bool(beside)
            if len(beside) > self._beside_rows.shape[1]:
                grown = np.full((view.count, len(beside)), -1, dtype=np.int64)
                grown[:, : self._beside_rows.shape[1]] = self._beside_rows
                self._beside_rows = grown
            self._beside_rows[i] = -1
            self._beside_rows[i, : len(beside)] = beside

    def _distances(self, goal: int) -> int:
        """The row of the distance table that holds the straight lanes from every place to
        ``goal`` (see Roadmap.distances; :data:`_FAR` where unreachable). A diagonal move
        that closes on the goal along both axes gains two; moves are ranked by whole lanes,
        not metres, so equally good moves tie and the free one is taken (ranked by metres, a
        dense fleet pushed robots where a free place was as good: 2040 against 3804 orders
        an hour on the roadmap alone at 100 robots on warehouse_shift)."""
        row = self._row_of.get(goal)
        if row is None:
            row = self._row_of[goal] = len(self._row_of)
            if row == len(self._table):
                grown = np.zeros((max(16, 2 * row), self.roadmap.size), dtype=np.int64)
                grown[:row] = self._table[:row]
                self._table = grown
            d = self.roadmap.distances(goal)
            self._table[row] = np.where(d >= 0, d, _FAR)
        return row

    def _goal_for(self, xy: np.ndarray) -> int:
        """The place nearest a goal point (cached: goals are mostly stations)."""
        key = (round(float(xy[0]), 3), round(float(xy[1]), 3))
        got = self._goal_cache.get(key)
        if got is None:
            got = self.roadmap.nearest(xy)
            self._goal_cache[key] = got
        return got

    def _ready(self, view: FleetView, target: np.ndarray) -> np.ndarray:
        """(N,) robots within braking distance plus the margin of their target."""
        c = self.roadmap.centres[np.maximum(target, 0)]
        d = np.hypot(view.xy[:, 0] - c[:, 0], view.xy[:, 1] - c[:, 1])
        brake = view.speed**2 / (2.0 * np.maximum(view.accel, 1e-9))
        return view.active & view.on_floor & (target >= 0) & (d <= brake + self.params.ready_margin)

    # ----------------------------------------------------------------- PIBT
    def _plan(self, view: FleetView, target: np.ndarray, ready: np.ndarray) -> None:
        """One PIBT step for the ready robots (:func:`~planners.coordination.pibt_search.
        pibt_step`); the others stay where they are cleared to.

        In priority order each robot takes its best place (nearest its goal in lanes, free
        ones first, the next place of its route, straight on, then staying), pushing the
        robot on it first; a robot keeps to the place it was cleared into unless it stands
        in a mover's way and turns back along its one lane to a place less in the way; a
        diagonal needs free corners and free flow; a dead end takes one robot at a time. A
        robot at its goal stays and pushes the robots off the places beside it that it
        must hold to drive onto a station off the roadmap."""
        n = view.count
        holds = self.holds
        self._next = np.full(n, -1, dtype=np.int64)
        self._want = np.full(n, -1, dtype=np.int64)
        self._reserved = np.full(self.roadmap.size, FREE, dtype=np.int64)
        self._bubble = self._mover_bubbles(view)
        in_way = (self._bubble[np.maximum(target, 0)] == IN_WAY) & (target >= 0)
        # A robot driving onto its goal place is not pushed off it: it is about to arrive
        # and take its next goal. One already there (or one that must hold places beside
        # its station first) may be pushed, and one in a mover's way clears it; so may one
        # that has not arrived within ``arrive_s`` (held up, it would hold others up).
        arriving = ready & (self.goal_place >= 0) & (self.goal_place == target)
        arriving &= ~in_way & ~self._has_beside
        arriving &= np.hypot(*(view.xy - view.goals).T) > ON_PLACE
        self._arriving_since = np.where(
            arriving, np.minimum(self._arriving_since, view.time), np.inf
        )
        arriving &= view.time - self._arriving_since <= self.params.arrive_s
        still = np.nonzero((target >= 0) & (~ready | arriving))[0]
        self._next[still] = target[still]
        self._reserved[target[still]] = still
        heading_on = (self.goal_place >= 0) & (self.goal_place != target)
        moving = ready & (heading_on | in_way)
        priority = np.where(view.busy, view.time - self.since, -1e9) + self.tie
        # Robots in a person's or forklift's way clear it first, pushing others aside.
        priority = np.where(in_way, priority + 1e12, priority)
        at_goal = ready & (self.goal_place >= 0) & (self.goal_place == target)
        order = np.nonzero(moving | (at_goal & self._has_beside))[0]
        order = order[np.argsort(-priority[order], kind="stable")]
        route_next = np.full(n, -1, dtype=np.int64)
        back = np.full(n, -1, dtype=np.int64)
        routes, tgt, goal_place = self.routes, target.tolist(), self.goal_place.tolist()
        for a in np.nonzero(moving & (self.goal_place >= 0))[0].tolist():
            u = tgt[a]
            got = routes[a].get(u)
            route_next[a] = self._route(a, u, goal_place[a]).get(u, -1) if got is None else got
        for a in np.nonzero(holds.counts == 2)[0].tolist():
            back[a] = holds.held[a][0]
        sparse = int(view.on_floor.sum()) < self.params.diagonal_sparse * self.roadmap.size
        pibt_step(
            order, moving, target, self.goal_place, self._dist_row, self._table, route_next,
            self.heading, back, self._nb, self._corner_places, self._has_corners,
            self._around, self._around_at, holds.holder, self._bubble, self.zone,
            self._zone_owners(), self._beside_rows, sparse, self._next, self._want,
            self._reserved,
        )  # fmt: skip
        rest = np.nonzero(ready & (self._next < 0))[0]
        self._next[rest] = target[rest]
        self._reserved[target[rest]] = rest

    def _mover_bubbles(self, view: FleetView) -> np.ndarray:
        """(P,) how far each place is in the way of people and forklifts this tick:
        :data:`IN_WAY` where a robot would stop a mover walking on, :data:`NEAR_WAY` within
        ``mover_gap`` of one, 0 elsewhere."""
        rm = self.roadmap
        if len(view.movers) == 0 or rm.size == 0:
            return np.zeros(rm.size, dtype=np.int64)
        return mover_bubbles(
            np.ascontiguousarray(view.movers, dtype=float), rm.xs, rm.ys, rm.ids, rm.centres,
            float(view.radius.max(initial=0.0)), self.params.mover_gap, BLOCK_GAP,
            self.params.mover_ahead, MOVER_SAMPLES, rm.size,
        )  # fmt: skip

    def _zone_owners(self) -> np.ndarray:
        """(Z,) the robot in each dead end (FREE: none, -2: more than one)."""
        owners = np.full(self._zones, FREE, dtype=np.int64)
        holder = self.holds.holder
        for p in np.nonzero((holder != FREE) & (self.zone >= 0))[0].tolist():
            z, i = int(self.zone[p]), int(holder[p])
            owners[z] = i if owners[z] in (FREE, i) else -2
        return owners

    def _surroundings(self, u: int, v: int) -> list[int]:
        """The places within ``diagonal_quiet`` lattice steps of the lane from u to v."""
        q = self.params.diagonal_quiet
        cu, cv = self.roadmap.cells[u], self.roadmap.cells[v]
        i0, i1 = min(cu[0], cv[0]) - q, max(cu[0], cv[0]) + q + 1
        j0, j1 = min(cu[1], cv[1]) - q, max(cu[1], cv[1]) + q + 1
        ids = self.roadmap.ids[max(j0, 0) : j1, max(i0, 0) : i1].ravel()
        return ids[ids >= 0].tolist()

    def _route(self, a: int, u: int, goal: int) -> dict[int, int]:
        """Robot ``a``'s improved-A* route over the roadmap as place -> next place,
        planned again when ``a`` stands off it."""
        route = self.routes[a]
        if u in route or u == goal:
            return route
        cu, cg = self.roadmap.cells[u], self.roadmap.cells[goal]
        result = self._planner.plan(
            self._lattice, (int(cu[0]), int(cu[1])), (int(cg[0]), int(cg[1]))
        )
        route = {}
        if result.ok:
            cells = np.asarray(result.cells, dtype=np.int64)
            places = self.roadmap.ids[cells[:, 1], cells[:, 0]].tolist()
            route = dict(itertools.pairwise(places))
        self.routes[a] = route
        return route

    # ----------------------------------------------------------------- execution
    def _execute(self, view: FleetView, target: np.ndarray, ready: np.ndarray) -> CoordinationStep:
        """Clear each ready robot into its next place once that is free; say whom the
        others wait for; hand out corridors that changed."""
        n, holds = view.count, self.holds
        step = CoordinationStep.free(n)
        step.routed = True
        waiting = np.zeros(n, dtype=bool)
        nxt, tgt, goal_place = self._next.tolist(), target.tolist(), self.goal_place.tolist()
        holder = holds.holder
        # A robot that stays on its goal place (or without a goal), with nothing beside it
        # to hold, has nothing to do or to wait for.
        no_goal = (self.goal_place < 0) | (self.goal_place == target)
        at_rest = (self._next == target) & no_goal & ~self._has_beside
        for a in np.nonzero(ready & ~at_rest)[0].tolist():
            v, u = nxt[a], tgt[a]
            if v != u:
                corners = self._corners[u].get(v, ())
                h = holder[v]
                if h == FREE and all(holder[c] == FREE for c in corners):
                    holds.grant(a, v)
                    for c in corners:
                        holds.grant_side(a, c)
                    self.heading[a] = self._neighbours[u].index(v)
                    continue
                if h == a:
                    holds.turn_back(a, v)
                    self.heading[a] = self._neighbours[u].index(v)
                    continue
            at_goal = goal_place[a] < 0 or goal_place[a] == u
            if at_goal and self._clear_beside(a, view):
                continue
            waiting[a] = True
            if at_goal:
                step.waits_for[a] = self._stuck_beside
                continue
            want = v if v != u else int(self._want[a])
            if want >= 0 and not (v == u and self._bubble[want]):
                step.waits_for[a] = self._blocker(a, u, want)
        step.waiting = waiting
        step.corridors = self._corridors(view)
        return step

    def _beside(self, a: int, view: FleetView) -> list[int]:
        """The places, other than its own, that robot ``a`` would touch a robot on while it
        stands at its goal: none for a goal on a place's centre, the neighbours it reaches
        into for a station off the roadmap."""
        g = view.goals[a]
        if self.goal_place[a] < 0 or not np.all(np.isfinite(g)):
            return []
        key = (round(float(g[0]), 3), round(float(g[1]), 3), round(float(self._clear[a]), 3))
        got = self._beside_cache.get(key)
        if got is None:
            c = self.roadmap.centres
            d = np.hypot(c[:, 0] - g[0], c[:, 1] - g[1])
            near = np.nonzero(d < self._clear[a])[0]
            got = self._beside_cache[key] = [int(p) for p in near if p != self.goal_place[a]]
        return got

    def _clear_beside(self, a: int, view: FleetView) -> bool:
        """Robot ``a`` on its goal place may drive off it to its goal: it holds every place
        beside the goal, taking the free ones now; False (it waits, and says for whom)
        while another robot holds one."""
        if not self._beside_of[a]:
            return True
        holder = self.holds.holder
        beside = [p for p in self._beside_of[a] if holder[p] != a]
        taken = [int(holder[p]) for p in beside if holder[p] != FREE]
        if taken:
            self._stuck_beside = taken[0]
            return False
        for p in beside:
            self.holds.grant_side(a, p)
        return True

    def _blocker(self, a: int, u: int, want: int) -> int:
        """The robot that keeps ``a`` out of the place it wants: its holder, else the robot
        it is promised to."""
        h = int(self.holds.holder[want])
        if h not in (FREE, a):
            return h
        r = int(self._reserved[want])
        return r if r != a else FREE

    def _corridors(self, view: FleetView) -> dict[int, np.ndarray]:
        """A corridor for each robot whose clearance changed since the last one given."""
        out: dict[int, np.ndarray] = {}
        rev = self.holds.revision
        for i in np.nonzero(rev != self._given)[0]:
            if not self.holds.held[i]:
                continue
            t = self.holds.target(int(i))
            g = view.goals[i]
            off = t == self.goal_place[i] and np.all(np.isfinite(g))
            off = off and float(np.hypot(*(self.roadmap.centres[t] - g))) > 1e-6
            off = off and all(self.holds.holder[p] == i for p in self._beside_of[i])
            out[i] = self.holds.corridor(int(i), view.xy[i], g if off else None)
            self._given[i] = rev[i]
        return out
