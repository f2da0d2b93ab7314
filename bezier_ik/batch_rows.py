"""Rows still iterating: the working set of a vectorised loop, and Python's ``min``/``max``.

A root finder vectorised over rows stops each row where the scalar one would, so the rows of
a loop finish at different steps. :class:`Working` holds the per-row arrays of the rows still
going and drops the finished ones (index compaction), so that a step costs what its live
rows cost; ``index`` maps them back to the rows of the batch.

:func:`py_min` and :func:`py_max` are Python's two-argument ``min`` and ``max`` elementwise,
NaN rules included (``min(a, b)`` is ``b`` only when ``b < a``), for the places where the
scalar code's choice must be repeated exactly.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["Working", "choose", "lanes", "py_max", "py_min"]


def py_min(a: Any, b: Any) -> np.ndarray:
    """Python's ``min(a, b)`` elementwise: ``b`` where ``b < a``, else ``a``."""
    return np.where(b < a, b, a)


def py_max(a: Any, b: Any) -> np.ndarray:
    """Python's ``max(a, b)`` elementwise: ``b`` where ``b > a``, else ``a``."""
    return np.where(b > a, b, a)


def lanes(mask: np.ndarray) -> np.ndarray:
    """A boolean mask as int64 lanes for :func:`choose`: -1 (every bit set) where True, else 0."""
    return np.negative(mask, dtype=np.int64)


def choose(lane: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
    """``b[...] = np.where(lane, a, b)`` in place, for float64 ``a``/``b`` and int64 ``lane``.

    ``lane`` is -1 (every bit set) or 0 per row (:func:`lanes`, or a sign bit spread by an
    arithmetic shift): the select is three bitwise passes that copy the bits exactly, NaN and
    signed zeros included, without the per-element branch that makes ``np.where`` and
    ``np.copyto(where=)`` several times slower than arithmetic on a mixed mask.
    """
    bits = b.view(np.int64)
    diff = np.bitwise_xor(a.view(np.int64), bits)
    diff &= lane
    bits ^= diff


class Working:
    """The live rows of a loop: their indices and their per-row arrays (by name).

    Args:
        index: Indices (k,) of the live rows in the arrays the loop writes back to.
        **values: Per-row 1-D arrays of length k, lists of them, or anything else (shared:
            kept as is; a shared value must not be a 1-D array of length k).
    """

    def __init__(self, index: np.ndarray, **values: Any) -> None:
        self.index = index
        self.values = values

    def __len__(self) -> int:
        return len(self.index)

    def __getattr__(self, name: str) -> Any:
        try:
            return self.__dict__["values"][name]
        except KeyError:
            raise AttributeError(name) from None

    def set(self, **values: Any) -> None:
        """Replace (or add) per-row values of the live rows."""
        self.values.update(values)

    def keep(self, mask: np.ndarray) -> None:
        """Drop the rows where ``mask`` is False."""
        n = len(self.index)
        if mask.all():
            return
        pick = np.flatnonzero(mask)
        self.index = self.index[pick]
        for name, value in self.values.items():
            self.values[name] = _take(value, pick, n)


def _take(value: Any, pick: np.ndarray, n: int) -> Any:
    if isinstance(value, np.ndarray) and value.ndim == 1 and len(value) == n:
        return value[pick]
    if isinstance(value, list):
        return [_take(v, pick, n) for v in value]
    return value
