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
