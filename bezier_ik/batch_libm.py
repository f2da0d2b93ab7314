"""Python's ``math`` functions over numpy arrays, bit for bit: the batch backends' arithmetic.

The vectorised Bezier backend repeats :func:`bezier_ik.solve`'s root finders row by row, and
a root finder's path (how many steps, where it stops) turns on the last bits of every value
it computes: one ulp of difference in a start value changes the residual evaluations of about
one row in ten. So that a batch row is the very result ``solve`` gives, iterations included,
the backends compute with the same functions as ``math``:

* ``+ - * /`` and ``sqrt`` are correctly rounded in numpy as in Python: the same bits.
* ``math.hypot`` is CPython's own algorithm (a scaled, compensated sum of squares with a
  correction of the square root; Python 3.10+), not the C library's ``hypot`` behind
  ``np.hypot``: :func:`hypot` is a numpy port of it.
* ``asin``, ``asinh``, ``sin``, ``x ** y``, ... come from the C library in Python; numpy uses
  the same functions on most machines, but its own SIMD versions (SVML) on CPUs with AVX-512, which
  differ in the last bit for a few percent of arguments. Each function here is numpy's ufunc
  where a probe of seeded arguments finds it equal to ``math``'s bit for bit, else ``math``'s
  function mapped over the array (about 60 ns a value instead of 1-2).

The probes run once, on first use (:func:`exact`), and the port of ``hypot`` is probed too:
where it does not agree (another Python's algorithm), ``math.hypot`` is mapped instead.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["Libm", "exact", "hypot", "mapped"]

_SPLIT = 134217729.0  # 2^27 + 1: Veltkamp's split of a double into two 26-bit halves
_PROBE_SIZE = 4096


def mapped(function: Callable[..., float], *arrays: np.ndarray) -> np.ndarray:
    """``function`` (a ``math`` function) applied value by value, as a float array."""
    shape = np.broadcast_shapes(*(np.shape(a) for a in arrays))
    flat = [np.broadcast_to(a, shape).ravel().tolist() for a in arrays]
    out = np.fromiter(map(function, *flat), dtype=float, count=math.prod(shape))
    return out.reshape(shape)


def _square(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``x * x`` and its exact rounding error (Dekker's product; no overflow for |x| < 1).

    In place where it can be (four temporaries for seven passes): the order of the scalar
    ``((high * high - p) + 2 * (high * low)) + low * low`` is kept, so the bits are its.
    """
    c = _SPLIT * x
    high = c - x
    np.subtract(c, high, out=high)  # high = c - (c - x)
    low = x - high
    p = x * x
    err = high * high
    err -= p
    np.multiply(high, low, out=c)
    c *= 2.0
    err += c
    np.multiply(low, low, out=low)
    err += low
    return p, err


def _hypot_port(x: np.ndarray, y: np.ndarray, big: np.ndarray | None = None) -> np.ndarray:
    """CPython's ``vector_norm`` for two finite values whose larger is a normal double.

    Scale by the power of two that brings the larger into [0.5, 1) (exact), square exactly,
    sum with compensation from 1.0, take the square root and correct it by one Newton step
    on the residual, then scale back: CPython's steps in its order, so the same rounding
    (written with ``out=`` to spare the temporaries; each comment gives the scalar step).
    ``big``, if given, is ``max(|x|, |y|)`` already computed, and is overwritten.
    """
    if big is None:
        big = np.maximum(np.abs(x), np.abs(y))
    exponent = big.view(np.int64)
    exponent >>= 52
    np.subtract(2045, exponent, out=exponent)
    exponent <<= 52
    scale = exponent.view(np.float64)  # 2^-e with frexp(big) = (m, e)
    px, lx = _square(x * scale)
    py, ly = _square(y * scale)
    s1 = 1.0 + px
    frac2 = 1.0 - s1
    frac2 += px  # frac2 = (1 - s1) + px
    s2 = s1 + py
    np.subtract(s1, s2, out=s1)
    s1 += py
    frac2 += s1  # frac2 += (s1 - s2) + py
    frac1 = lx
    frac1 += ly  # frac1 = lx + ly
    h = s2 - 1.0
    total = frac1 + frac2
    h += total
    np.sqrt(h, out=h)  # h = sqrt(s2 - 1 + (frac1 + frac2))
    hh, hl = _square(h)  # dl_mul(-h, h) is the negated exact square of h
    s3 = s2 - hh
    np.subtract(s2, s3, out=s2)
    s2 -= hh
    frac2 += s2  # frac2 += (s2 - s3) - hh
    frac1 -= hl
    s3 -= 1.0
    np.add(frac1, frac2, out=frac1)
    s3 += frac1  # s3 - 1 + (frac1 + frac2)
    np.multiply(2.0, h, out=total)
    s3 /= total
    h += s3  # h += (s3 - 1 + (frac1 + frac2)) / (2 h)
    h /= scale
    return h


def hypot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``math.hypot`` elementwise, bit for bit (see the module doc)."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    if not exact().hypot_port:
        return mapped(math.hypot, x, y)
    big = np.abs(x)
    np.maximum(big, np.abs(y), out=big)
    # Zero, subnormal, huge and non-finite values take CPython's special cases: math itself.
    # (The bounds on big are checked by two reductions: NaN fails both comparisons.)
    if big.size and big.min() >= 2.0**-1021 and big.max() < 2.0**1021:
        return _hypot_port(x, y, big)
    odd = ~((big >= 2.0**-1021) & (big < 2.0**1021))
    if not odd.any():
        return _hypot_port(x, y, big)
    out = np.empty(x.shape)
    normal = ~odd
    out[normal] = _hypot_port(x[normal], y[normal])
    out[odd] = mapped(math.hypot, x[odd], y[odd])
    return out


def _float_power(x: np.ndarray, y: Any) -> np.ndarray:
    # ``x ** y`` on Python floats is the C library's pow (``x ** 2`` differs from ``x * x`` in
    # the last bit for about one value in a thousand); float_power with an array exponent
    # calls pow itself, where numpy's power turns a scalar 2 into a square and may use SIMD.
    x = np.asarray(x, dtype=float)
    return np.float_power(x, np.broadcast_to(np.asarray(y, dtype=float), x.shape))


class Libm:
    """The ``math`` functions as array functions, each numpy's ufunc where it is exact.

    Attributes:
        asin, asinh, acos, atan2, sin, cos, tan: ``f(array, ...) -> array``, bit for bit
            ``math``'s.
        pow: ``x ** y`` as Python computes it for floats (the C library's ``pow``).
        hypot_port: Whether the numpy port of ``math.hypot`` agreed on the probe.
        native: Names of the functions that use numpy's ufunc (the rest map ``math``'s).
    """

    def __init__(self) -> None:
        rng = np.random.default_rng(20240613)
        unit = rng.uniform(-1.0, 1.0, _PROBE_SIZE)
        wide = rng.standard_normal(_PROBE_SIZE) * np.exp(rng.uniform(-8.0, 8.0, _PROBE_SIZE))
        angle = rng.uniform(-7.0, 7.0, _PROBE_SIZE)
        table: tuple[tuple[str, np.ufunc, Callable[..., float], tuple[np.ndarray, ...]], ...] = (
            ("asin", np.arcsin, math.asin, (unit,)),
            ("acos", np.arccos, math.acos, (unit,)),
            ("asinh", np.arcsinh, math.asinh, (wide,)),
            ("atan2", np.arctan2, math.atan2, (wide, wide[::-1].copy())),
            ("sin", np.sin, math.sin, (angle,)),
            ("cos", np.cos, math.cos, (angle,)),
            ("tan", np.tan, math.tan, (angle,)),
            ("pow", _float_power, math.pow, (np.abs(wide), rng.uniform(-3.0, 3.0, _PROBE_SIZE))),
        )
        self.native: list[str] = []
        for name, ufunc, function, args in table:
            same = np.array_equal(ufunc(*args), mapped(function, *args))
            if same:
                self.native.append(name)
            setattr(self, name, ufunc if same else functools.partial(mapped, function))
        a, b = wide, wide[::-1].copy()
        self.hypot_port = bool(np.array_equal(_hypot_port(a, b), mapped(math.hypot, a, b)))

    asin: Callable[[np.ndarray], np.ndarray]
    acos: Callable[[np.ndarray], np.ndarray]
    asinh: Callable[[np.ndarray], np.ndarray]
    atan2: Callable[[np.ndarray, np.ndarray], np.ndarray]
    sin: Callable[[np.ndarray], np.ndarray]
    cos: Callable[[np.ndarray], np.ndarray]
    tan: Callable[[np.ndarray], np.ndarray]
    pow: Callable[[np.ndarray, Any], np.ndarray]


@functools.cache
def exact() -> Libm:
    """The probed functions (probed once per process, on first use)."""
    return Libm()
