"""The batch backends' ``math`` over arrays (:mod:`bezier_ik.batch_libm`): bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik.batch_libm import _hypot_port, exact, hypot, mapped


@pytest.mark.parametrize("scale", [1e-300, 1e-8, 1.0, 1e8, 1e300])
def test_the_numpy_port_of_hypot_is_math_hypot_bit_for_bit(scale: float) -> None:
    rng = np.random.default_rng(11)
    x = rng.standard_normal(20_000) * scale
    with np.errstate(over="ignore"):
        y = rng.standard_normal(20_000) * np.exp(rng.uniform(-20.0, 20.0, 20_000)) * scale
        want = mapped(math.hypot, x, y)
        assert np.array_equal(hypot(x, y), want)
    big = np.maximum(np.abs(x), np.abs(y))
    normal = (big >= 2.0**-1021) & (big < 2.0**1021)  # the port's domain (the rest is math's)
    assert np.array_equal(_hypot_port(x[normal], y[normal]), want[normal])


def test_the_probe_keeps_the_port_of_hypot_on_this_python() -> None:
    # A port that drifted from CPython's algorithm would fall back to math.hypot per value
    # (correct but ~30x slower): the probe must accept it.
    assert exact().hypot_port


def test_hypot_takes_math_for_zeros_subnormals_and_non_finite_values() -> None:
    x = np.array([0.0, 5e-324, np.inf, np.nan, -0.0, 3.0])
    y = np.array([0.0, 1e-320, 1.0, 1.0, -0.0, -4.0])
    got = hypot(x, y)
    want = np.array([math.hypot(a, b) for a, b in zip(x, y, strict=True)])
    assert np.array_equal(got, want, equal_nan=True)
