"""Paths you can trust: the planner's certificate, its budget, and servos that follow the path."""

from __future__ import annotations

import functools
import math

import mujoco
import numpy as np
import pytest

from bezier_ik import Capsule, Floor
from bezier_ik.scenes import PAPER_JOINTS
from sim.pipeline import trial as trial_module
from sim.pipeline.arm import Arm
from sim.pipeline.motion import RestToRest
from sim.pipeline.params import floor_height, joint_ranges
from sim.pipeline.plan import JointPath, PathChecker, plan_path
from sim.pipeline.scene import build_scene
from sim.pipeline.servo import Feedforward
from sim.pipeline.trial import run_trial

LENGTHS = np.ones(5)
RADIUS = 0.05
SCENE = (
    Capsule.disc((1.2, 3.5), 0.15),
    Capsule((-1.5, 2.0), (-0.8, 2.6), 0.1),
    Floor(floor_height(RADIUS)),
)


def _checker(obstacles=SCENE, limits=None):
    return PathChecker(LENGTHS, (0.0, 0.0), obstacles, RADIUS, limits=limits)


def _dense_min(checker, a, b, count=4001):
    s = np.linspace(0.0, 1.0, count)
    return float(checker.clearances(a + s[:, None] * (b - a)).min())


def test_a_certified_segment_keeps_its_floor_at_every_dense_sample():
    rng = np.random.default_rng(3)
    checker = _checker()
    certified = refused = 0
    for _ in range(150):
        a = rng.uniform(-1.2, 1.2, 5)
        b = a + rng.uniform(-0.6, 0.6, 5)
        floor = 0.01
        if checker.certify(a, b, floor):
            certified += 1
            assert _dense_min(checker, a, b) >= floor - 1e-12
        else:
            refused += 1
    assert certified > 20 and refused > 20  # both answers occur: the test exercises both


def test_certify_stops_at_its_effort_budget_without_a_proof():
    rng = np.random.default_rng(3)
    while True:  # a seeded segment that takes many evaluations to prove
        a = rng.uniform(-1.2, 1.2, 5)
        b = a + rng.uniform(-0.6, 0.6, 5)
        unlimited = _checker()
        if unlimited.certify(a, b, 0.01) and unlimited.checks >= 40:
            break
    budget = unlimited.checks // 2
    limited = _checker()
    assert not limited.certify(a, b, 0.01, budget=budget)
    assert limited.checks <= budget
    enough = _checker()
    assert enough.certify(a, b, 0.01, budget=unlimited.checks)


class _Dip(PathChecker):
    """One unit link whose clearance is a V-shaped dip at ``q0``, as steep as certify allows.

    On the segment 0 -> 1 the certificate assumes a Lipschitz constant of 1 (the reach of the
    one joint); the dip's slope is up to that, so every dip below the floor between two
    samples is exactly what the bound must not prove away.
    """

    def __init__(self, q0: float, bottom: float, slope: float, top: float) -> None:
        super().__init__(np.ones(1), (0.0, 0.0), (), 0.0)
        self.dip = (q0, bottom, slope, top)

    def clearances(self, angles):
        q = np.atleast_2d(np.asarray(angles, dtype=float))[:, 0]
        self.checks += len(q)
        q0, bottom, slope, top = self.dip
        return np.minimum(top, bottom + slope * np.abs(q - q0))

    def _one(self, angles):  # certify's one-configuration evaluation
        q0, bottom, slope, top = self.dip
        return min(top, bottom + slope * abs(angles[0] - q0))


def test_certify_never_proves_a_segment_whose_clearance_dips_below_the_floor():
    rng = np.random.default_rng(0)
    a, b = np.zeros(1), np.ones(1)
    for _ in range(300):
        q0, slope, top = rng.uniform(0.05, 0.95), rng.uniform(0.5, 1.0), rng.uniform(0.1, 2.0)
        depth = rng.uniform(1e-4, 0.05)
        assert not _Dip(q0, -depth, slope, top).certify(a, b, 0.0), (q0, depth, slope, top)
        # The same dip kept above the floor is proved (the bound does not refuse everything).
        assert _Dip(q0, depth, slope, top).certify(a, b, 0.0), (q0, depth, slope, top)


def test_a_segment_through_an_obstacle_is_not_certified():
    checker = _checker()
    # Straight up, then swung right through the disc at (1.2, 3.5).
    a, b = np.zeros(5), np.array([-0.6, 0.0, 0.0, 0.0, 0.0])
    assert _dense_min(checker, a, b) < 0
    assert not checker.certify(a, b, 0.0)


def test_clearances_match_the_solver_librarys_geometry_and_report_limits():
    from bezier_ik import clearance, forward_kinematics

    checker = _checker(limits=joint_ranges(5))
    rng = np.random.default_rng(0)
    q = rng.uniform(-1.5, 1.5, (50, 5))
    gaps = checker.clearances(q)
    for angles, gap in zip(q, gaps, strict=True):
        pose = forward_kinematics((0.0, 0.0), LENGTHS, angles)
        obstacle_gap = clearance(pose, SCENE, RADIUS)
        assert gap <= obstacle_gap + 1e-12
    outside = np.array([[2.0, 0, 0, 0, 0]])  # base beyond +-100 deg
    assert checker.clearances(outside)[0] == -math.inf


def test_batches_and_single_configurations_give_the_same_gaps_folded_arms_included():
    """The numpy batch path and the Python-float path are one geometry, self gaps included."""
    from bezier_ik.obstacles import _segment_distance

    checker = _checker()
    rng = np.random.default_rng(5)
    q = rng.uniform(-2.8, 2.8, (300, 5))  # folded arms: their own links are often closest
    batch = checker.clearances(q)
    single = np.array([checker.clearance(row) for row in q])
    np.testing.assert_allclose(batch, single, rtol=0, atol=1e-12)
    decided_by_self = 0
    for row, gap in zip(checker.positions(q), batch, strict=True):
        self_gap = min(
            _segment_distance(*row[i], *row[i + 1], *row[j], *row[j + 1]) - 2 * RADIUS
            for i in range(5)
            for j in range(i + 2, 5)
        )
        assert gap <= self_gap + 1e-12
        decided_by_self += gap == pytest.approx(self_gap, abs=1e-12)
    assert decided_by_self > 30  # the self gap is what the comparison above is about


def test_the_nearest_path_configuration_is_exact_on_every_segment():
    rng = np.random.default_rng(1)
    waypoints = rng.uniform(-1, 1, (4, 5))
    path = JointPath(waypoints, 0.0, True, 0.0)
    weights = np.array([5.0, 4.0, 3.0, 2.0, 1.0])
    s = np.linspace(0, 1, 20001)
    pairs = zip(waypoints, waypoints[1:], strict=False)
    dense = np.concatenate([a + s[:, None] * (b - a) for a, b in pairs])
    for _ in range(20):
        q = rng.uniform(-1, 1, 5)
        best = np.abs(dense - q) @ weights
        found = path.nearest(q, weights)
        assert np.abs(found - q) @ weights <= best.min() + 1e-9


def test_the_nearest_configurations_of_many_angles_are_those_of_each_alone():
    rng = np.random.default_rng(2)
    path = JointPath(rng.uniform(-1, 1, (3, 5)), 0.0, True, 0.0)
    weights = np.array([5.0, 4.0, 3.0, 2.0, 1.0])
    many = rng.uniform(-1, 1, (30, 5))
    one_by_one = np.array([path.nearest(q, weights) for q in many])
    assert np.array_equal(path.nearest(many, weights), one_by_one)
    assert not np.array_equal(one_by_one[0], one_by_one[1])  # each row its own answer


def test_a_plan_out_of_budget_is_honest_not_certified():
    checker = _checker()
    start, goal = np.zeros(5), np.array([-1.2, 0.3, 0.2, -0.2, 0.1])
    path = plan_path(start, goal, checker, margin=0.01, max_checks=50)
    assert not path.planned
    assert path.certified == -math.inf
    assert "budget" in path.reason
    assert path.checks < 150  # the estimate's samples, the budget, one batch across its edge


def test_a_found_plan_is_certified_at_its_margin_on_every_segment():
    checker = _checker()
    start, goal = np.zeros(5), np.array([-1.2, 0.3, 0.2, -0.2, 0.1])
    path = plan_path(start, goal, checker, margin=0.01)
    assert path.planned and path.certified >= 0.01 and path.reason == ""
    for a, b in zip(path.waypoints, path.waypoints[1:], strict=False):
        assert _dense_min(checker, a, b) >= path.certified - 1e-12


def test_a_straight_ramp_far_from_everything_is_certified_above_its_margin():
    checker = _checker()
    start, goal = np.zeros(5), np.array([0.1, -0.1, 0.1, -0.1, 0.1])
    path = plan_path(start, goal, checker, margin=0.01)
    assert not path.planned and path.certified > 0.01
    assert path.certified == pytest.approx(0.5 * path.direct_clearance)
    assert _dense_min(checker, start, goal) >= path.certified - 1e-12


def test_feedforward_is_the_pose_itself_at_rest():
    model = build_scene(PAPER_JOINTS)
    q = np.array([0.3, -0.2, 0.5, 0.1, -0.4])
    np.testing.assert_array_equal(Feedforward(model).setpoint(q, np.zeros(5), np.zeros(5)), q)


def _deviation(feedforward: bool) -> float:
    model = build_scene(PAPER_JOINTS)
    arm = Arm(model)
    waypoints = np.array([np.zeros(5), [-1.0, 0.8, -0.6, 0.9, -0.5]])
    schedule = RestToRest.along(waypoints, 4.0)
    path = JointPath(waypoints, 0.0, False, 0.0)
    checker = PathChecker(LENGTHS, (0.0, 0.0), (), RADIUS)
    ff = Feedforward(model)
    worst, t = 0.0, 0.0
    while t < schedule.duration:
        there = path.nearest(arm.qpos, checker.reach)
        stray = np.hypot(*(checker.positions(arm.qpos) - checker.positions(there)).T).max()
        worst = max(worst, float(stray))
        state = schedule.state(t + 0.005)
        arm.set_setpoints(ff.setpoint(*state) if feedforward else state[0])
        arm.step(5)
        t = arm.time
    return worst


def test_feedforward_keeps_the_arm_on_a_fast_path_where_plain_servos_stray():
    plain, shaped = _deviation(False), _deviation(True)
    assert plain > 0.02
    assert shaped < 0.25 * plain


def test_tracking_error_is_the_largest_stray_of_every_observed_pose():
    waypoints = np.array([np.zeros(5), [-1.0, 0.8, -0.6, 0.9, -0.5]])
    path = JointPath(waypoints, 0.0, False, 0.0)
    checker = PathChecker(LENGTHS, (0.0, 0.0), (), RADIUS)
    schedule = RestToRest.along(waypoints, 4.0)
    motion = trial_module._Interpolate(
        schedule, path, None, Feedforward(build_scene(PAPER_JOINTS)), checker
    )
    on_path = waypoints[0] + np.linspace(0.1, 0.9, 6)[:, None] * (waypoints[1] - waypoints[0])
    strays = np.zeros_like(on_path)
    strays[3, 4], strays[1, 0] = 0.02, 0.004  # the 4th pose strays most: its tip link
    times = np.linspace(0.0, 0.5 * schedule.duration, 6)
    motion.observe(times, on_path + strays)
    tips = checker.positions(on_path + strays) - checker.positions(on_path)
    worst = float(np.hypot(tips[..., 0], tips[..., 1]).max())
    assert motion.tracking_error == pytest.approx(worst, rel=1e-9)
    assert motion.tracking_error == pytest.approx(0.02 * 1.0, rel=1e-3)  # the last link turned
    motion.observe(times + 0.5 * schedule.duration, on_path[::-1])  # a later stretch, on the path
    assert motion.tracking_error == pytest.approx(worst, rel=1e-9)  # the worst so far is kept


def test_a_trial_on_a_certified_path_strays_less_than_its_margin_and_touches_nothing():
    # The straight ramp from the home pose sweeps link 5 through this disc: a path is planned.
    disc = Capsule.disc((0.9, 4.4), 0.12)
    result = run_trial((2.0, 4.0), obstacles=[disc])
    assert result.planned and result.path_certified > 0
    assert result.tracking_error < 0.5 * result.path_certified
    assert not result.collided and result.outcome == "success"
    assert result.plan_checks > 0 and result.plan_time >= 0


def test_a_trial_whose_planner_runs_out_is_no_free_path(monkeypatch):
    starved = functools.partial(plan_path, max_checks=20)
    monkeypatch.setattr(trial_module, "plan_path", starved)
    disc = Capsule.disc((0.9, 4.4), 0.12)
    result = run_trial((2.0, 4.0), obstacles=[disc])
    assert result.path_certified == -math.inf and "budget" in result.plan_reason
    assert result.outcome == "no_free_path"


def test_the_scene_checker_agrees_with_mujoco_on_contact():
    # The certificate's geometry is the same as MuJoCo's: at a pose the checker calls 0.02 away
    # from the disc, MuJoCo measures the same gap.
    disc = Capsule.disc((1.5, 3.9), 0.1)
    model = build_scene(PAPER_JOINTS, [disc])
    arm = Arm(model)
    checker = _checker(obstacles=(disc,))
    angles = np.array([-0.35, 0.0, 0.0, 0.0, 0.0])
    arm.set_pose(angles)
    mujoco_gap = arm.obstacle_distances().min()
    assert checker.clearance(angles) == pytest.approx(mujoco_gap, abs=1e-9)
    assert mujoco.__version__


def test_a_thin_obstacle_between_samples_is_not_missed():
    # A speck just beyond the tip's arc, midway between two of the estimate's samples: every
    # sample clears it by more than the margin, the swept tip does not.
    step = 0.02  # the estimate's resolution [rad]
    mid = -0.5 * step  # base angle halfway between the first two samples of a 0 -> -0.3 swing
    centre = 5.055 * np.array([math.cos(math.pi / 2 + mid), math.sin(math.pi / 2 + mid)])
    speck = Capsule.disc(centre, 0.01)
    checker = _checker(obstacles=(speck,))
    a, b = np.zeros(5), np.array([-0.3, 0.0, 0.0, 0.0, 0.0])
    assert checker.sampled(a, b) > 0.01  # the estimate misses it ...
    assert _dense_min(checker, a, b) < 0  # ... but the tip sweeps through it
    assert not checker.certify(a, b, 0.01)
    path = plan_path(a, b, checker, margin=0.01)
    assert path.direct_clearance > 0.01
    assert path.planned or path.certified == -math.inf  # never the straight ramp, certified


def _episode(env, policy, seed):
    obs, info = env.reset(seed=seed)
    collided = False
    while True:
        obs, _, terminated, truncated, info = env.step(policy(obs, info))
        collided |= info["collided"]
        if terminated or truncated:
            return collided, info["settled"]


def test_a_plan_policy_given_its_env_follows_the_path_where_plain_setpoints_collide():
    import gymnasium

    from sim import ENV_ID
    from sim.gym.policy import SolverPolicy

    env = gymnasium.make(ENV_ID)
    try:
        # Seed 376: the planned path clears an obstacle by its margin, but setpoints stepped at
        # 4 rad/s without the motion's dynamics let the distal links swing into it.
        assert _episode(env, SolverPolicy("bezier", "plan"), 376) == (True, False)
        assert _episode(env, SolverPolicy("bezier", "plan", env=env), 376) == (False, True)
    finally:
        env.close()
