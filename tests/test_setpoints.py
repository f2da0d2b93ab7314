"""Joint positions <-> actuator setpoints."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from bezier_ik.scenes import PAPER_JOINTS
from sim.pipeline.setpoints import HINGE_AXIS, joint_angles, joint_positions

angles = st.lists(
    st.floats(-math.pi + 1e-6, math.pi - 1e-6, allow_nan=False), min_size=1, max_size=8
)


def test_home_pose_is_all_zero_angles():
    np.testing.assert_array_equal(joint_angles(PAPER_JOINTS), np.zeros(5))


def test_counter_clockwise_is_positive():
    pose = np.array([(0, 0), (0, 1), (-1, 1)])  # second link turns left: counter-clockwise
    np.testing.assert_allclose(joint_angles(pose), [0.0, math.pi / 2])
    assert HINGE_AXIS == (0.0, -1.0, 0.0)


@settings(max_examples=200, deadline=None)
@given(angles, st.data())
def test_angles_round_trip_through_forward_kinematics(q, data):
    q = np.array(q)
    lengths = np.array(data.draw(st.lists(st.floats(0.1, 3.0), min_size=len(q), max_size=len(q))))
    base = np.array(data.draw(st.tuples(st.floats(-5, 5), st.floats(-5, 5))))
    joints = joint_positions(q, lengths, base=base)
    np.testing.assert_allclose(joints[0], base)
    np.testing.assert_allclose(np.hypot(*np.diff(joints, axis=0).T), lengths, rtol=1e-9)
    np.testing.assert_allclose(joint_angles(joints), q, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5)), min_size=2, max_size=8))
def test_positions_round_trip_through_angles(points):
    joints = np.array(points)
    lengths = np.hypot(*np.diff(joints, axis=0).T)
    assume(lengths.min() >= 1e-3)
    back = joint_positions(joint_angles(joints), lengths, base=joints[0])
    np.testing.assert_allclose(back, joints, atol=1e-9)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: joint_angles([[0, 0]]), "at least 2"),
        (lambda: joint_angles([[0, 0], [0, np.nan]]), "finite"),
        (lambda: joint_angles([[0, 0], [0, 0]]), "positive length"),
        (lambda: joint_positions([0.1, 0.2], [1.0]), "same length"),
        (lambda: joint_positions([0.1], [0.0]), "positive"),
        (lambda: joint_positions([[0.1]], [1.0]), "1-D"),
        (lambda: joint_positions([0.1], [1.0], base=(0, 0, 0)), "base"),
        (lambda: joint_positions(["a"], [1.0]), "numbers"),
    ],
)
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()
