"""Quadratic Bezier curves, their rational (conic) form, and sampling results for drawing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bezier_ik import solve
from bezier_ik.curves import (
    arc_points,
    homogeneous_quadratic_bezier,
    quadratic_bezier,
    rational_quadratic_bezier,
    sample_curve,
)
from bezier_ik.scenes import PAPER_JOINTS

CONTROL = np.array([(0.0, 0.0), (1.0, 2.0), (3.0, 0.0)])
T = np.linspace(0.0, 1.0, 101)


def test_quadratic_bezier_is_the_papers_equation_nine():
    points = quadratic_bezier(CONTROL, T)
    expected = (
        (1 - T)[:, None] ** 2 * CONTROL[0]
        + (2 * T * (1 - T))[:, None] * CONTROL[1]
        + (T**2)[:, None] * CONTROL[2]
    )
    np.testing.assert_allclose(points, expected, atol=1e-15)
    np.testing.assert_array_equal(quadratic_bezier(CONTROL, 0.0), CONTROL[0])
    np.testing.assert_array_equal(quadratic_bezier(CONTROL, 1.0), CONTROL[2])
    np.testing.assert_allclose(quadratic_bezier(CONTROL, 0.5), (1.25, 1.0))


def test_quadratic_bezier_keeps_the_shape_of_t():
    assert quadratic_bezier(CONTROL, np.zeros((4, 3))).shape == (4, 3, 2)
    assert quadratic_bezier(CONTROL, 0.25).shape == (2,)


@given(
    st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=3, max_size=3),
    st.floats(0.0, 1.0),
)
def test_rational_bezier_with_unit_weight_equals_the_polynomial_one(control, t):
    np.testing.assert_allclose(
        rational_quadratic_bezier(control, 1.0, t), quadratic_bezier(control, t), atol=1e-12
    )


def _arc_control(theta: float, radius: float = 1.3, center=(0.4, -0.2)):
    """Control points of the arc of central angle theta (P1 at the tangents' intersection)."""
    half = 0.5 * theta
    center = np.asarray(center)
    p0 = center + radius * np.array([math.cos(math.pi / 2 + half), math.sin(math.pi / 2 + half)])
    p2 = center + radius * np.array([math.cos(math.pi / 2 - half), math.sin(math.pi / 2 - half)])
    p1 = center + np.array([0.0, radius / math.cos(half)])
    return np.array([p0, p1, p2]), center, radius


@pytest.mark.parametrize("theta", [0.2, 1.0, 2.0, math.pi - 0.1, math.pi + 0.3, 5.5, 6.2])
def test_weight_cos_half_angle_traces_the_circular_arc(theta):
    control, center, radius = _arc_control(theta)
    weight = math.cos(0.5 * theta)
    points = rational_quadratic_bezier(control, weight, T)
    np.testing.assert_allclose(np.hypot(*(points - center).T), radius, rtol=1e-9)
    np.testing.assert_allclose(points[0], control[0], atol=1e-12)
    np.testing.assert_allclose(points[-1], control[2], atol=1e-12)
    # The arc of central angle theta from P0 to P2 is centred on the top of the circle (for a
    # major arc P1, the tangents' intersection, lies below: cos(theta / 2) < 0).
    mid = rational_quadratic_bezier(control, weight, 0.5)
    expected = center + radius * np.array([0.0, 1.0])
    np.testing.assert_allclose(mid, expected, atol=1e-9)


def test_other_weights_leave_the_circle():
    control, center, radius = _arc_control(1.0)
    points = rational_quadratic_bezier(control, 1.0, T)
    assert np.max(np.abs(np.hypot(*(points - center).T) - radius)) > 1e-3


def test_arc_points_run_from_start_over_the_sweep():
    points = arc_points((1.0, 1.0), 2.0, 0.0, math.pi / 2, 5)
    np.testing.assert_allclose(points[0], (3.0, 1.0))
    np.testing.assert_allclose(points[-1], (1.0, 3.0), atol=1e-15)
    np.testing.assert_allclose(np.hypot(*(points - 1.0).T), 2.0)


@pytest.mark.parametrize(
    ("target", "curve"), [((3.0, 2.0), "quadratic"), ((0.3, 0.1), "arc"), ((1.0, 0.5), "arc")]
)
def test_sample_curve_runs_from_the_base_to_the_target_through_the_joints(target, curve):
    result = solve(PAPER_JOINTS, target, curve=curve)
    assert result.curve == curve
    points = sample_curve(result.info, result.control_points, n=4001)
    assert points.shape == (4001, 2)
    np.testing.assert_allclose(points[0], PAPER_JOINTS[0], atol=1e-12)
    np.testing.assert_allclose(points[-1], target, atol=1e-12)
    # Every joint lies on the sampled curve (to the sampling resolution).
    spacing = float(np.max(np.hypot(*np.diff(points, axis=0).T)))
    for joint in result.joints:
        assert float(np.min(np.hypot(*(points - joint).T))) <= spacing


def test_sample_curve_of_an_arc_result_matches_its_rational_bezier():
    result = solve(PAPER_JOINTS, (2.0, 1.0), curve="arc")
    weight = result.info["weights"][1]
    sampled = sample_curve(result.info, result.control_points, n=50)
    arc = result.info["arc"]
    rational = rational_quadratic_bezier(result.control_points, weight, np.linspace(0, 1, 50))
    np.testing.assert_allclose(np.hypot(*(sampled - arc["center"]).T), arc["radius"], rtol=1e-12)
    np.testing.assert_allclose(np.hypot(*(rational - arc["center"]).T), arc["radius"], rtol=1e-9)


def test_sample_curve_is_none_for_a_pose_on_no_curve():
    fold = solve(PAPER_JOINTS, (1.0, 0.5), curve="fold")
    assert fold.curve == "fold" and fold.control_points is None
    assert sample_curve(fold.info, fold.control_points) is None


@given(st.floats(-0.9, 3.0).filter(lambda w: abs(w) > 1e-3), st.floats(0.0, 1.0))
def test_homogeneous_form_with_q_equal_to_w_p1_is_the_rational_bezier(weight, t):
    q = weight * CONTROL[1]
    np.testing.assert_allclose(
        homogeneous_quadratic_bezier(CONTROL[0], q, CONTROL[2], weight, t),
        rational_quadratic_bezier(CONTROL, weight, t),
        atol=1e-9,
    )


def test_homogeneous_form_at_zero_weight_is_the_semicircle_with_p1_at_infinity():
    # Chord (0, 0)-(2, 0); q = (D/2)(cos 90, sin 90) = (0, 1), w = cos 90 = 0.
    points = homogeneous_quadratic_bezier((0.0, 0.0), (0.0, 1.0), (2.0, 0.0), 0.0, T)
    np.testing.assert_allclose(np.hypot(points[:, 0] - 1.0, points[:, 1]), 1.0, atol=1e-12)
    assert np.all(points[:, 1] >= 0.0)
    np.testing.assert_allclose(points[50], (1.0, 1.0), atol=1e-12)


def test_sample_curve_of_a_blend_result_runs_through_its_joints():
    result = solve(PAPER_JOINTS, (2.4, 0.0))
    assert result.curve == "blend"
    points = sample_curve(result.info, result.control_points, n=4001)
    np.testing.assert_allclose(points[0], PAPER_JOINTS[0], atol=1e-12)
    np.testing.assert_allclose(points[-1], (2.4, 0.0), atol=1e-12)
    spacing = float(np.max(np.hypot(*np.diff(points, axis=0).T)))
    for joint in result.joints:
        assert float(np.min(np.hypot(*(points - joint).T))) <= spacing
