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

__all__ = ["Working", "py_max", "py_min"]


def py_min(a: Any, b: Any) -> np.ndarray:
    """Python's ``min(a, b)`` elementwise: ``b`` where ``b < a``, else ``a``."""
    return np.where(b < a, b, a)


def py_max(a: Any, b: Any) -> np.ndarray:
    """Python's ``max(a, b)`` elementwise: ``b`` where ``b > a``, else ``a``."""
    return np.where(b > a, b, a)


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
