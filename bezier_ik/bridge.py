"""The exact fold that takes over from the circular arc without a jump, where no arc holds a chain.

The arc through base and target holds a chain with longest link ``d_k`` while its chord angles
``2 asin(d_i / 2R)`` can close the circle, ``2R >= d_k``. At ``2R = d_k`` the longest link is
a diameter and the closing condition ``2 asin(D / d_k) + pi + sum_{i != k} 2 asin(d_i / d_k)
= 2 pi`` gives, in closed form, the distance below which no arc exists:

    D_af = d_k cos(S),   S = sum_{i != k} asin(d_i / d_k)   (when S < pi / 2; else no such D),

(dominant-link chains near their inner disc, and chains with one long link and a few short ones
near the base). There the pose is a *fold*: joint ``i + 1`` at distance ``d_i`` from joint
``i``, at the *fold angle* ``psi_i`` from the direction to the target, on the bend side, and at
a distance from the target that the rest of the chain can span (an interval of angles, by the
law of cosines). The arc's own pose is such a fold: on a circle traversed one way, every later
joint lies on the arc's side of the chord from joint ``i`` to the target. So the bridge takes the
arc's fold angles at ``D_af`` (its last pose, in closed form) and clamps them into the feasible
intervals, less an inset that grows to 10 % of the interval as ``s = (D - r_min) / (D_af -
r_min)`` falls from 1 to 0 (away from tangent intersections, where a joint would move like a
square root). At ``D = D_af`` it *is* the arc's pose; every step (clamps, circle-circle
intersections at a positive distance) is continuous in the target, so the bridge moves
continuously and meets the arc without a jump. Fold angles, not distances to the target, are
the unknowns because near the base a distance fixes a joint's direction badly (``dpsi / drho
~ 1 / D``). Toward the inner disc the feasible intervals close on the one flat pose.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .frame import Candidate, frame
from .problem import Problem

__all__ = ["arc_boundary_angles", "arc_fold_distance", "bridge_candidate"]

_INSET = 0.1
"""Fraction of the feasible angle interval kept from its ends near the inner disc."""


def arc_fold_distance(lengths: Sequence[float]) -> float | None:
    """Smallest base-target distance ``D_af`` at which the arc holds the chain, or ``None``.

    ``None`` when the arc holds it at every distance (``S >= pi / 2``, see module doc).
    """
    d_max = max(lengths)
    k = list(lengths).index(d_max)
    s = math.fsum(math.asin(min(1.0, d / d_max)) for i, d in enumerate(lengths) if i != k)
    if s >= 0.5 * math.pi:
        return None
    return d_max * math.cos(s)


def arc_boundary_angles(lengths: Sequence[float], dist: float) -> list[float]:
    """Fold angles ``psi_0 .. psi_{m-3}`` [rad] of the arc pose with ``2R = d_max`` at ``dist``.

    The arc's pose at ``D = D_af``: joints on the circle of diameter ``d_max``, each link a
    chord, the longest one a diameter (local frame, bend side +1). ``psi_i`` is the angle at
    joint ``i`` between the direction to the target and the next link.
    """
    d_max = max(lengths)
    radius = 0.5 * d_max
    theta = 2.0 * math.pi - 2.0 * math.asin(min(1.0, dist / d_max))
    half = 0.5 * dist
    cy = -radius * math.cos(0.5 * theta)
    angle = math.atan2(-cy, -half)
    x, y = 0.0, 0.0
    out = []
    for d in lengths[:-2]:
        angle -= 2.0 * math.asin(min(1.0, d / d_max))
        nx, ny = half + radius * math.cos(angle), cy + radius * math.sin(angle)
        turn = math.atan2(ny - y, nx - x) - math.atan2(-y, dist - x)
        out.append(abs((turn + math.pi) % (2.0 * math.pi) - math.pi))
        x, y = nx, ny
    return out


def _reach(lengths: Sequence[float]) -> tuple[float, float]:
    total = math.fsum(lengths)
    return max(0.0, 2.0 * max(lengths) - total), total


def _angle_range(dist: float, d: float, lo: float, hi: float) -> tuple[float, float]:
    """Fold angles at which the next joint is ``lo`` and ``hi`` from the target (cosine law)."""

    def angle(rho: float) -> float:
        return math.acos(max(-1.0, min(1.0, (dist * dist + d * d - rho * rho) / (2.0 * dist * d))))

    return angle(lo), angle(max(lo, hi))


def bridge_candidate(problem: Problem, side: int, d_af: float) -> Candidate:
    """Exact fold pose for a target closer than ``d_af`` (see module doc); always succeeds."""
    lengths = problem.lengths.tolist()
    f = frame(problem, side)
    span = d_af - problem.r_min
    s = min(1.0, max(0.0, (f.dist - problem.r_min) / span)) if span > 0.0 else 1.0
    arc_psi = arc_boundary_angles(lengths, d_af)
    tx, ty = problem.target.tolist()
    px, py = f.ox, f.oy
    joints = [(px, py)]
    for i in range(len(lengths) - 1):
        d = lengths[i]
        r_lo, r_hi = _reach(lengths[i + 1 :])
        dist = math.hypot(tx - px, ty - py)
        if dist > 1e-15 * problem.total:
            ex, ey = (tx - px) / dist, (ty - py) / dist
            psi_lo, psi_hi = _angle_range(dist, d, max(r_lo, abs(dist - d)), min(r_hi, dist + d))
            if i < len(arc_psi):
                inset = (1.0 - s) * _INSET * (psi_hi - psi_lo)
                psi = min(max(arc_psi[i], psi_lo + inset), psi_hi - inset)
            else:  # the last joint but one: the last link must end on the target
                psi = psi_lo
        else:  # a joint on the target: any direction keeps the rest feasible
            ex, ey, psi = f.ux, f.uy, 0.5 * math.pi
        along, off = d * math.cos(psi), d * math.sin(psi)
        px, py = px + along * ex - side * off * ey, py + along * ey + side * off * ex
        joints.append((px, py))
    dist = math.hypot(tx - px, ty - py)
    ex, ey = ((tx - px) / dist, (ty - py) / dist) if dist > 0 else (f.ux, f.uy)
    joints.append((px + lengths[-1] * ex, py + lengths[-1] * ey))
    info = {"side": side, "arc_fold_distance": d_af, "bridge": s}
    return Candidate(np.array(joints), "bridge", info=info)
