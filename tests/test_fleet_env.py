"""The fleet environment: PettingZoo's own checker, spaces, determinism, both backends."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from runner.env import EnvError, FleetEnv
from runner.env.fleet_env import GOAL_TOLERANCE, PENALTY_COLLISION, REWARD_TASK
from runner.scenarios import load
from worlds.scenario import Pose2D, RobotConfig


@pytest.fixture(scope="module")
def small():
    return load("warehouse_small")


@pytest.mark.parametrize("backend", ["pybullet", "planar"])
def test_passes_pettingzoo_parallel_api_test(small, backend):
    env = FleetEnv(small, backend)
    parallel_api_test(env, num_cycles=1000)
    env.close()


@pytest.mark.parametrize("backend", ["pybullet", "planar"])
def test_observations_lie_in_their_spaces_and_repeat_with_the_seed(small, backend):
    env = FleetEnv(small, backend)
    first, _ = env.reset(seed=3)
    rng = np.random.default_rng(0)
    seen = []
    for _ in range(60):
        actions = {a: env.action_space(a).sample() for a in env.agents}
        actions = {a: np.clip(u, 0.0, None) * (rng.random() < 0.9) for a, u in actions.items()}
        obs, *_ = env.step(actions)
        for agent, o in obs.items():
            assert env.observation_space(agent).contains(o), (agent, o)
        seen.append(obs)
    again, _ = env.reset(seed=3)
    for agent in first:
        for key in first[agent]:
            np.testing.assert_array_equal(first[agent][key], again[agent][key])
    env.close()


def test_both_backends_see_the_same_warehouse(small):
    a, _ = FleetEnv(small, "pybullet").reset()
    b, _ = FleetEnv(small, "planar").reset()
    for agent in a:
        np.testing.assert_allclose(a[agent]["pose"], b[agent]["pose"])
        # PyBullet's rays meet the meshes, the lidar model the footprints' outlines (a
        # cylinder's is a polygon just outside it): within a few centimetres.
        np.testing.assert_allclose(a[agent]["scan"], b[agent]["scan"], atol=0.03)


def _one_robot(small, start: Pose2D, goal: tuple[float, float]) -> FleetEnv:
    robot = RobotConfig("solo", "diffbot", start, (goal,))
    return FleetEnv(small, "planar", robots=(robot,), moving=())


def _steer(o: dict[str, np.ndarray]) -> tuple[float, float]:
    """Head for the goal: turn toward it, drive when facing it."""
    x, y, yaw = o["pose"]
    gx, gy = o["goal"]
    err = math.remainder(math.atan2(gy - y, gx - x) - yaw, math.tau)
    return (0.8 if abs(err) < 0.3 else 0.0, 2.0 * err)


def test_a_robot_driven_to_its_goal_is_rewarded_and_terminated(small):
    sc = small.scenario
    goal = sc.task_points(sc.robots[0])[0]
    start = Pose2D(goal[0] - 2.0, goal[1], 0.0)
    env = _one_robot(small, start, goal)
    obs, infos = env.reset()
    assert infos["solo"]["task"] == 0 and infos["solo"]["tasks"] == 1
    total = 0.0
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step({"solo": _steer(obs["solo"])})
        total += rewards["solo"]
    assert terms == {"solo": True} and truncs == {"solo": False}
    state = env.state_of("solo")
    assert state.outcome == "reached" and state.task_times == [state.end_time]
    assert math.dist(obs["solo"]["pose"][:2], goal) <= GOAL_TOLERANCE
    assert total == pytest.approx(REWARD_TASK + 2.0, abs=GOAL_TOLERANCE + 1e-6)


def test_driving_into_a_shelf_ends_the_robot_as_collided(small):
    sc = small.scenario
    shelf = sc.obstacles[0].pose
    start = Pose2D(shelf.x - 3.0, shelf.y, 0.0)
    env = _one_robot(small, start, (shelf.x + 3.0, shelf.y))
    env.reset()
    rewards = {}
    while env.agents:
        _, rewards, terms, _, _ = env.step({"solo": (1.0, 0.0)})
    assert terms == {"solo": True}
    assert env.state_of("solo").outcome == "collided"
    assert rewards["solo"] < -PENALTY_COLLISION / 2


def test_time_runs_out_as_a_truncation(small):
    env = FleetEnv(small, "planar", max_time=1.0)
    env.reset()
    steps = 0
    while env.agents:
        _, _, terms, truncs, _ = env.step({})
        steps += 1
    assert steps == round(1.0 / env.dt)
    assert all(truncs.values()) and not any(terms.values())


def test_bad_actions_and_misuse_are_one_clear_error(small):
    env = FleetEnv(small, "planar")
    with pytest.raises(EnvError, match="before reset"):
        env.step({})
    env.reset()
    with pytest.raises(EnvError, match=r"'r1'.*finite"):
        env.step({"r1": (math.nan, 0.0)})
    with pytest.raises(EnvError, match=r"'r1'.*shape"):
        env.step({"r1": (1.0, 0.0, 0.0)})
    with pytest.raises(EnvError, match="backend"):
        FleetEnv(small, "mujoco")


def test_render_draws_the_fleet_top_down(small):
    env = FleetEnv(small, "planar", render_mode="rgb_array")
    env.reset()
    img = env.render()
    grid = small.grid
    assert img.shape == (grid.height, grid.width, 3) and img.dtype == np.uint8
    r1 = small.scenario.robots[0].start
    row = grid.height - 1 - int((r1.y - grid.origin[1]) / grid.resolution)
    col = int((r1.x - grid.origin[0]) / grid.resolution)
    assert tuple(img[row, col]) == (40, 90, 200)  # the robot's own colour at its centre
    assert FleetEnv(small, "planar").render() is None  # no render mode, no picture
