"""Self-clearance of a pose: non-adjacent link capsules, exact, cheap, honest at the edges."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import chains

from bezier_ik import BezierIKError, self_clearance
from bezier_ik.chain import forward_kinematics
from bezier_ik.self_collision import _closest_pair_numpy, closest_pair


def brute_force(joints: np.ndarray, spacing: float = 5e-3) -> float:
    """Smallest distance between densely sampled non-adjacent links (an overestimate)."""
    joints = np.asarray(joints, dtype=float)
    best = math.inf
    n = len(joints) - 1
    samples = []
    for k in range(n):
        count = max(2, int(np.hypot(*(joints[k + 1] - joints[k])) / spacing) + 1)
        samples.append(joints[k] + np.linspace(0, 1, count)[:, None] * (joints[k + 1] - joints[k]))
    for i in range(n):
        for j in range(i + 2, n):
            diff = samples[i][:, None, :] - samples[j][None, :, :]
            best = min(best, float(np.hypot(diff[..., 0], diff[..., 1]).min()))
    return best


@given(chains(min_links=3, max_links=6, lengths=st.floats(0.2, 1.5)))
def test_the_measured_gap_is_the_sampled_distance_of_non_adjacent_links(joints):
    measured = self_clearance(joints)
    sampled = brute_force(joints)
    # Sampling overestimates a distance by at most one sample spacing (and never under).
    assert measured <= sampled + 1e-12
    assert sampled - measured <= 5e-3


@given(chains(min_links=3, max_links=8), st.floats(0.0, 0.3))
def test_the_float_path_and_the_vectorised_path_agree(joints, radius):
    rows = joints.tolist()
    a, i, j = closest_pair(rows)
    b, k, m = _closest_pair_numpy(joints)
    assert a == pytest.approx(b, abs=1e-12)
    assert j >= i + 2 and m >= k + 2
    assert self_clearance(joints, radius) == pytest.approx(a - 2.0 * radius, abs=1e-12)


def test_adjacent_links_never_count_even_folded_back_on_each_other():
    # Two links folded onto each other share their joint and their whole length: no gap.
    folded = [(0.0, 0.0), (2.0, 0.0), (0.5, 0.0)]
    assert math.isinf(self_clearance(folded))
    assert math.isinf(self_clearance([(0.0, 0.0), (1.0, 0.0)], 0.5))


def test_crossing_links_have_zero_gap_and_the_pair_is_named():
    # Link 0 (0,0)-(2,0) and link 2 (1.5,1)-(1,-1) cross.
    pose = [(0.0, 0.0), (2.0, 0.0), (1.5, 1.0), (1.0, -1.0)]
    assert closest_pair(pose) == (0.0, 0, 2)
    assert self_clearance(pose) == 0.0
    assert self_clearance(pose, 0.05) == pytest.approx(-0.1)


def test_a_joint_resting_on_a_non_adjacent_link_touches_it():
    pose = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 0.0)]  # the tip lies on link 0
    assert self_clearance(pose) == 0.0


def test_the_gap_of_parallel_links_is_their_distance_minus_two_radii():
    # A U-turn: link 0 along y = 0, link 2 along y = 0.3, link 1 joins them.
    pose = [(0.0, 0.0), (2.0, 0.0), (2.0, 0.3), (0.0, 0.3)]
    assert self_clearance(pose) == pytest.approx(0.3)
    assert self_clearance(pose, 0.1) == pytest.approx(0.1)
    assert self_clearance(pose, 0.2) == pytest.approx(-0.1)


def test_every_non_adjacent_pair_is_examined_including_the_last_link():
    # Only the first and the last link come close: the pair loop must reach both ends.
    ring = forward_kinematics((0.0, 0.0), np.ones(6), [0.0] + [math.radians(59.0)] * 5)
    _, i, j = closest_pair(ring.tolist())
    assert (i, j) == (0, 5)
    assert self_clearance(ring) == pytest.approx(float(np.hypot(*ring[-1])), rel=1e-9)


def test_long_chains_use_the_vectorised_path_with_the_same_answer():
    angles = np.full(60, 2 * math.pi / 61)
    spiral = forward_kinematics((0.0, 0.0), np.linspace(1.0, 0.5, 60), angles)
    assert closest_pair(spiral.tolist()) == _closest_pair_numpy(spiral)


@pytest.mark.parametrize(
    ("joints", "radius"),
    [
        ([(0.0, 0.0)], 0.0),
        ([(0.0, 0.0), (1.0, math.nan)], 0.0),
        ([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)], -0.1),
        ([(0.0, 0.0), (1.0, 0.0)], math.inf),
    ],
)
def test_bad_input_raises_a_bezier_ik_error(joints, radius):
    with pytest.raises(BezierIKError):
        self_clearance(joints, radius)
