"""Joint limits: validation, the seam at +-pi, and the Bezier search for an in-limit pose.

The contract every solver keeps with limits (REACHED implies within them, bad limits raise)
is in test_solver_contract.py; here are the limits module's own rules and the Bezier
solver's claims: targets made from in-limit angles are reached within the limits, and a
target with no in-limit pose is BLOCKED with the reason.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from strategies import cross, within_limits

from bezier_ik import (
    SOLVERS,
    InvalidOptionError,
    Status,
    forward_kinematics,
    relative_angles,
    solve,
)
from bezier_ik.admissible import Admissible
from bezier_ik.anchor import anchored_candidate, first_link_angle
from bezier_ik.avoid import ANCHOR_STEP
from bezier_ik.limits import LIMIT_TOL, JointLimits, as_joint_limits, link_angles, wrap
from bezier_ik.problem import make_problem
from bezier_ik.scenes import PAPER_JOINTS

ARM5 = np.radians([[-100.0, 100.0]] + [[-170.0, 170.0]] * 4)
SIXTY = np.radians([[-60.0, 60.0]] * 5)


def in_limit_targets(limits: np.ndarray, count: int, seed: int) -> np.ndarray:
    """Tips of the paper's arm at random in-limit angles: each has an in-limit pose."""
    rng = np.random.default_rng(seed)
    angles = rng.uniform(limits[:, 0], limits[:, 1], (count, len(limits)))
    return np.array([forward_kinematics((0.0, 0.0), np.ones(5), a)[-1] for a in angles])


# --------------------------------------------------------------------------- the limits module


@pytest.mark.parametrize("angle", [0.0, 1.0, -3.0, math.pi, -math.pi, 7.0, -7.0, 4 * math.pi])
def test_wrap_maps_to_minus_pi_exclusive_pi_inclusive_as_relative_angles_does(angle):
    w = wrap(angle)
    assert -math.pi < w <= math.pi
    assert math.isclose(math.cos(w), math.cos(angle), abs_tol=1e-12)
    assert math.isclose(math.sin(w), math.sin(angle), abs_tol=1e-12)


def test_link_angles_agree_with_relative_angles_for_any_base_angle():
    pose = forward_kinematics((0.3, -0.2), [1.0, 0.5, 2.0], [2.5, -3.0, 1.0], base_angle=0.4)
    for base in (math.pi / 2, 0.4, -2.0):
        np.testing.assert_allclose(
            link_angles(pose.tolist(), base), relative_angles(pose, base_angle=base), atol=1e-15
        )


def test_excess_is_the_largest_distance_outside_and_names_the_joint():
    limits = JointLimits((-1.0, -1.0, 0.0), (1.0, 1.0, 0.5))
    assert limits.excess([0.0, 1.3, 0.25]) == (pytest.approx(0.3), 1)
    assert limits.excess([-1.2, 0.0, 0.25])[1] == 0
    inside, _ = limits.excess([0.0, 0.0, 0.25])
    assert inside == pytest.approx(-0.25)


def test_plus_pi_and_minus_pi_are_the_same_joint_position_at_the_seam():
    # A joint limited to [0, pi] standing at pi may read -pi + eps after rounding.
    limits = JointLimits((0.0,), (math.pi,))
    assert limits.excess([-math.pi + 1e-15])[0] <= LIMIT_TOL
    assert limits.represent(0, -math.pi + 1e-15) == pytest.approx(math.pi + 1e-15)
    assert limits.excess([-0.5])[0] == pytest.approx(0.5)  # not hidden by the seam


def test_clamp_keeps_the_angle_inside_its_own_joints_limits():
    limits = JointLimits((-0.2, 0.1), (0.3, 0.9))
    assert [limits.clamp(0, a) for a in (-1.0, 0.0, 1.0)] == [-0.2, 0.0, 0.3]
    assert [limits.clamp(1, a) for a in (-1.0, 0.5, 1.0)] == [0.1, 0.5, 0.9]


def test_none_means_no_limits():
    assert as_joint_limits(None, 5, PAPER_JOINTS.tolist(), math.pi / 2) is None


def test_a_start_pose_at_its_limit_is_accepted_and_one_beyond_is_refused():
    start = forward_kinematics((0.0, 0.0), np.ones(3), [0.5, 0.0, 0.0])
    as_joint_limits([(0.5, 1.0), (-1, 1), (-1, 1)], 3, start.tolist(), math.pi / 2)
    with pytest.raises(InvalidOptionError, match=r"joint 0 at 0\.5 rad outside \[0\.6, 1\]"):
        as_joint_limits([(0.6, 1.0), (-1, 1), (-1, 1)], 3, start.tolist(), math.pi / 2)


def test_wrong_count_names_expected_and_given():
    with pytest.raises(InvalidOptionError, match="expected 5 .* got 2"):
        solve(PAPER_JOINTS, (3.0, 2.0), joint_limits=[(-1.0, 1.0)] * 2)


# --------------------------------------------------------------------------- the Bezier search


@pytest.mark.parametrize(("limits", "least"), [(ARM5, 100), (SIXTY, 97)], ids=["arm5", "sixty"])
def test_targets_from_in_limit_angles_are_reached_within_the_limits(limits, least):
    reached = 0
    for target in in_limit_targets(limits, 100, seed=4):
        result = solve(PAPER_JOINTS, target, joint_limits=limits.tolist())
        if result.status is Status.REACHED:
            assert within_limits(result.joints, limits)
            reached += 1
        else:
            assert result.status is Status.BLOCKED and "joint limits" in result.info["reason"]
    assert reached >= least


def test_the_default_pose_is_kept_when_it_is_within_the_limits():
    free = solve(PAPER_JOINTS, (3.0, 2.0))
    limited = solve(PAPER_JOINTS, (3.0, 2.0), joint_limits=ARM5.tolist())
    np.testing.assert_array_equal(free.joints, limited.joints)
    assert limited.info["default_free"] and limited.status is Status.REACHED


def test_a_default_pose_outside_the_limits_is_searched_to_an_in_limit_one():
    # Close above the base: the unlimited arc swings the base joint past 100 degrees.
    target = (0.2, 1.16)
    free = solve(PAPER_JOINTS, target)
    assert not within_limits(free.joints, ARM5)
    result = solve(PAPER_JOINTS, target, joint_limits=ARM5.tolist())
    assert result.status is Status.REACHED and within_limits(result.joints, ARM5)
    assert not result.info["default_free"]
    assert float(np.hypot(*(result.joints[-1] - target))) <= 1e-12 * 5


def test_a_target_with_no_in_limit_pose_is_blocked_with_the_reason():
    # Every joint locked straight: only the tip (0, 5) is in limits; (1, 3) needs bending.
    locked = [(0.0, 0.0)] * 5
    result = solve(PAPER_JOINTS, (1.0, 3.0), joint_limits=locked)
    assert result.status is Status.BLOCKED
    assert "joint limits" in result.info["reason"]
    assert result.error <= 1e-12 * 5  # still the exact pose, the least-violating one found


def test_the_base_angle_turns_the_reference_of_the_first_joint():
    # Lying along +x with base_angle 0, the arm is at angle 0 and its limits are near 0.
    start = forward_kinematics((0.0, 0.0), np.ones(5), np.zeros(5), base_angle=0.0)
    limits = np.radians([[-45.0, 45.0]] * 5)
    result = solve(start, (3.0, 2.0), joint_limits=limits.tolist(), base_angle=0.0)
    assert result.status is Status.REACHED
    assert within_limits(result.joints, limits, base_angle=0.0)
    assert not within_limits(result.joints, limits)  # measured from pi/2 it would be out


def test_the_anchored_stage_takes_the_first_admissible_direction_in_its_documented_order():
    # Re-walk the rule by hand: directions 0, +step, -step, +2 step, ... from the default's
    # first link, the rest bending away from the base first; nothing before the chosen one
    # may be admissible (no admissible direction skipped, none taken out of order).
    target = (0.2, 1.16)
    result = solve(PAPER_JOINTS, target, joint_limits=ARM5.tolist())
    assert result.info["chosen"].startswith("anchored")
    problem = make_problem(PAPER_JOINTS, target, joint_limits=ARM5.tolist())
    check = Admissible(problem)
    start = first_link_angle(solve(PAPER_JOINTS, target).joints)
    for k in range(2 * round(math.pi / ANCHOR_STEP)):
        angle = start + (k + 1) // 2 * ANCHOR_STEP * (1 if k % 2 else -1)
        joint = np.array([math.cos(angle), math.sin(angle)])
        away = -1 if cross(np.asarray(target) - joint, -joint) > 0 else 1
        for side in (away, -away):
            cand = anchored_candidate(problem, angle, side, along=0.5, curve="auto", max_iter=100)
            if cand.joints is not None and check.measure(cand.joints).admissible:
                anchor = result.info["anchor"]
                assert math.remainder(angle - anchor["angle"], 2 * math.pi) == pytest.approx(
                    0.0, abs=1e-12
                )
                assert anchor["side"] == side
                return
    pytest.fail("no admissible direction, yet the solver reached")


def test_the_limited_search_is_deterministic():
    a = solve(PAPER_JOINTS, (-3.711, -1.764), joint_limits=SIXTY.tolist())
    b = solve(PAPER_JOINTS, (-3.711, -1.764), joint_limits=SIXTY.tolist())
    np.testing.assert_array_equal(a.joints, b.joints)
    assert (a.status, a.iterations, a.info["chosen"]) == (b.status, b.iterations, b.info["chosen"])


def test_paper_modes_report_a_pose_outside_the_limits_honestly():
    tight = np.radians([[-10.0, 10.0]] * 5).tolist()
    paper = SOLVERS["bezier-paper-binary"]
    assert paper(PAPER_JOINTS, (2.0, 4.0), n=301, k=40).status is Status.REACHED
    result = paper(PAPER_JOINTS, (2.0, 4.0), joint_limits=tight, n=301, k=40)
    assert result.status is Status.BLOCKED and "joint limits" in result.info["reason"]
