"""Solver policies: when they solve, what the solver sees, and the schedule along a plan.

The policy is driven with hand-made ``info`` mappings (what the env's ``info`` carries), so no
physics runs; a stand-in solver registered for the test records every call.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import Capsule, Floor
from bezier_ik.problem import finish, make_problem
from bezier_ik.solvers import _REGISTRY
from sim.gym.policy import SolverPolicy
from sim.pipeline.setpoints import joint_angles, joint_positions

TWO_LINKS = np.array([(0.0, 0.0), (0.0, 1.0), (0.0, 2.0)])
# The straight two-link arm turning its base right by 0.9 rad sweeps link 2 through this disc.
BLOCKER = Capsule.disc((1.5 * math.sin(0.45), 1.5 * math.cos(0.45)), 0.15)


class Pointing:
    """A stand-in solver: the straight arm pointing at the target; records each call."""

    def __init__(self) -> None:
        self.calls: list[dict] = []

    def __call__(self, joints, target, *, obstacles=(), link_radius=0.0, **options):
        problem = make_problem(joints, target, obstacles, link_radius)
        self.calls.append(
            {"joints": np.array(joints), "target": np.array(target),
             "obstacles": tuple(obstacles), "link_radius": link_radius}
        )  # fmt: skip
        d = problem.target - problem.base
        angles = np.zeros(problem.n_links)
        angles[0] = math.atan2(-d[0], d[1])
        pose = joint_positions(angles, problem.lengths, base=problem.base)
        return finish(problem, pose, solver="pointing", iterations=1, tol=10.0)


@pytest.fixture
def pointing(monkeypatch):
    solver = Pointing()
    monkeypatch.setitem(_REGISTRY, "test-pointing", solver)
    return solver


def info(target, obstacles=(), chain=TWO_LINKS, floor_height=-0.1):
    return {
        "chain": np.array(chain, dtype=float),
        "target": np.array(target, dtype=float),
        "obstacles": tuple(obstacles),
        "link_radius": 0.05,
        "floor_height": floor_height,
    }


def tip_angle(angle: float) -> np.ndarray:
    """The two-link arm's tip when the straight arm is turned by ``angle`` [rad]."""
    return joint_positions([angle, 0.0], np.ones(2))[-1]


def test_once_solves_at_the_first_call_and_holds_the_setpoints(pointing):
    policy = SolverPolicy("test-pointing")
    first = policy(None, info((1.0, 1.0)))
    for _ in range(5):
        np.testing.assert_array_equal(policy(None, info((1.0, 1.0))), first)
    assert policy.solves == len(pointing.calls) == 1
    assert first.dtype == np.float32
    np.testing.assert_allclose(first, joint_angles(policy.result.joints), atol=1e-6)


def test_once_solves_again_when_the_target_or_only_the_obstacles_change(pointing):
    policy = SolverPolicy("test-pointing")
    policy(None, info((1.0, 1.0)))
    policy(None, info((1.0, 1.5)))
    assert policy.solves == 2
    policy(None, info((1.0, 1.5), obstacles=[Capsule.disc((-1.0, 1.0), 0.1)]))
    assert policy.solves == 3
    policy(None, info((1.0, 1.5), obstacles=[Capsule.disc((-1.0, 1.0), 0.1)]))
    assert policy.solves == 3


def test_track_solves_at_every_call_from_the_current_chain(pointing):
    policy = SolverPolicy("test-pointing", "track")
    chains = [joint_positions([a, 0.2], np.ones(2)) for a in (0.0, 0.1, 0.2, 0.3)]
    for chain in chains:
        policy(None, info((1.0, 1.0), chain=chain))
    assert policy.solves == 4
    for call, chain in zip(pointing.calls, chains, strict=True):
        np.testing.assert_array_equal(call["joints"], chain)


def test_the_solver_sees_the_obstacles_the_floor_and_the_link_radius(pointing):
    disc = Capsule.disc((-1.0, 1.0), 0.1)
    SolverPolicy("test-pointing")(None, info((1.0, 1.0), obstacles=[disc]))
    SolverPolicy("test-pointing", avoid_floor=False)(None, info((1.0, 1.0), obstacles=[disc]))
    SolverPolicy("test-pointing")(None, info((1.0, 1.0), [disc], floor_height=-math.inf))
    seen = [call["obstacles"] for call in pointing.calls]
    assert seen == [(disc, Floor(-0.1)), (disc,), (disc,)]
    assert all(call["link_radius"] == 0.05 for call in pointing.calls)


def test_counters_count_solves_and_time_and_reset_forgets_them(pointing):
    policy = SolverPolicy("test-pointing", "track")
    for _ in range(3):
        policy(None, info((1.0, 1.0)))
    assert policy.solves == 3 and policy.ik_time > 0
    policy.reset()
    assert (policy.solves, policy.ik_time, policy.result, policy.path) == (0, 0.0, None, None)
    policy(None, info((1.0, 1.0)))
    assert policy.solves == 1


def test_ik_time_adds_up_the_wall_time_of_every_solve(pointing, monkeypatch):
    import sim.gym.policy as module

    clock = iter(np.arange(0.0, 100.0, 0.5))  # every solve takes 0.5 s by this clock
    monkeypatch.setattr(module.time, "perf_counter", lambda: float(next(clock)))
    policy = SolverPolicy("test-pointing", "track")
    for _ in range(4):
        policy(None, info((1.0, 1.0)))
    assert policy.ik_time == pytest.approx(4 * 0.5)


def run_plan(policy, step_info, calls):
    return np.array([policy(None, step_info) for _ in range(calls)], dtype=float)


def test_a_plan_comes_to_rest_at_every_waypoint_within_max_step(pointing):
    policy = SolverPolicy("test-pointing", "plan", max_step=0.08)
    step_info = info(tip_angle(-0.9), obstacles=[BLOCKER])
    actions = run_plan(policy, step_info, 120)
    path = policy.path
    assert path is not None and path.planned and len(path.waypoints) > 2
    assert policy.solves == 1
    for waypoint in path.waypoints[1:]:
        # Each waypoint is a setpoint exactly (at rest there), not cut on the way past it.
        assert np.abs(actions - waypoint).max(axis=1).min() < 1e-6
    jumps = np.abs(np.diff(np.vstack([path.waypoints[0], actions]), axis=0)).max(axis=1)
    assert jumps.max() <= 0.08 + 1e-6
    np.testing.assert_allclose(actions[-1], path.waypoints[-1], atol=1e-6)
    np.testing.assert_allclose(actions[-1], [-0.9, 0.0], atol=1e-6)


def test_a_new_target_starts_a_new_plan_from_the_start_of_its_path(pointing):
    policy = SolverPolicy("test-pointing", "plan", max_step=0.08)
    run_plan(policy, info(tip_angle(-0.5)), 30)  # a straight move, done well before 30 calls
    first = policy(None, info(tip_angle(0.9)))
    assert policy.solves == 2 and not policy.path.planned
    start = joint_angles(TWO_LINKS)
    assert np.abs(first - start).max() <= 0.08 + 1e-6  # one call along the new path
    assert np.abs(first - start).max() > 0
