"""Solver options: unknown names and numeric values, checked with messages that say why.

Every solver checks its options here before any work, so that a wrong name lists the valid
ones and a wrong value names what was expected and what was given.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from .errors import InvalidOptionError

__all__ = ["option", "unknown_options"]


def unknown_options(solver: str, options: Mapping[str, Any], valid: Iterable[str]) -> None:
    """Reject options a solver does not know.

    Raises:
        InvalidOptionError: Naming the unknown option and listing the valid ones.
    """
    valid = sorted(valid)
    for name in options:
        if name not in valid:
            raise InvalidOptionError(
                f"{solver}: unknown option {name!r}; valid options: {', '.join(valid)}",
                name,
                options[name],
                valid,
            )


def option(
    solver: str,
    name: str,
    value: Any,
    kind: type,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
) -> Any:
    """Check one numeric option's type and range and return it converted.

    Raises:
        InvalidOptionError: Wrong type, NaN, or out of range.
    """
    expected = "an integer" if kind is int else "a number"
    bounds = []
    if low is not None:
        bounds.append(f"{'>' if low_open else '>='} {low}")
    if high is not None:
        bounds.append(f"<= {high}")
    wanted = expected + (" " + " and ".join(bounds) if bounds else "")
    if isinstance(value, bool) or (kind is int and not isinstance(value, int | np.integer)):
        raise InvalidOptionError(f"{solver}: {name} expected {wanted}, got {value!r}", name, value)
    try:
        converted = kind(value)
    except (TypeError, ValueError) as exc:
        raise InvalidOptionError(
            f"{solver}: {name} expected {wanted}, got {value!r}", name, value
        ) from exc
    bad = (
        (kind is float and not math.isfinite(converted))
        or (low is not None and (converted <= low if low_open else converted < low))
        or (high is not None and converted > high)
    )
    if bad:
        raise InvalidOptionError(f"{solver}: {name} expected {wanted}, got {value!r}", name, value)
    return converted
