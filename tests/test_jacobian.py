"""Jacobian transpose, pseudo-inverse and DLS: reach, clamps, damping, scaling.

The promises every solver shares are tested once, in test_solver_contract.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import InvalidOptionError, Status
from bezier_ik.chain import forward_kinematics, link_lengths, relative_angles
from bezier_ik.jacobian import jacobian_dls, jacobian_pinv, jacobian_transpose
from bezier_ik.jacobian_steps import DLS, PINV, Method, _clamped_step, _direction
from bezier_ik.limits import JointLimits
from bezier_ik.scenes import PAPER_JOINTS, PAPER_TARGETS

SOLVES = {
    "jacobian-transpose": jacobian_transpose,
    "jacobian-pinv": jacobian_pinv,
    "jacobian-dls": jacobian_dls,
}
LENGTHS = link_lengths(PAPER_JOINTS)
DEFAULT_MAX_ANGLE = {
    "jacobian-transpose": math.radians(30),
    "jacobian-pinv": math.radians(5),
    "jacobian-dls": math.radians(45),
}


@pytest.mark.parametrize("name", SOLVES)
@pytest.mark.parametrize("target", PAPER_TARGETS.tolist())
def test_reaches_every_paper_target_within_tol_keeping_links(name, target):
    result = SOLVES[name](PAPER_JOINTS, target)
    assert result.status is Status.REACHED
    assert math.dist(result.joints[-1], target) <= 1e-6
    np.testing.assert_allclose(link_lengths(result.joints), LENGTHS, atol=1e-12)
    np.testing.assert_array_equal(result.joints[0], PAPER_JOINTS[0])


@pytest.mark.parametrize("name", SOLVES)
def test_reaches_seeded_random_reachable_targets(name):
    rng = np.random.default_rng(6)
    results = []
    for _ in range(40):
        target = forward_kinematics((0, 0), LENGTHS, rng.uniform(-np.pi, np.pi, 5))[-1]
        result = SOLVES[name](PAPER_JOINTS, target)
        assert result.link_error <= 1e-12
        close = math.dist(result.joints[-1], target) <= 1e-6
        assert result.reached == (close and result.self_clearance > 0.0)
        results.append(result)
    reached = sum(r.reached or r.self_clearance <= 0.0 for r in results)
    # The pseudo-inverse's singular-value cut-off stalls, or crawls, from the straight start
    # pose when the target lies near the arm's line (by design, and reported honestly).
    assert reached >= (36 if name == "jacobian-pinv" else 40)
    for r in results:
        if not r.reached and r.self_clearance > 0.0:
            assert r.status is Status.NOT_CONVERGED
            assert r.info["stalled"] or r.iterations == 1000


@pytest.mark.parametrize("name", SOLVES)
def test_one_step_budget_is_not_converged_and_respects_joint_clamp(name):
    result = SOLVES[name](PAPER_JOINTS, (3.0, 2.0), max_iter=1)
    assert result.status is Status.NOT_CONVERGED
    assert result.iterations == 1
    change = np.abs(relative_angles(result.joints) - relative_angles(PAPER_JOINTS))
    assert change.max() <= DEFAULT_MAX_ANGLE[name] + 1e-12
    assert change.max() > 0


@pytest.mark.parametrize("name", SOLVES)
def test_custom_max_angle_bounds_each_step(name):
    result = SOLVES[name](PAPER_JOINTS, (3.0, 2.0), max_iter=1, max_angle=0.01)
    change = np.abs(relative_angles(result.joints) - relative_angles(PAPER_JOINTS))
    assert change.max() == pytest.approx(0.01)


@pytest.mark.parametrize("name", SOLVES)
def test_inner_disc_target_is_unreachable_and_pose_improves(name):
    target = np.array([0.5, 0.2])
    joints = [(0.0, 0.0), (0.0, 3.0), (0.0, 4.0)]
    result = SOLVES[name](joints, target)
    assert result.status is Status.UNREACHABLE
    assert result.link_error <= 1e-12
    best = 2.0 - math.hypot(*target)
    assert best - 1e-9 <= result.error < best + 0.05 < math.dist(joints[-1], target)


@pytest.mark.parametrize("name", SOLVES)
def test_straight_arm_asked_to_shorten_stalls_honestly(name):
    # Every Jacobian column is perpendicular to the arm: no step can pull the tip in.
    result = SOLVES[name](PAPER_JOINTS, (0.0, 3.0))
    assert result.status is Status.NOT_CONVERGED
    assert result.info["stalled"]
    assert result.iterations < 5


@pytest.mark.parametrize("name", SOLVES)
@pytest.mark.parametrize(
    "bad", [{"max_step": 0.0}, {"max_step": -1.0}, {"max_angle": 4.0}, {"max_angle": 0.0}]
)
def test_bad_step_clamps_are_refused(name, bad):
    with pytest.raises(InvalidOptionError):
        SOLVES[name](PAPER_JOINTS, (3.0, 2.0), **bad)


@pytest.mark.parametrize(
    ("solver", "bad"),
    [(jacobian_dls, {"damping": 0.0}), (jacobian_pinv, {"cutoff": 1.5})],
)
def test_method_specific_option_ranges_are_checked(solver, bad):
    with pytest.raises(InvalidOptionError, match=next(iter(bad))):
        solver(PAPER_JOINTS, (3.0, 2.0), **bad)


def test_method_options_belong_to_their_method():
    with pytest.raises(InvalidOptionError):
        jacobian_transpose(PAPER_JOINTS, (3.0, 2.0), damping=0.1)
    with pytest.raises(InvalidOptionError):
        jacobian_dls(PAPER_JOINTS, (3.0, 2.0), cutoff=0.1)


def test_heavier_damping_takes_more_steps():
    light = jacobian_dls(PAPER_JOINTS, (4.5, 1.5), damping=0.05)
    heavy = jacobian_dls(PAPER_JOINTS, (4.5, 1.5), damping=1.0)
    assert light.reached and heavy.reached
    assert heavy.iterations > light.iterations


BENT = forward_kinematics((0.0, 0.0), np.ones(5), [0.3, -0.2, 0.4, 0.1, -0.3])


@pytest.mark.parametrize("name", SOLVES)
def test_scaling_the_whole_problem_scales_the_answer_and_keeps_the_step_count(name):
    # max_step and the DLS damping are in mean link lengths: a chain ten times as long, with
    # a ten times looser tolerance, takes the same steps to the same (scaled) pose.
    a = SOLVES[name](BENT, (3.0, 2.0))
    b = SOLVES[name](BENT * 10.0, (30.0, 20.0), tol=1e-5)
    assert a.status is b.status is Status.REACHED
    assert a.iterations == b.iterations
    np.testing.assert_allclose(b.joints, a.joints * 10.0, atol=1e-9)


@pytest.mark.parametrize("name", SOLVES)
def test_one_step_moves_the_tip_by_about_max_step_at_most(name):
    # Buss's target clamping: a far target is pulled in to max_step before the step is solved.
    result = SOLVES[name](BENT, (3.0, -2.0), max_iter=1, max_step=0.01)
    assert result.iterations == 1
    moved = float(np.hypot(*(result.joints[-1] - BENT[-1])))
    assert moved <= 1.1 * 0.01


@pytest.mark.parametrize("kind", [PINV, DLS])
def test_the_clamping_loop_stops_a_joint_at_its_limit_and_the_free_joints_take_over(kind):
    # One step from BENT toward a nearby tip: the joint that would move most gets a limit
    # halfway along its move. It must land exactly on the limit, and the other joints must
    # make up what it no longer does (to first order the tip still moves by the error).
    xs, ys = BENT[:, 0].tolist(), BENT[:, 1].tolist()
    x, y = xs[-1], ys[-1]
    jx = [ys[j] - y for j in range(5)]
    jy = [x - xs[j] for j in range(5)]
    ex, ey = 0.02, -0.01
    method = Method(kind, 1e-12 if kind == DLS else 0.0, math.inf, math.pi)
    angles = relative_angles(BENT).tolist()
    free = _direction(method, jx, jy, ex, ey, None)
    k = int(np.argmax(np.abs(free)))
    bound = angles[k] + 0.5 * free[k]
    pairs = [(-math.pi, math.pi)] * 5
    pairs[k] = (bound, math.pi) if free[k] < 0 else (-math.pi, bound)
    limits = JointLimits(tuple(p[0] for p in pairs), tuple(p[1] for p in pairs))
    d = _clamped_step(method, jx, jy, ex, ey, angles, limits)
    assert angles[k] + d[k] == pytest.approx(bound, abs=1e-15)
    moved = (
        sum(a * b for a, b in zip(jx, d, strict=True)),
        sum(a * b for a, b in zip(jy, d, strict=True)),
    )
    assert math.hypot(moved[0] - ex, moved[1] - ey) <= 1e-9
