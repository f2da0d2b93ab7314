"""Planar chains: validation, link lengths, angles, forward kinematics, reach limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import ANGLES, COORDS, LENGTHS

from bezier_ik import (
    BezierIKError,
    InvalidChainError,
    InvalidTargetError,
    forward_kinematics,
    link_lengths,
    reach_limits,
    relative_angles,
    solve,
)
from bezier_ik.chain import (
    absolute_angles,
    as_joints,
    as_point,
    max_link_error,
    stretched_pose,
)
from bezier_ik.scenes import PAPER_JOINTS


@given(
    st.lists(st.tuples(LENGTHS, ANGLES), min_size=1, max_size=10),
    st.tuples(COORDS, COORDS),
)
def test_forward_kinematics_and_relative_angles_are_inverses(links, base):
    lengths = [length for length, _ in links]
    angles = [angle for _, angle in links]
    joints = forward_kinematics(base, lengths, angles)
    assert joints.shape == (len(links) + 1, 2)
    np.testing.assert_array_equal(joints[0], base)
    np.testing.assert_allclose(link_lengths(joints), lengths, rtol=1e-12)
    recovered = relative_angles(joints)
    # Angles are equal modulo 2 pi.
    diff = (np.asarray(recovered) - angles + math.pi) % (2 * math.pi) - math.pi
    np.testing.assert_allclose(diff, 0.0, atol=1e-9)
    np.testing.assert_allclose(forward_kinematics(base, lengths, recovered), joints, atol=1e-12)


def test_zero_angles_stand_the_arm_straight_up():
    joints = forward_kinematics((0.0, 0.0), [1.0] * 5, np.zeros(5))
    np.testing.assert_allclose(joints, PAPER_JOINTS, atol=1e-15)
    np.testing.assert_allclose(relative_angles(PAPER_JOINTS), 0.0, atol=1e-15)


def test_positive_angles_turn_counter_clockwise():
    joints = forward_kinematics((0.0, 0.0), [1.0, 1.0], [math.pi / 2, -math.pi / 2])
    np.testing.assert_allclose(joints, [(0, 0), (-1, 0), (-1, 1)], atol=1e-15)
    np.testing.assert_allclose(absolute_angles(joints), [math.pi, math.pi / 2])


def test_base_angle_rotates_the_zero_pose():
    joints = forward_kinematics((1.0, 2.0), [1.0, 2.0], [0.0, 0.0], base_angle=0.0)
    np.testing.assert_allclose(joints, [(1, 2), (2, 2), (4, 2)])
    np.testing.assert_allclose(relative_angles(joints, base_angle=0.0), 0.0, atol=1e-15)


@given(st.lists(ANGLES, min_size=1, max_size=8))
def test_relative_angles_are_wrapped_to_minus_pi_pi(angles):
    joints = forward_kinematics((0.0, 0.0), [1.0] * len(angles), angles)
    out = relative_angles(joints)
    assert np.all(out > -math.pi) and np.all(out <= math.pi)


def test_a_fully_folded_joint_reads_plus_pi_as_documented():
    # The docstring promises (-pi, pi]: a link folded straight back is +pi, not -pi.
    out = relative_angles([(0.0, 0.0), (0.0, 1.0), (0.0, 0.0)])
    assert out[1] == pytest.approx(math.pi)


@pytest.mark.parametrize(
    ("lengths", "limits"),
    [
        ([1.0] * 5, (0.0, 5.0)),
        ([3.0, 1.0, 1.0], (1.0, 5.0)),
        ([1.0, 1.0], (0.0, 2.0)),
        ([2.0, 0.5], (1.5, 2.5)),
        ([0.5, 2.0, 0.5], (1.0, 3.0)),
        ([4.0], (4.0, 4.0)),
    ],
)
def test_reach_limits_are_the_annulus_of_the_chain(lengths, limits):
    assert reach_limits(lengths) == pytest.approx(limits)


@given(st.lists(LENGTHS, min_size=1, max_size=10), st.lists(ANGLES, min_size=10, max_size=10))
def test_every_pose_lies_in_the_reach_annulus(lengths, angles):
    joints = forward_kinematics((0.0, 0.0), lengths, angles[: len(lengths)])
    r_min, r_max = reach_limits(lengths)
    distance = float(np.hypot(*joints[-1]))
    assert r_min - 1e-9 <= distance <= r_max + 1e-9


def test_stretched_pose_and_max_link_error():
    pose = stretched_pose(np.array([1.0, 1.0]), np.array([1.0, 2.0]), np.array([0.0, -1.0]))
    np.testing.assert_allclose(pose, [(1, 1), (1, 0), (1, -2)])
    assert max_link_error(pose, [1.0, 2.0]) == pytest.approx(0.0)
    assert max_link_error(pose, [1.5, 2.0]) == pytest.approx(0.5)


def test_as_joints_returns_a_float_copy():
    given_joints = [[0, 0], [0, 1]]
    out = as_joints(given_joints)
    assert out.dtype == float and out.shape == (2, 2)
    out[0, 0] = 5.0
    assert given_joints[0][0] == 0
    source = np.array(PAPER_JOINTS)
    assert not np.shares_memory(as_joints(source), source)


# --------------------------------------------------------------------------- bad input

BAD_CHAINS = [
    ([(0.0, 0.0)], "at least 2 joints"),
    ([], "shape"),
    ([1.0, 2.0, 3.0], "shape"),
    ([(0.0, 0.0, 0.0), (1.0, 1.0, 1.0)], "shape"),
    (np.zeros((2, 2, 2)), "shape"),
    ([(0.0, 0.0), (0.0, math.nan)], "finite"),
    ([(0.0, 0.0), (math.inf, 1.0)], "finite"),
    ([(0.0, 0.0), (0.0, 1.0), (0.0, 1.0)], "positive length"),
    ([(0.0, 0.0), (0.0, 0.0)], "positive length"),
    ([("a", "b"), (0.0, 1.0)], "expected"),
    ("joints", "expected"),
    (None, "expected"),
]


@pytest.mark.parametrize(("joints", "words"), BAD_CHAINS)
def test_bad_chains_raise_an_invalid_chain_error_saying_what_was_expected(joints, words):
    for call in (lambda: as_joints(joints), lambda: solve(joints, (1.0, 1.0))):
        with pytest.raises(InvalidChainError) as info:
            call()
        assert isinstance(info.value, BezierIKError) and isinstance(info.value, ValueError)
        message = str(info.value)
        assert "joints" in message and "expected" in message and words in message
        assert "got" in message


BAD_TARGETS = [
    (1.0, "shape"),
    ((1.0, 2.0, 3.0), "shape"),
    ([[1.0, 2.0]], "shape"),
    ((), "shape"),
    ((math.nan, 1.0), "finite"),
    ((1.0, -math.inf), "finite"),
    (("x", "y"), "expected"),
    (None, "expected"),
]


@pytest.mark.parametrize(("target", "words"), BAD_TARGETS)
def test_bad_targets_raise_an_invalid_target_error_saying_what_was_expected(target, words):
    for call in (lambda: as_point(target), lambda: solve(PAPER_JOINTS, target)):
        with pytest.raises(InvalidTargetError) as info:
            call()
        assert isinstance(info.value, ValueError)
        message = str(info.value)
        assert "target" in message and "expected" in message and words in message
        assert "got" in message


def test_errors_keep_the_offending_value():
    with pytest.raises(InvalidChainError) as info:
        as_joints([(0.0, 0.0)])
    assert info.value.value == [(0.0, 0.0)]
    with pytest.raises(InvalidTargetError) as info:
        as_point((1.0, 2.0, 3.0))
    assert info.value.value == (1.0, 2.0, 3.0)


@pytest.mark.parametrize(
    ("lengths", "angles"),
    [
        ([1.0, 1.0], [0.0]),
        ([1.0, -1.0], [0.0, 0.0]),
        ([1.0, math.nan], [0.0, 0.0]),
        ([1.0, 1.0], [0.0, math.inf]),
        ([], []),
    ],
)
def test_forward_kinematics_rejects_bad_lengths_and_angles(lengths, angles):
    with pytest.raises(BezierIKError, match="expected"):
        forward_kinematics((0.0, 0.0), lengths, angles)


@pytest.mark.parametrize("base", [(0.0, 0.0, 0.0), (math.nan, 0.0), 1.0])
def test_forward_kinematics_rejects_a_bad_base(base):
    with pytest.raises(BezierIKError, match="expected"):
        forward_kinematics(base, [1.0, 1.0], [0.0, 0.0])


@pytest.mark.parametrize("lengths", [[], [1.0, -1.0], [1.0, 0.0], [1.0, math.nan], [[1.0, 2.0]]])
def test_reach_limits_rejects_bad_lengths(lengths):
    with pytest.raises(BezierIKError, match="expected"):
        reach_limits(lengths)


@pytest.mark.parametrize(
    "joints", [[(0.0, 0.0)], [1.0, 2.0, 3.0], [(0.0, 0.0, 0.0), (1.0, 1.0, 1.0)]]
)
def test_angle_and_length_helpers_reject_bad_chains(joints):
    with pytest.raises(InvalidChainError, match="expected"):
        relative_angles(joints)
    with pytest.raises(InvalidChainError, match="expected"):
        link_lengths(joints)
