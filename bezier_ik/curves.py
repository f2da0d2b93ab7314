"""Quadratic Bezier curves, their rational (conic) form, and sampling for drawing.

The paper's curve is the polynomial quadratic Bezier

    C(t) = (1 - t)^2 P0 + 2 t (1 - t) P1 + t^2 P2,

which is the rational quadratic Bezier with weights (1, w, 1) at w = 1. Other weights give the
other conics through P0 and P2 tangent to the control polygon: w = cos(theta / 2) is the circular
arc of central angle theta, and a negative w the complementary (major) arc. In homogeneous form,
with the numerator control q = w P1,

    C(t) = [(1 - t)^2 P0 + 2 t (1 - t) q + t^2 P2] / [(1 - t)^2 + 2 t (1 - t) w + t^2],

the same curves stay defined through w = 0 (the semicircle, P1 at infinity): the exact solver's
blend (``IKResult.curve == "blend"``) records its curve so, in ``info["conic"]``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "arc_points",
    "homogeneous_quadratic_bezier",
    "quadratic_bezier",
    "rational_quadratic_bezier",
    "sample_curve",
]


def quadratic_bezier(control_points: npt.ArrayLike, t: npt.ArrayLike) -> np.ndarray:
    """Points of the polynomial quadratic Bezier curve, equation (9) of the paper.

    Args:
        control_points: P0, P1, P2, shape (3, 2).
        t: Curve parameters, any shape; values outside [0, 1] extend the parabola.

    Returns:
        Points, shape ``t.shape + (2,)``.
    """
    p = np.asarray(control_points, dtype=float)
    t = np.asarray(t, dtype=float)[..., None]
    return (1 - t) ** 2 * p[0] + 2 * t * (1 - t) * p[1] + t**2 * p[2]


def rational_quadratic_bezier(
    control_points: npt.ArrayLike, weight: float, t: npt.ArrayLike
) -> np.ndarray:
    """Points of the rational quadratic Bezier with weights (1, ``weight``, 1).

    Args:
        control_points: P0, P1, P2, shape (3, 2).
        weight: Weight of P1; 1 gives :func:`quadratic_bezier`, and ``weight > -1`` keeps the
            denominator positive on [0, 1].
        t: Curve parameters, any shape.
    """
    p = np.asarray(control_points, dtype=float)
    t = np.asarray(t, dtype=float)[..., None]
    b0, b1, b2 = (1 - t) ** 2, 2 * t * (1 - t) * weight, t**2
    return (b0 * p[0] + b1 * p[1] + b2 * p[2]) / (b0 + b1 + b2)


def homogeneous_quadratic_bezier(
    p0: npt.ArrayLike, q: npt.ArrayLike, p2: npt.ArrayLike, weight: float, t: npt.ArrayLike
) -> np.ndarray:
    """Points of the rational quadratic Bezier in homogeneous form (numerator control ``q``).

    Args:
        p0: Start point, shape (2,).
        q: Numerator control ``weight * P1``, shape (2,); finite for every weight.
        p2: End point, shape (2,).
        weight: Weight of P1; ``weight > -1`` keeps the denominator positive on [0, 1].
        t: Curve parameters, any shape.

    Returns:
        Points, shape ``t.shape + (2,)``.
    """
    t = np.asarray(t, dtype=float)[..., None]
    b0, b1, b2 = (1 - t) ** 2, 2 * t * (1 - t), t**2
    num = b0 * np.asarray(p0, dtype=float) + b1 * np.asarray(q, dtype=float)
    num = num + b2 * np.asarray(p2, dtype=float)
    return num / (b0 + b1 * weight + b2)


def arc_points(
    center: npt.ArrayLike, radius: float, start: float, sweep: float, n: int
) -> np.ndarray:
    """``n`` points on a circular arc from angle ``start`` over ``sweep`` [rad], shape (n, 2)."""
    angles = start + sweep * np.linspace(0.0, 1.0, n)
    return np.asarray(center, dtype=float) + radius * np.column_stack(
        [np.cos(angles), np.sin(angles)]
    )


def sample_curve(
    info: Mapping[str, Any], control_points: np.ndarray | None, n: int = 100
) -> np.ndarray | None:
    """Sample the curve a Bezier solver placed the joints on, for drawing.

    Args:
        info: The result's ``info`` mapping (``weights``; ``arc`` for circular arcs, ``conic``
            for blends).
        control_points: The result's control points, or ``None``.
        n: Number of samples.

    Returns:
        Points (n, 2) from the base to the target, or ``None`` when the pose lies on no curve.
    """
    arc = info.get("arc")
    if arc is not None:
        return arc_points(arc["center"], arc["radius"], arc["start"], arc["sweep"], n)
    if control_points is None:
        return None
    conic = info.get("conic")
    if conic is not None:
        t = np.linspace(0.0, 1.0, n)
        p = np.asarray(control_points, dtype=float)
        return homogeneous_quadratic_bezier(p[0], conic["q"], p[2], float(conic["weight"]), t)
    weight = float(info.get("weights", (1.0, 1.0, 1.0))[1])
    t = np.linspace(0.0, 1.0, n)
    if weight == 1.0:
        return quadratic_bezier(control_points, t)
    return rational_quadratic_bezier(control_points, weight, t)
