"""Curve families of the exact solver: the frame, the side rule, and each family's pose."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from strategies import cross, has_free_pose, reachable

from bezier_ik.chain import link_lengths
from bezier_ik.curves import quadratic_bezier, rational_quadratic_bezier
from bezier_ik.families import (
    arc_candidate,
    bend_side,
    exact_candidates,
    fold_candidate,
    folded_candidate,
    frame,
    quadratic_candidate,
    straight_candidate,
)
from bezier_ik.problem import make_problem
from bezier_ik.scenes import PAPER_JOINTS
from bezier_ik.self_collision import self_clearance

REL = 1e-12


def _exact(problem, joints) -> None:
    total = problem.total
    assert np.max(np.abs(link_lengths(joints) - problem.lengths)) <= REL * total
    assert float(np.hypot(*(joints[-1] - problem.target))) <= REL * total


def _params_on_quadratic(control: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Curve parameter of each point's closest curve point (roots of the cubic)."""
    p0, p1, p2 = control
    a, b = p1 - p0, p0 - 2 * p1 + p2  # C(t) = p0 + 2 t a + t^2 b
    out = []
    for q in points:
        w = p0 - q
        # d/dt |C - q|^2 / 2 = (2a + 2tb) . (w + 2ta + t^2 b)
        coeffs = [2 * b @ b, 6 * a @ b, 2 * (2 * a @ a + b @ w), 2 * a @ w]
        roots = [r.real for r in np.roots(coeffs) if abs(r.imag) < 1e-6]
        roots = [*roots, 0.0, 1.0]
        dist = [np.hypot(*(quadratic_bezier(control, t) - q)) for t in roots]
        out.append(roots[int(np.argmin(dist))])
    return np.array(out)


# --------------------------------------------------------------------------- frame and side


def test_frame_maps_local_axes_to_the_base_target_direction_and_its_normal():
    problem = make_problem([(1.0, 1.0), (1.0, 2.0), (1.0, 3.0)], (1.0 + 0.6, 1.0 + 0.8))
    left, right = frame(problem, 1), frame(problem, -1)
    assert (left.ux, left.uy) == pytest.approx((0.6, 0.8))
    assert (left.nx, left.ny) == pytest.approx((-0.8, 0.6))
    assert (right.nx, right.ny) == pytest.approx((0.8, -0.6))
    assert left.world(1.0, 0.0) == pytest.approx((1.6, 1.8))
    assert left.dist == pytest.approx(1.0)


def test_frame_on_the_base_points_toward_the_current_tip():
    problem = make_problem([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], (0.0, 0.0))
    f = frame(problem, 1)
    assert (f.ux, f.uy) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)))


@pytest.mark.parametrize(
    ("joints", "target", "side"),
    [
        (PAPER_JOINTS, (3.0, 0.0), 1),
        (PAPER_JOINTS * [1.0, -1.0], (3.0, 0.0), -1),
        (PAPER_JOINTS, (-3.0, 0.0), -1),
        ([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)], (1.5, 0.0), 1),  # on the line: left
        ([(0.0, 0.0), (-1.0, 0.0), (-2.0, 0.0)], (1.5, 0.0), 1),
    ],
)
def test_bend_side_follows_the_documented_rule(joints, target, side):
    assert bend_side(make_problem(joints, target)) == side


def test_bend_side_is_the_sign_of_the_arms_summed_distance_from_the_line():
    joints = np.array([(0.0, 0.0), (0.6, -0.8), (1.6, -0.8), (2.0, 0.1)])
    assert bend_side(make_problem(joints, (1.5, 0.0))) == -1
    assert bend_side(make_problem(joints * [1.0, -1.0], (1.5, 0.0))) == 1


# --------------------------------------------------------------------------- quadratic


@pytest.mark.parametrize("target", [(3.0, 2.0), (4.0, 0.0), (2.0, 4.0), (2.0, 0.0)])
def test_quadratic_places_every_joint_on_the_curve_at_the_first_chord_crossing(target):
    problem = make_problem(PAPER_JOINTS, target)
    cand = quadratic_candidate(problem, bend_side(problem), 0.5, 100)
    assert cand.joints is not None and cand.converged and cand.curve == "quadratic"
    _exact(problem, cand.joints)
    cp = cand.control_points
    ts = _params_on_quadratic(cp, cand.joints)
    on_curve = quadratic_bezier(cp, ts)
    np.testing.assert_allclose(on_curve, cand.joints, atol=1e-12)
    assert ts[0] == pytest.approx(0.0, abs=1e-12) and ts[-1] == pytest.approx(1.0, abs=1e-12)
    assert np.all(np.diff(ts) > 0)
    # First crossing: no curve point between joint i and joint i+1 is as far as d_i from joint i.
    for i, d in enumerate(problem.lengths):
        between = quadratic_bezier(cp, np.linspace(ts[i], ts[i + 1], 400)[1:-1])
        assert np.max(np.hypot(*(between - cand.joints[i]).T)) < d


def test_quadratic_control_point_sits_at_p1_along_on_the_bending_side():
    problem = make_problem(PAPER_JOINTS, (3.0, 2.0))
    for along in (0.3, 0.5):
        for side in (1, -1):
            cand = quadratic_candidate(problem, side, along, 100)
            f = frame(problem, side)
            local = cand.control_points[1] - problem.base
            assert local @ [f.ux, f.uy] == pytest.approx(along * f.dist)
            assert local @ [f.nx, f.ny] == pytest.approx(cand.info["p1_height"]) and (
                cand.info["p1_height"] > 0
            )


def test_quadratic_cannot_hold_the_chain_near_the_base():
    problem = make_problem(PAPER_JOINTS, (0.1, 0.0))
    assert quadratic_candidate(problem, 1, 0.5, 100).joints is None


def test_quadratic_respects_its_evaluation_budget():
    problem = make_problem(PAPER_JOINTS, (3.0, 2.0))
    cand = quadratic_candidate(problem, 1, 0.5, 2)
    assert cand.joints is None and not cand.converged
    assert cand.evaluations <= 3


# --------------------------------------------------------------------------- arc


@pytest.mark.parametrize("target", [(0.0, 0.0), (0.3, 0.1), (1.0, 0.0), (2.0, 2.0), (4.0, 1.0)])
def test_arc_places_every_joint_on_one_circle_through_base_and_target(target):
    problem = make_problem(PAPER_JOINTS, target)
    cand = arc_candidate(problem, 1, 100)
    assert cand.joints is not None and cand.converged
    _exact(problem, cand.joints)
    arc = cand.info["arc"]
    radii = np.hypot(*(cand.joints - arc["center"]).T)
    np.testing.assert_allclose(radii, arc["radius"], rtol=1e-12)
    # The joints follow the arc in order: their angles advance monotonically along the sweep.
    angles = np.unwrap(np.arctan2(*(cand.joints - arc["center"]).T[::-1]))
    steps = np.diff(angles) * np.sign(arc["sweep"])
    assert np.all(steps > 0)
    assert angles[-1] - angles[0] == pytest.approx(arc["sweep"], abs=1e-9)


@pytest.mark.parametrize("target", [(0.3, 0.1), (2.0, 2.0)])
def test_arc_control_points_and_weight_describe_the_same_circle(target):
    problem = make_problem(PAPER_JOINTS, target)
    cand = arc_candidate(problem, 1, 100)
    assert cand.weight == pytest.approx(math.cos(0.5 * cand.info["arc_angle"]))
    points = rational_quadratic_bezier(cand.control_points, cand.weight, np.linspace(0, 1, 50))
    radii = np.hypot(*(points - cand.info["arc"]["center"]).T)
    np.testing.assert_allclose(radii, cand.info["arc"]["radius"], rtol=1e-9)


def test_arc_is_a_major_arc_with_negative_weight_close_to_the_base():
    problem = make_problem(PAPER_JOINTS, (0.3, 0.0))
    cand = arc_candidate(problem, 1, 100)
    assert cand.info["arc_angle"] > math.pi and cand.weight < 0


# ------------------------------------------------------------------------- fold and boundary poses


@given(reachable())
def test_fold_is_exact_for_every_reachable_target(case):
    start, target, problem = case
    for side in (1, -1):
        cand = fold_candidate(problem, side)
        assert cand.curve == "fold" and cand.converged
        np.testing.assert_array_equal(cand.joints[0], start[0])
        _exact(problem, cand.joints)


@given(reachable())
def test_fold_puts_the_first_joint_on_the_requested_side(case):
    start, target, problem = case
    assume(problem.distance > 1e-6 * problem.total and problem.n_links > 1)
    u = (target - start[0]) / problem.distance
    left, right = fold_candidate(problem, 1), fold_candidate(problem, -1)
    assert cross(u, left.joints[1] - start[0]) >= -1e-12 * problem.total
    assert cross(u, right.joints[1] - start[0]) <= 1e-12 * problem.total


@given(reachable())
def test_fold_never_crosses_itself_strictly_inside_the_workspace(case):
    # The fold is the convex polygon of the links and the chord: its sides meet only at
    # shared joints (the old circle-circle fold crossed itself near the base).
    start, target, problem = case
    assume(has_free_pose(problem))
    for side in (1, -1):
        assert self_clearance(fold_candidate(problem, side).joints) > 0.0


@pytest.mark.parametrize(
    ("lengths", "target"),
    [
        ([3.0, 1.0, 1.0], (1.2, 0.3)),  # dominant first link: the centre lies outside
        ([1.0, 3.0, 1.0], (0.0, 1.1)),  # dominant middle link
        ([0.5, 0.5, 0.5, 2.5], (1.5, 0.2)),  # dominant last link
        ([1.0] * 5, (0.0, 0.3)),  # the paper's arm near its base (the issue-17 fold)
        ([1.0] * 5, (4.0, 0.1)),  # a minor arc, the chord the longest side
    ],
)
def test_fold_joints_lie_on_one_circle_in_order(lengths, target):
    start = np.column_stack([np.zeros(len(lengths) + 1), np.concatenate([[0], np.cumsum(lengths)])])
    problem = make_problem(start, target)
    joints = fold_candidate(problem, 1).joints
    _exact(problem, joints)
    # Circumcentre of three joints; every joint is on that circle.
    a, b, c = joints[0], joints[1], joints[-1]
    d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    ux = ((a @ a) * (b[1] - c[1]) + (b @ b) * (c[1] - a[1]) + (c @ c) * (a[1] - b[1])) / d
    uy = ((a @ a) * (c[0] - b[0]) + (b @ b) * (a[0] - c[0]) + (c @ c) * (b[0] - a[0])) / d
    radii = np.hypot(joints[:, 0] - ux, joints[:, 1] - uy)
    np.testing.assert_allclose(radii, radii[0], rtol=1e-9)
    assert self_clearance(joints) > 0.0


def test_straight_candidate_is_the_chain_stretched_toward_the_target():
    problem = make_problem(PAPER_JOINTS, (6.0, 8.0))
    joints = straight_candidate(problem).joints
    np.testing.assert_allclose(joints, np.arange(6)[:, None] * [0.6, 0.8], atol=1e-15)


def test_folded_candidate_reaches_the_inner_radius_toward_the_target():
    problem = make_problem([(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 5.0)], (0.0, -0.5))
    joints = folded_candidate(problem).joints
    np.testing.assert_allclose(link_lengths(joints), [3.0, 1.0, 1.0])
    np.testing.assert_allclose(joints[-1], (0.0, -1.0))


# --------------------------------------------------------------------------- selection


def test_exact_candidates_prefer_the_quadratic_then_the_arc_then_the_fold():
    far = make_problem(PAPER_JOINTS, (3.0, 2.0))
    cand, tried = exact_candidates(far, side=1, along=0.5, curve="auto", max_iter=100)
    assert cand.curve == "quadratic" and tried == []
    near = make_problem(PAPER_JOINTS, (0.1, 0.0))
    cand, tried = exact_candidates(near, side=1, along=0.5, curve="auto", max_iter=100)
    assert cand.curve == "arc" and [c.curve for c in tried] == ["quadratic"]
    dominant = make_problem([(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 5.0)], (1.05, 0.3))
    cand, tried = exact_candidates(dominant, side=1, along=0.5, curve="auto", max_iter=100)
    assert cand.curve == "fold" and [c.curve for c in tried] == ["quadratic", "arc"]


def test_exact_candidates_with_a_forced_family_try_only_that_family():
    near = make_problem(PAPER_JOINTS, (0.1, 0.0))
    cand, tried = exact_candidates(near, side=1, along=0.5, curve="quadratic", max_iter=100)
    assert cand.joints is None and [c.curve for c in tried] == ["quadratic"]


def test_solutions_move_continuously_as_the_target_moves_along_a_ray():
    # Within one family, a small move of the target moves the joints by a comparable amount:
    # no joint jumps across the curve (the paper's fold in its safe zone).
    previous = None
    step = 0.01
    for distance in np.arange(0.05, 4.99, step):
        problem = make_problem(PAPER_JOINTS, (distance * 0.8, distance * 0.6))
        cand, _ = exact_candidates(problem, side=1, along=0.5, curve="auto", max_iter=100)
        if previous is not None and previous.curve == cand.curve:
            assert np.max(np.abs(cand.joints - previous.joints)) < 10 * step, distance
        previous = cand
