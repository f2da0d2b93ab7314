"""Joint limits: one ``(low, high)`` pair per link on the relative joint angles.

The angles are those of :func:`bezier_ik.relative_angles`: the first measured from
``base_angle`` (default pi/2, the paper's arm standing straight up at zero), each later one
from the previous link, counter-clockwise positive, wrapped to (-pi, pi]. Limits therefore lie
within [-pi, pi]; ``(-pi, pi)`` leaves a joint free. A pose is within its limits when no angle
is more than :data:`LIMIT_TOL` outside its pair (rounding of positions computed from clamped
angles, not a slack a solver may use).

Rules for bad input (each an :class:`~bezier_ik.InvalidOptionError` that names what was
expected and what was given): not one pair per link, a pair that is not two numbers, NaN,
``low > high``, a bound outside [-pi, pi], a non-finite ``base_angle``, and a start pose
outside its limits (every solver starts from it; the clamped baselines could not keep it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from .errors import InvalidOptionError

__all__ = [
    "LIMIT_TOL",
    "JointLimits",
    "as_base_angle",
    "as_joint_limits",
    "link_angles",
    "wrap",
]

LIMIT_TOL = 1e-9
"""How far [rad] an angle may lie outside its limits and still count as within them."""

_PI = math.pi
_TWO_PI = 2.0 * math.pi


def wrap(angle: float) -> float:
    """An angle wrapped to (-pi, pi] [rad], as :func:`bezier_ik.relative_angles` does."""
    wrapped = (angle + _PI) % _TWO_PI - _PI
    return wrapped + _TWO_PI if wrapped <= -_PI else wrapped


def link_angles(rows: Sequence[Sequence[float]], base_angle: float) -> list[float]:
    """Relative joint angles of a pose given as Python floats (``joints.tolist()``) [rad]."""
    out = []
    previous = base_angle
    atan2, pi, two_pi = math.atan2, _PI, _TWO_PI
    for a, b in zip(rows, rows[1:], strict=False):
        absolute = atan2(b[1] - a[1], b[0] - a[0])
        wrapped = (absolute - previous + pi) % two_pi - pi  # wrap(), inlined: every solve
        out.append(wrapped + two_pi if wrapped <= -pi else wrapped)
        previous = absolute
    return out


@dataclass(frozen=True)
class JointLimits:
    """Validated limits, one pair per link [rad].

    Attributes:
        low: Lower bounds (n_links,) [rad].
        high: Upper bounds (n_links,) [rad].
    """

    low: tuple[float, ...]
    high: tuple[float, ...]

    def represent(self, k: int, angle: float) -> float:
        """``angle`` or ``angle +- 2 pi``: whichever lies within joint ``k``'s limits, or nearest.

        Angles are wrapped to (-pi, pi], so a joint at +pi can read as -pi + eps after
        rounding; limits that reach +-pi must not see that as the far end of the circle.
        """
        low, high = self.low[k], self.high[k]
        if low <= angle <= high:
            return angle
        best, worst = angle, max(low - angle, angle - high)
        for other in (angle + _TWO_PI, angle - _TWO_PI):
            e = max(low - other, other - high)
            if e < worst:
                best, worst = other, e
        return best

    def excess(self, angles: Sequence[float]) -> tuple[float, int]:
        """Largest amount [rad] by which an angle leaves its limits, and that joint's index.

        Negative when every angle lies strictly inside its limits; each angle is read as its
        :meth:`represent` (so +pi and -pi are the same joint position).
        """
        worst, joint = -math.inf, -1
        for k, (angle, lo, hi) in enumerate(zip(angles, self.low, self.high, strict=True)):
            # represent() and max() inlined (this runs on every measured pose): an angle
            # within its limits is itself; max(x, y) is y only where y > x.
            a = angle if lo <= angle <= hi else self.represent(k, angle)
            e, above = lo - a, a - hi
            if above > e:  # noqa: PLR1730 (max()'s rule without its call)
                e = above
            if e > worst:
                worst, joint = e, k
        return worst, joint

    def clamp(self, k: int, angle: float) -> float:
        """Angle ``angle`` of joint ``k`` clamped into its limits [rad]."""
        return min(max(angle, self.low[k]), self.high[k])

    def as_pairs(self) -> tuple[tuple[float, float], ...]:
        """The limits as ``((low, high), ...)``."""
        return tuple(zip(self.low, self.high, strict=True))


def as_base_angle(value: Any) -> float:
    """Validate ``base_angle`` (the direction of the first link at angle 0) [rad].

    Raises:
        InvalidOptionError: Not a finite number.
    """
    try:
        angle = float(value)
    except (TypeError, ValueError):
        angle = math.nan
    if isinstance(value, bool) or not math.isfinite(angle):
        raise InvalidOptionError(
            f"base_angle: expected a finite number [rad], got {value!r}", "base_angle", value
        )
    return angle


def _pair(k: int, item: Any, given: Any) -> tuple[float, float]:
    expected = "a pair (low, high) of numbers with -pi <= low <= high <= pi [rad]"
    try:
        if type(item) in (list, tuple) and len(item) == 2:
            low, high = float(item[0]), float(item[1])  # the usual pair: the same conversions
        else:
            low, high = (float(v) for v in item)
    except (TypeError, ValueError) as exc:
        raise InvalidOptionError(
            f"joint_limits[{k}]: expected {expected}, got {item!r}", "joint_limits", given
        ) from exc
    if not (-_PI <= low <= high <= _PI):  # False for NaN as well
        raise InvalidOptionError(
            f"joint_limits[{k}]: expected {expected}, got ({low!r}, {high!r})",
            "joint_limits",
            given,
        )
    return low, high


def as_joint_limits(
    value: Any, n_links: int, start: Sequence[Sequence[float]] | None, base_angle: float
) -> JointLimits | None:
    """Validate ``joint_limits`` for a chain of ``n_links`` links; ``None`` means no limits.

    Args:
        value: ``[(low, high), ...]``, one pair per link [rad], or ``None``.
        n_links: Number of links.
        start: The start pose as Python floats, checked against the limits (None: unchecked).
        base_angle: Direction of the first link at angle 0 [rad].

    Raises:
        InvalidOptionError: See the module doc for the rules.
    """
    if value is None:
        return None
    try:
        items = list(value)
    except TypeError as exc:
        raise InvalidOptionError(
            f"joint_limits: expected {n_links} (low, high) pairs [rad], one per link, got "
            f"{value!r}",
            "joint_limits",
            value,
        ) from exc
    if len(items) != n_links:
        raise InvalidOptionError(
            f"joint_limits: expected {n_links} (low, high) pairs [rad], one per link, got "
            f"{len(items)}: {value!r}",
            "joint_limits",
            value,
        )
    pairs = [_pair(k, item, value) for k, item in enumerate(items)]
    lows, highs = zip(*pairs, strict=True)
    limits = JointLimits(lows, highs)
    if start is not None:
        angles = link_angles(start, base_angle)
        excess, k = limits.excess(angles)
        if excess > LIMIT_TOL:
            raise InvalidOptionError(
                f"joint_limits: expected a start pose within its limits, got joint {k} at "
                f"{angles[k]:.6g} rad outside [{limits.low[k]:.6g}, {limits.high[k]:.6g}] "
                f"(base_angle {base_angle:.6g} rad)",
                "joint_limits",
                value,
            )
    return limits
