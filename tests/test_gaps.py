"""The path checker's segment distances are the solver library's: bit for bit in floats, and
the same numbers in numpy, crossing, touching and degenerate segments included."""

from __future__ import annotations

import numpy as np

from bezier_ik.obstacles import _point_segment, _segment_distance, segment_distances
from sim.pipeline.gaps import point_to_segment, segment_to_segment
from sim.pipeline.gaps import segment_distances as checker_distances


def points(seed: int, count: int) -> np.ndarray:
    """Segment ends (count, 4, 2): random, with some crossing, touching or of zero length."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-2.0, 2.0, (count, 4, 2))
    q[::7, 1] = q[::7, 0]  # p-q of zero length
    q[1::7, 3] = q[1::7, 2]  # a-b of zero length (a disc)
    q[2::7, 2] = q[2::7, 0]  # touching at an end
    q[3::7, 2:] = q[3::7, :2][:, ::-1] + 0.0  # the same segment reversed
    return q


def test_float_distances_are_the_libraries_bit_for_bit():
    crossing = 0
    for p, q, a, b in points(1, 4000).tolist():
        assert segment_to_segment(*p, *q, *a, *b) == _segment_distance(*p, *q, *a, *b)
        assert point_to_segment(*p, *a, *b) == _point_segment(*p, *a, *b)
        crossing += _segment_distance(*p, *q, *a, *b) == 0.0
    assert crossing > 100  # crossing segments were among them


def test_numpy_distances_equal_the_floats_and_the_library():
    q = points(2, 3000)
    got = checker_distances(q[:, 0], q[:, 1], q[:, 2], q[:, 3])
    floats = [segment_to_segment(*p, *r, *a, *b) for p, r, a, b in q.tolist()]
    library = segment_distances(q[:, 0], q[:, 1], q[:, 2], q[:, 3])
    np.testing.assert_allclose(got, floats, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got, library, rtol=0, atol=1e-12)
