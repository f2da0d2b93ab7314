"""The working-set helpers of the vectorised backends (:mod:`bezier_ik.batch_rows`)."""

from __future__ import annotations

import numpy as np

from bezier_ik.batch_rows import choose, lanes


def test_choose_copies_the_bits_np_where_picks_nan_and_signed_zeros_included() -> None:
    rng = np.random.default_rng(7)
    a = rng.standard_normal(1000)
    b = rng.standard_normal(1000)
    a[:4] = [np.nan, -0.0, np.inf, -np.inf]
    b[4:8] = [-0.0, np.nan, 0.0, np.inf]
    mask = rng.random(1000) < 0.5
    mask[:8] = [True, True, True, True, False, False, False, False]
    want = np.where(mask, a, b)
    got = b.copy()
    choose(lanes(mask), a, got)
    assert np.array_equal(got.view(np.int64), want.view(np.int64))


def test_choose_on_a_sign_bit_lane_selects_where_the_value_is_negative() -> None:
    g = np.array([-1.0, 2.0, -3e-300, 5.0])
    s, lo = np.arange(4.0) + 10.0, np.zeros(4)
    choose(g.view(np.int64) >> 63, s, lo)
    assert lo.tolist() == [10.0, 0.0, 12.0, 0.0]
