"""Lifelong orders in the fleet environment: released by sim time, given to the nearest idle
robot, picked and dropped, idle robots parked on free stations, the shift's end."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import analysis
from planners.dispatch import DistanceFields
from planners.orders import order_generator, order_stream
from planners.outcomes import FLEET_EVENT, EventKind, Outcome
from runner.env import FleetEnv
from runner.env.state import WORK_KINDS
from runner.env.work import DISPATCH_MARGIN
from runner.episode import EpisodeOptions, run_episode
from runner.policy.stack import PlannerStack, StackOptions, robot_generators
from runner.scenarios import load
from worlds.scenario import OrderSpec, Pose2D, RobotConfig, Scenario, Station
from worlds.world import World, build_world

#: Park stations in the free strip west of the shelves (warehouse_small has one, far east).
WEST_PARKS = (Station("park_w1", "park", (2.0, 12.5)), Station("park_w2", "park", (2.0, 3.5)))


@pytest.fixture(scope="module")
def small() -> World:
    return load("warehouse_small")


def _robots(n: int) -> tuple[RobotConfig, ...]:
    """``n`` diffbots without tasks of their own, in a column on the west side."""
    return tuple(
        RobotConfig(f"r{i}", "diffbot", Pose2D(2.0, 6.0 + 1.5 * i, 0.0), ()) for i in range(n)
    )


def _lifelong(
    small: World,
    orders: OrderSpec,
    *,
    robots: int = 3,
    on_done: str = "park",
    max_time: float = 60.0,
    parks: tuple[Station, ...] = WEST_PARKS,
    own_parks: bool = True,
) -> World:
    """warehouse_small with ``robots`` robots of no tasks, no people, ``orders`` and the
    extra park stations (``own_parks`` off: its own park_1 taken away)."""
    sc: Scenario = small.scenario
    stations = tuple(s for s in sc.stations if own_parks or s.kind != "park")
    sc = replace(
        sc,
        robots=_robots(robots),
        moving=(),
        stations=stations + parks,
        orders=orders,
        episode=replace(sc.episode, on_done=on_done, max_time=max_time),
    )
    return build_world(sc)


def _steer(o: dict[str, np.ndarray]) -> tuple[float, float]:
    """Head straight for the goal (stand still on it)."""
    x, y, yaw = o["pose"]
    gx, gy = o["goal"]
    if math.hypot(gx - x, gy - y) < 0.05:
        return (0.0, 0.0)
    err = math.remainder(math.atan2(gy - y, gx - x) - yaw, math.tau)
    return (0.8 if abs(err) < 0.3 else 0.0, 2.0 * err)


def _events(env: FleetEnv, kind: str) -> list:
    return [e for s in env.states for e in s.events if e.kind == kind]


@dataclass
class Shift:
    """A lifelong run of warehouse_small under the planner stack, watched tick by tick."""

    env: FleetEnv
    world: World
    infos: list[dict] = field(default_factory=list)
    #: (time, robot, park station, other robots' positions) when a park task was given.
    parked: list[tuple[float, str, str, list[tuple[str, float, float]]]] = field(
        default_factory=list
    )
    heading: list[dict[str, str]] = field(default_factory=list)
    truncations: dict[str, bool] = field(default_factory=dict)
    terminations: dict[str, bool] = field(default_factory=dict)


@pytest.fixture(scope="module")
def shift(small) -> Shift:
    world = _lifelong(small, OrderSpec(rate_per_hour=500.0), max_time=60.0)
    env = FleetEnv(world, "planar")
    stack = PlannerStack(env, StackOptions(), robot_generators(world.scenario.seed, 3))
    obs, infos = env.reset()
    run = Shift(env, world)
    work = {rid: "" for rid in env.possible_agents}
    while env.agents:
        run.infos.append(infos)
        for rid, info in infos.items():
            s = env.state_of(rid)
            if info["work"] == "park" and work[rid] != "park":
                others = [(o.id, o.pose.x, o.pose.y) for o in env.states if o.id != rid]
                run.parked.append((env.time, rid, s.task.name, others))
            work[rid] = info["work"]
        run.heading.append({s.id: s.task.name for s in env.states if s.active and s.work == "park"})
        decision = stack.act(obs, infos)
        for rid in decision.give_up:
            env.retire(rid)
        obs, _, run.terminations, run.truncations, infos = env.step(decision.actions)
    return run


def test_orders_are_released_assigned_picked_and_done_in_that_order(shift):
    env = shift.env
    book = env.orders
    assert len(book.completed) >= 3
    released = {e.detail["order"]: e for e in env.fleet_events}
    assert all(e.kind == EventKind.ORDER_RELEASED for e in env.fleet_events)
    assert all(e.robot == FLEET_EVENT for e in env.fleet_events)
    assert set(released) == {r.id for r in book.released}
    for rec in book.completed:
        robot = env.state_of(rec.robot)
        times = {
            e.kind: e.time
            for e in robot.events
            if e.detail.get("order") == rec.id and e.kind.startswith("order_")
        }
        assert (
            released[rec.id].time
            <= times[EventKind.ORDER_ASSIGNED]
            <= times[EventKind.ORDER_PICKED]
            <= times[EventKind.ORDER_DONE]
        )
        assert rec.order.released_s == pytest.approx(released[rec.id].time, abs=env.dt)
        done = next(e for e in robot.events if e.kind == EventKind.ORDER_DONE
                    and e.detail["order"] == rec.id)  # fmt: skip
        assert done.detail["service_s"] == pytest.approx(rec.done_s - rec.order.released_s)
        assert done.detail["drop"] == rec.order.drop
        assert math.dist(done.position, env.world.scenario.station(rec.order.drop).position) < 0.2


def test_the_release_event_says_the_order_and_stands_at_its_pick(shift):
    sc = shift.env.world.scenario
    for e in shift.env.fleet_events:
        rec = shift.env.orders.records[e.detail["order"]]
        assert e.detail == {"order": rec.id, "pick": rec.order.pick, "drop": rec.order.drop}
        assert e.position == sc.station(rec.order.pick).position


def test_no_robot_is_idle_while_it_holds_an_order(shift):
    for infos in shift.infos:
        for info in infos.values():
            assert info["work"] in WORK_KINDS and info["work"] != "task"
            assert (info["work"] == "order") == (info["order"] != "")


def test_an_order_waits_only_while_every_robot_is_busy(shift):
    env = shift.env
    for rec in env.orders.released:
        if rec.assignments:
            assigned = [e for e in _events(env, EventKind.ORDER_ASSIGNED)
                        if e.detail["order"] == rec.id]  # fmt: skip
            wait = assigned[0].time - rec.order.released_s
            if wait > env.dt:
                tick = math.ceil(rec.order.released_s / env.dt - 1e-9)
                assert all(i["work"] == "order" for i in shift.infos[tick].values())


def test_idle_robots_head_for_distinct_free_park_stations(shift):
    assert shift.parked, "no robot was sent to park"
    parks = {s.name for s in shift.env.world.scenario.stations if s.kind == "park"}
    for heading in shift.heading:
        assert len(set(heading.values())) == len(heading)
    sc = shift.env.world.scenario
    for _, _, station, others in shift.parked:
        assert station in parks
        x, y = sc.station(station).position
        assert all(math.hypot(ox - x, oy - y) >= 0.6 for _, ox, oy in others)


def test_the_shift_ends_every_robot_still_on_it_at_the_limit(shift):
    env = shift.env
    assert env.time == pytest.approx(60.0)
    assert not env.agents
    assert all(s.outcome is Outcome.SHIFT_END for s in env.states)  # none collided
    assert all(s.end_time == pytest.approx(60.0) for s in env.states)
    for s in env.states:
        ends = [e for e in s.events if e.kind == EventKind.SHIFT_END]
        assert len(ends) == 1 and ends[0].time == pytest.approx(60.0)
        assert not any(e.kind == EventKind.TIMEOUT for e in s.events)
    assert all(shift.truncations.values()) and not any(shift.terminations.values())


def test_count_orders_go_at_reset_to_the_robots_nearest_their_picks(small):
    world = _lifelong(small, OrderSpec(count=2), on_done="stay")
    env = FleetEnv(world, "planar")
    obs, infos = env.reset()
    orders = order_stream(OrderSpec(count=2), world.scenario.stations, 60.0, order_generator(7))
    assert [r.order for r in env.orders.released] == orders
    fields = DistanceFields(world.inflated_grid(env.states[0].spec.radius + DISPATCH_MARGIN))
    free = list(env.possible_agents)
    for o in orders:
        pick = world.scenario.station(o.pick).position
        starts = np.array([(env.state_of(r).pose.x, env.state_of(r).pose.y) for r in free])
        nearest = free[int(np.argmin(fields.distances(pick, starts)))]
        free.remove(nearest)
        assert infos[nearest]["order"] == o.id and infos[nearest]["work"] == "order"
        np.testing.assert_allclose(obs[nearest]["goal"], pick)
    (rest,) = free
    assert infos[rest]["work"] == "idle" and infos[rest]["order"] == ""
    np.testing.assert_allclose(obs[rest]["goal"], obs[rest]["pose"][:2])
    assigned = _events(env, EventKind.ORDER_ASSIGNED)
    assert len(assigned) == 2 and all(e.time == 0.0 for e in assigned)
    assert {e.detail["order"] for e in assigned} == {o.id for o in orders}
    assert all(set(e.detail) == {"order", "pick", "drop", "released_s"} for e in assigned)


def test_a_robot_heading_to_park_drops_it_for_an_order_under_a_new_task_index(small):
    world = _lifelong(small, OrderSpec(rate_per_hour=360.0), robots=1)
    env = FleetEnv(world, "planar")
    obs, infos = env.reset()
    assert infos["r0"]["work"] == "park"
    park = env.state_of("r0").task
    assert park.kind == "park" and park.name in {p.name for p in WEST_PARKS}
    first = env.orders.records["o00001"].order
    index = infos["r0"]["task"]
    while not env.orders.released:
        obs, *_, infos = env.step({})
    s = env.state_of("r0")
    assert infos["r0"]["work"] == "order" and infos["r0"]["order"] == first.id
    assert infos["r0"]["task"] == index + 1
    assert s.tasks[index] == park and s.task.kind == "pick" and s.task.name == first.pick
    assert [t.kind for t in s.tasks[index + 1 :]] == ["pick", "drop"]
    assert not any(e.kind == EventKind.TASK_DONE for e in s.events)
    np.testing.assert_allclose(obs["r0"]["goal"], world.scenario.station(first.pick).position)


def test_with_no_free_park_station_an_idle_robot_stays_where_it_is(small):
    world = _lifelong(small, OrderSpec(count=0), robots=3, own_parks=False)
    env = FleetEnv(world, "planar")
    obs, infos = env.reset()
    assert [infos[r]["work"] for r in env.possible_agents].count("park") == 2
    (waiting,) = [r for r in env.possible_agents if infos[r]["work"] == "idle"]
    for _ in range(400):
        obs, *_, infos = env.step({rid: _steer(o) for rid, o in obs.items()})
        np.testing.assert_allclose(obs[waiting]["goal"], obs[waiting]["pose"][:2])
        assert infos[waiting]["work"] == "idle"
    parked = [r for r in env.possible_agents if r != waiting]
    for rid in parked:
        s = env.state_of(rid)
        assert infos[rid]["work"] == "idle" and s.tasks[-2].kind == "park"
        assert math.dist(obs[rid]["pose"][:2], s.tasks[-2].point) <= env.goal_tolerance
    assert {env.state_of(r).tasks[-2].name for r in parked} == {"park_w1", "park_w2"}
    assert all(s.active for s in env.states)


def test_a_parked_robot_moved_off_its_station_by_its_diameter_heads_back(small):
    world = _lifelong(small, OrderSpec(count=0), robots=1, parks=WEST_PARKS[:1], own_parks=False)
    station = WEST_PARKS[0].position
    env = FleetEnv(world, "planar", robots=(RobotConfig("r0", "diffbot", Pose2D(*station), ()),))
    obs, infos = env.reset()
    assert infos["r0"]["work"] == "idle"
    diameter = 2.0 * env.state_of("r0").spec.radius
    while math.dist(obs["r0"]["pose"][:2], station) < diameter:
        assert infos["r0"]["work"] == "idle"
        obs, *_, infos = env.step({"r0": (0.8, 0.0)})
    assert infos["r0"]["work"] == "park"
    assert env.state_of("r0").task.name == "park_w1"


def test_an_order_whose_robot_ended_before_the_drop_goes_to_another_robot(small):
    world = _lifelong(small, OrderSpec(count=1), robots=2, on_done="stay")
    env = FleetEnv(world, "planar")
    _, infos = env.reset()
    (holder,) = [r for r in env.possible_agents if infos[r]["order"] == "o00001"]
    (other,) = [r for r in env.possible_agents if r != holder]
    env.retire(holder)
    _, _, terms, _, infos = env.step({})
    assert terms[holder] and infos[other]["order"] == "o00001"
    rec = env.orders.records["o00001"]
    assert rec.robot == other and rec.assignments == 2 and rec.state == "assigned"
    assert env.state_of(holder).outcome is Outcome.STUCK


def test_the_order_stream_follows_the_seed(small):
    world = _lifelong(small, OrderSpec(rate_per_hour=2000.0))
    env = FleetEnv(world, "planar")
    env.reset(seed=3)
    first = [r.order for r in env.orders.records.values()]
    env.reset(seed=3)
    assert [r.order for r in env.orders.records.values()] == first
    env.reset(seed=4)
    assert [r.order for r in env.orders.records.values()] != first
    expected = order_stream(world.scenario.orders, world.scenario.stations, 60.0,
                            order_generator(3))  # fmt: skip
    assert first == expected


def test_a_lifelong_env_passes_pettingzoo_parallel_api_test(small):
    world = _lifelong(small, OrderSpec(rate_per_hour=1000.0), max_time=10.0)
    env = FleetEnv(world, "planar")
    parallel_api_test(env, num_cycles=300)
    env.close()


def test_fixed_task_queues_behave_as_before_and_park_is_stay_after_the_end(small):
    sc = small.scenario
    goal = sc.task_points(sc.robots[0])[0]
    robot = RobotConfig("solo", "diffbot", Pose2D(goal[0] - 2.0, goal[1], 0.0), (goal,))
    world = build_world(replace(sc, episode=replace(sc.episode, on_done="park")))
    env = FleetEnv(world, "planar", robots=(robot,), moving=())
    obs, infos = env.reset()
    assert not env.lifelong and len(env.orders) == 0 and env.fleet_events == []
    assert infos["solo"]["work"] == "task" and infos["solo"]["order"] == ""
    while env.agents:
        obs, _, terms, _, infos = env.step({"solo": _steer(obs["solo"])})
    s = env.state_of("solo")
    assert s.outcome is Outcome.REACHED and terms == {"solo": True}
    assert len(s.tasks) == 1 and s.work == "idle"
    pose = (s.pose.x, s.pose.y)
    env.step({})
    assert (s.pose.x, s.pose.y) == pose and not s.left


def test_the_log_holds_the_fleet_events_and_the_order_events(small, tmp_path: Path):
    world = _lifelong(small, OrderSpec(rate_per_hour=900.0), max_time=12.0)
    out = tmp_path / "shift.mcap"
    result = run_episode(world, EpisodeOptions(), out)
    assert all(r.outcome == "shift_end" for r in result.robots)
    ep = analysis.load(out)
    fleet = [e for e in ep.events if e.robot == FLEET_EVENT]
    expected = order_stream(world.scenario.orders, world.scenario.stations, 12.0,
                            order_generator(world.scenario.seed))  # fmt: skip
    assert [e.detail["order"] for e in fleet] == [o.id for o in expected]
    assert all(e.kind == "order_released" for e in fleet)
    assigned = [e for e in ep.events if e.kind == "order_assigned"]
    assert assigned and all(e.robot in {"r0", "r1", "r2"} for e in assigned)
    ends = [e for e in ep.events if e.kind == "shift_end"]
    assert sorted(e.robot for e in ends) == ["r0", "r1", "r2"]
