"""Argument checks at the harness's boundaries: numbers, counts and intervals.

Each check names the argument, says what was expected and what was given; a value of the wrong
type is a ``TypeError``, a value out of range a ``ValueError``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["count", "interval", "number"]


def number(
    name: str,
    value: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    open_low: bool = False,
) -> float:
    """``value`` as a finite float within the bounds (``low`` exclusive with ``open_low``).

    Raises:
        TypeError: Not a number (a bool is not one).
        ValueError: Not finite, or out of bounds.
    """
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name}: expected a number, got {value!r}")
    number = float(value)
    bad = (
        not math.isfinite(number)
        or (low is not None and (number <= low if open_low else number < low))
        or (high is not None and number > high)
    )
    if bad:
        bounds = []
        if low is not None:
            bounds.append(f"{'>' if open_low else '>='} {low}")
        if high is not None:
            bounds.append(f"<= {high}")
        raise ValueError(f"{name}: expected a finite number {' and '.join(bounds)}, got {value!r}")
    return number


def count(name: str, value: Any, *, low: int = 0) -> int:
    """``value`` as an int >= ``low``.

    Raises:
        TypeError: Not an integer (a bool is not one).
        ValueError: Below ``low``.
    """
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name}: expected an integer, got {value!r}")
    if value < low:
        raise ValueError(f"{name}: expected an integer >= {low}, got {value!r}")
    return int(value)


def interval(
    name: str, value: Sequence[float], *, low: float, high: float | None = None
) -> tuple[float, float]:
    """``value`` as a ``(low, high)`` pair of numbers within the bounds, low <= high.

    Raises:
        TypeError: Not a pair of numbers.
        ValueError: Out of bounds, or low > high.
    """
    try:
        lo, hi = value  # type: ignore[misc]
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name}: expected a (low, high) pair, got {value!r}") from exc
    lo = number(f"{name}[0]", lo, low=low, high=high)
    hi = number(f"{name}[1]", hi, low=low, high=high)
    if lo > hi:
        raise ValueError(f"{name}: expected low <= high, got {value!r}")
    return lo, hi
