"""Curve families of the exact Bezier solver: each turns (problem, side, P1 position) into a pose.

See :mod:`bezier_ik.bezier` for the method. Every family returns a :class:`Candidate` whose
joints keep every link length exactly (to rounding); ``joints is None`` when the family cannot
hold the chain, and ``converged`` says whether its root finder met machine precision.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .chain import stretched_pose
from .problem import Problem, finish
from .result import IKResult

__all__ = [
    "Candidate",
    "Frame",
    "arc_candidate",
    "bend_side",
    "candidate_result",
    "exact_candidates",
    "fold_candidate",
    "folded_candidate",
    "frame",
    "quadratic_candidate",
    "straight_candidate",
]

_EPS = 2.220446049250313e-16


@dataclass(frozen=True)
class Candidate:
    """One exact pose on one curve, before it is measured against obstacles.

    Attributes:
        joints: Joint positions (m, 2), or ``None`` when the family cannot hold the chain.
        curve: ``"quadratic"``, ``"arc"``, ``"fold"``, ``"straight"`` or ``"folded"``.
        control_points: (3, 2) control points of the (rational) quadratic Bezier, or ``None``.
        weight: Weight of P1 (1 for the polynomial quadratic).
        evaluations: Residual evaluations spent.
        converged: Whether the root finder met its tolerance within the budget.
        info: Curve parameters (P1 height and position, side, arc geometry).
    """

    joints: np.ndarray | None
    curve: str
    control_points: np.ndarray | None = None
    weight: float = 1.0
    evaluations: int = 0
    converged: bool = True
    info: dict[str, Any] | None = None


# --------------------------------------------------------------------------- root finding


def _brent(f: Any, a: float, b: float, fa: float, fb: float, xtol: float, max_iter: int):
    """Brent's method on a bracket with ``fa * fb <= 0``; returns (x, fx, evaluations, ok)."""
    if fa == 0.0:
        return a, fa, 0, True
    if fb == 0.0:
        return b, fb, 0, True
    c, fc = a, fa
    d = e = b - a
    for k in range(1, max_iter + 1):
        if (fb > 0) == (fc > 0):
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol1 = 2.0 * _EPS * abs(b) + 0.5 * xtol
        xm = 0.5 * (c - b)
        if abs(xm) <= tol1 or fb == 0.0:
            return b, fb, k - 1, True
        if abs(e) >= tol1 and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p, q = 2.0 * xm * s, 1.0 - s
            else:
                q, r = fa / fc, fb / fc
                p = s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0:
                q = -q
            p = abs(p)
            if 2.0 * p < min(3.0 * xm * q - abs(tol1 * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = xm
        else:
            d = e = xm
        a, fa = b, fb
        b += d if abs(d) > tol1 else math.copysign(tol1, xm)
        fb = f(b)
    return b, fb, max_iter, False


# --------------------------------------------------------------------------- quadratic


def _quadratic_h_interval(a: float) -> tuple[float, float] | None:
    """Heights ``h / D`` for which every chord crossing on the parabola is unique.

    With ``x = (h / D)^2`` the condition at ``t = 0`` reads
    ``4 x^2 - (8 + 4a - 8a^2) x + a^2 (1 - 2a)^2 < 0`` (or ``v.B >= 0``).
    """
    b = 8.0 + 4.0 * a - 8.0 * a * a
    c = a * a * (1.0 - 2.0 * a) ** 2
    disc = b * b - 16.0 * c
    if disc <= 0:
        return None
    root = math.sqrt(disc)
    x_hi = (b + root) / 8.0
    x_lo = max(0.0, (b - root) / 8.0)
    if 0.0 <= a <= 0.5:
        x_lo = 0.0  # there v.B >= 0 for small h as well: the whole [0, x_hi) is safe
    margin = 1e-9
    return math.sqrt(x_lo) * (1.0 + margin), math.sqrt(x_hi) * (1.0 - margin)


def _chord_walk(
    px: float, py: float, tx: float, lengths: Sequence[float], guesses: list[float]
) -> tuple[float, float, bool, list[float]]:
    """Walk the chain along the local-frame parabola P0=(0,0), P1=(px,py), P2=(tx,0).

    Each step solves ``|C(t + s) - C(t)| = d`` for ``s > 0`` by Newton on the distance, kept
    inside a bracket; ``guesses`` holds the previous call's steps (warm start) and is updated.

    Returns:
        ``(t_tip, dt_tip/dpy, valid, ts)``: the tip's curve parameter, its derivative with
        respect to P1's height (implicit differentiation along the walk), whether every
        crossing was the first one on a strictly increasing stretch of distance (so that the
        walk is continuous in ``py``), and the joint parameters (m values, first 0).
    """
    bx, by = tx - 2.0 * px, -2.0 * py  # B = P0 - 2 P1 + P2 (P0 at the origin)
    bb = bx * bx + by * by
    sqrt = math.sqrt
    t = 0.0
    tau = 0.0  # dt/dpy
    valid = True
    ts = [0.0]
    for i, d in enumerate(lengths):
        # Tangent C'(t) = 2 P1 + 2 t B.
        vx, vy = 2.0 * (px + t * bx), 2.0 * (py + t * by)
        vv = vx * vx + vy * vy
        vb = vx * bx + vy * by
        s = guesses[i]
        if s <= 0.0:
            if vv > 0.0:
                s = d / sqrt(vv)
                s *= max(0.5, 1.0 - s * vb / vv)  # second order: |s v + s^2 B| ~ d
            else:
                s = sqrt(d / sqrt(bb))
        lo, hi = 0.0, math.inf
        for _ in range(60):
            # w = s v + s^2 B; |w|^2 = s^2 vv + 2 s^3 vb + s^4 bb
            s2 = s * s
            dist = sqrt(s2 * (vv + 2.0 * s * vb + s2 * bb))
            g = dist - d
            if g < 0.0:
                lo = s
            elif g > 0.0:
                hi = s
            else:
                break
            slope = s * (vv + 3.0 * s * vb + 2.0 * s2 * bb) / dist if dist > 0.0 else 0.0
            if slope > 0.0:
                step = g / slope
                if abs(step) <= 4.0 * _EPS * s:
                    break  # converged: the correction is below rounding
                new = s - step
            else:
                new = -1.0
            if not (lo < new < hi):
                new = 0.5 * (lo + hi) if hi < math.inf else 2.0 * max(s, lo)
            s = new
        guesses[i] = s
        # Distance from C(t) grows along the curve while 2 bb s^2 + 3 vb s + vv > 0.
        if vb < 0.0 and bb > 0.0:
            disc = 9.0 * vb * vb - 8.0 * bb * vv
            if disc >= 0.0 and s >= (-3.0 * vb - math.sqrt(disc)) / (4.0 * bb):
                valid = False
        # Implicit derivative of the crossing with respect to py (F = |w|^2 - d^2 = 0).
        t2 = t + s
        wx, wy = s * vx + s * s * bx, s * vy + s * s * by
        v2x, v2y = vx + 2.0 * s * bx, vy + 2.0 * s * by  # C'(t + s)
        f_s = wx * v2x + wy * v2y
        f_t = wx * (v2x - vx) + wy * (v2y - vy)
        f_h = wy * (2.0 * t2 * (1.0 - t2) - 2.0 * t * (1.0 - t))
        if f_s <= 0.0:
            valid = False
            f_s = max(f_s, 1e-300)
        tau += -(f_t * tau + f_h) / f_s
        t = t2
        ts.append(t)
    return t, tau, valid, ts


@dataclass(frozen=True)
class Frame:
    """The base->target frame in Python floats: origin, unit ``u`` to the target, normal ``n``.

    ``n`` is the left normal of ``u`` times ``side``, so local ``(x, y)`` maps to the world as
    ``origin + x u + y n`` and the curve bulges toward local +y.
    """

    ox: float
    oy: float
    ux: float
    uy: float
    nx: float
    ny: float
    dist: float
    side: int

    def world(self, x: float, y: float) -> tuple[float, float]:
        """Local coordinates to world coordinates."""
        return (self.ox + x * self.ux + y * self.nx, self.oy + x * self.uy + y * self.ny)

    def points(self, local: Iterable[tuple[float, float]]) -> np.ndarray:
        """Local points to a world (k, 2) array."""
        return np.array([self.world(x, y) for x, y in local])


def frame(problem: Problem, side: int) -> Frame:
    """The base->target frame bending to ``side`` (+1 left, -1 right)."""
    ox, oy = problem.base.tolist()
    tx, ty = problem.target.tolist()
    dist = math.hypot(tx - ox, ty - oy)
    if dist > 0.0:
        ux, uy = (tx - ox) / dist, (ty - oy) / dist
    else:
        ux, uy = _fallback_direction(problem)
    return Frame(ox, oy, ux, uy, -side * uy, side * ux, dist, side)


def _fallback_direction(problem: Problem) -> tuple[float, float]:
    """Direction used when the target is on the base: toward the current tip, else up."""
    ox, oy = problem.base.tolist()
    for x, y in problem.joints.tolist()[:0:-1]:
        norm = math.hypot(x - ox, y - oy)
        if norm > 1e-12 * problem.total:
            return (x - ox) / norm, (y - oy) / norm
    return 0.0, 1.0


def bend_side(problem: Problem) -> int:
    """The side (+1 left, -1 right of base->target) on which the arm bends.

    The side on which the current arm lies: the sign of the sum of every joint's signed
    distance from the base->target line. For the paper's start (an arm off the line only
    through its end effector) that is the end effector's side, where the paper puts P1; for a
    bent arm it is the side of its bulge, which stays put while the target moves along the
    arm's tip (tracking), where the tip's own side would flicker. A chain lying entirely on the
    line bends to the left (counter-clockwise of the base->target direction).
    """
    f = frame(problem, 1)
    total = 0.0
    for x, y in problem.joints.tolist()[1:]:
        total += f.ux * (y - f.oy) - f.uy * (x - f.ox)
    if abs(total) <= 1e-12 * problem.total * problem.n_links:
        return 1
    return 1 if total > 0 else -1


def _control(problem: Problem, f: Frame, px: float, py: float) -> np.ndarray:
    return np.array([problem.base.tolist(), f.world(px, py), problem.target.tolist()])


def _parabola_length(px: float, py: float, tx: float) -> float:
    """Closed-form arc length of the local-frame parabola P0=(0,0), P1=(px,py), P2=(tx,0)."""
    ax, ay = px, py  # A = P1 - P0
    bx, by = tx - 2.0 * px, -2.0 * py  # B = P0 - 2 P1 + P2
    b2 = bx * bx + by * by
    a2 = ax * ax + ay * ay
    if b2 <= 1e-300:
        return 2.0 * math.sqrt(a2)
    ab = ax * bx + ay * by
    m = max(0.0, a2 / b2 - (ab / b2) ** 2)

    def primitive(w: float) -> float:
        # 2 * integral of sqrt(w^2 + m) dw, with asinh in place of log(w + root): stable for
        # negative w and equal up to a constant that cancels in the difference below.
        if m <= 0.0:
            return w * abs(w)
        return w * math.sqrt(w * w + m) + m * math.asinh(w / math.sqrt(m))

    u0 = ab / b2
    return math.sqrt(b2) * (primitive(1.0 + u0) - primitive(u0))


def _height_for_length(px: float, tx: float, length: float, cap: float) -> float:
    """P1 height at which the parabola's arc length is about ``length`` (a starting guess).

    The two-chord polyline P0 -> C(1/2) -> P2 is shorter than the arc, so the height at which
    it has the wanted length (a point on an ellipse with foci P0 and P2, in closed form) is an
    upper bound; a few regula falsi steps on the closed-form arc length refine it to 1e-3.
    """
    cx = 0.5 * px + 0.25 * tx  # C(1/2) = P1 / 2 + P2 / 4 along the line
    half_minor = math.sqrt(max(0.0, 0.25 * (length * length - tx * tx)))
    r = (cx - 0.5 * tx) / (0.5 * length)
    hi = min(cap, 2.0 * half_minor * math.sqrt(max(0.0, 1.0 - r * r)))
    f_hi = _parabola_length(px, hi, tx) - length
    if f_hi <= 0.0:
        return hi
    lo, f_lo = 0.0, _parabola_length(px, 0.0, tx) - length
    if f_lo >= 0.0:
        return 0.0
    side = 0
    h = hi
    for _ in range(40):
        h = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        f = _parabola_length(px, h, tx) - length
        if abs(f) <= 1e-3 * length:  # a starting guess: Newton does the rest
            break
        if f > 0.0:
            hi, f_hi = h, f
            if side == 1:
                f_lo *= 0.5
            side = 1
        else:
            lo, f_lo = h, f
            if side == -1:
                f_hi *= 0.5
            side = -1
    return h


def quadratic_candidate(
    problem: Problem,
    side: int,
    along: float,
    max_iter: int,
    h_bounds: tuple[float, float] | None = None,
    warm: dict[str, Any] | None = None,
) -> Candidate:
    """Exact pose on the paper's quadratic Bezier with P1 at ``along * D`` on the line.

    P1's height ``h`` is found by safeguarded Newton on ``t_tip(h) - 1``, started where the
    parabola's arc length equals the chain's length (the chord sum is a little shorter, so the
    root lies just above). Every evaluation checks that each crossing is the first one on a
    strictly increasing stretch of distance (see module doc); an invalid walk ends the search
    in this family, so that the residual is continuous wherever the search has been.

    Args:
        problem: The problem.
        side: +1 to bend left of base->target, -1 right.
        along: P1's position along the base->target line, as a fraction of ``D``.
        max_iter: Residual-evaluation budget.
        h_bounds: Optional interval of P1 heights ``h / D`` to search within (obstacle search).
        warm: Optional state shared by a sequence of nearby solves (the obstacle search): the
            last solution's P1 height and chord steps start the next solve.
    """
    fr = frame(problem, side)
    dist = fr.dist
    if dist <= 1e-9 * problem.total:
        return Candidate(None, "quadratic")
    interval = _quadratic_h_interval(along)
    if interval is None:
        return Candidate(None, "quadratic")
    lo = interval[0] * dist
    # At h = 2L the parabola is longer than 2L: a valid walk ends before the target.
    cap = 2.0 * problem.total
    if h_bounds is not None:
        lo, cap = max(lo, h_bounds[0] * dist), min(cap, h_bounds[1] * dist)
        if lo >= cap:
            return Candidate(None, "quadratic")
    lengths = problem.lengths.tolist()
    guesses = list(warm["steps"]) if warm else [0.0] * len(lengths)
    px = along * dist
    count = 0

    last: list[Any] = [None, None]  # the last walk: its height and joint parameters

    def residual(h: float) -> tuple[float, float, bool]:
        nonlocal count
        count += 1
        t_tip, dt, ok, ts = _chord_walk(px, h, dist, lengths, guesses)
        last[0], last[1] = h, ts
        return t_tip - 1.0, dt, ok

    if lo > 0.0 or not 0.0 <= along <= 0.5:
        f_lo, _, ok_lo = residual(lo)
        if not (ok_lo and f_lo > 0.0):
            return Candidate(None, "quadratic", evaluations=count)
    # else: at h = 0 the curve is the segment itself, traversed forward: the chain, longer
    # than D, walks past the target, so t_tip - 1 > 0 there.
    hi = math.inf
    if warm:
        h = min(max(warm["next"], lo), cap)
    else:
        h = min(max(_height_for_length(px, dist, problem.total, cap), lo), cap)
    if h <= lo:
        h = lo + 0.5 * (cap - lo)
    converged = False
    while count < max_iter:
        f, df, ok = residual(h)
        if not ok:
            break  # outside the continuous region: leave this family
        if f == 0.0:
            converged = True
            break
        if f > 0.0:
            lo = h
        else:
            hi = h
        new = h - f / df if df < 0.0 else math.nan
        if not lo < new < min(hi, cap):
            if hi < math.inf:
                new = 0.5 * (lo + hi)
            elif h >= cap:
                break  # still too short at the cap
            else:
                new = min(2.0 * h, cap)
        if abs(new - h) <= 4.0 * _EPS * abs(new) or (hi < math.inf and hi - lo <= 4.0 * _EPS * hi):
            # A collapsed bracket with a large residual is a jump, not a root.
            converged = abs(f) <= 1e-12
            break
        h = new
    if not converged:
        return Candidate(None, "quadratic", evaluations=count, converged=False)
    if last[0] == h:
        ts, valid = last[1], True  # the search ended on a valid walk at this very height
    else:
        _, _, valid, ts = _chord_walk(px, h, dist, lengths, guesses)
        count += 1
    if warm is not None:
        # Predict the next solve's height from the last two (the search moves P1 steadily).
        previous = warm.get("height")
        warm["next"] = 2.0 * h - previous if previous is not None else h
        warm["height"], warm["steps"] = h, list(guesses)
    py = h
    joints = fr.points((2 * t * (1 - t) * px + t * t * dist, 2 * t * (1 - t) * py) for t in ts)
    return Candidate(
        joints,
        "quadratic",
        _control(problem, fr, px, py),
        1.0,
        count,
        valid,
        {"p1_along": along, "p1_height": py, "side": side},
    )


# --------------------------------------------------------------------------- circular arc


def arc_candidate(problem: Problem, side: int, max_iter: int) -> Candidate:
    """Exact pose on the circular arc through base and target (a rational quadratic Bezier).

    Chord ``d_i`` of a circle of radius ``R`` subtends ``2 asin(d_i / 2R)``; the joints fit when
    these angles add up to the arc angle ``theta`` from base to target. When the target is at
    least as far as the longest link, the unknown is ``theta`` itself, over ``(0, 2 pi)``: minor
    arcs, the semicircle, then major arcs, one continuous family with
    ``R = D / (2 sin(theta / 2))``. Closer targets leave a gap of radii that the longest link
    cannot span; there the unknown is ``x = 1 / 2R`` on the major arcs.
    """
    f = frame(problem, side)
    dist = f.dist
    lengths = problem.lengths.tolist()
    d_max = max(lengths)
    count = 0
    two_pi = 2.0 * math.pi
    asin = math.asin
    if dist >= d_max:
        ratios = [d / dist for d in lengths]

        def excess(theta: float) -> float:  # (chord angles - theta) / theta
            nonlocal count
            count += 1
            if theta <= 0.0:
                return problem.total / dist - 1.0
            half_sin = math.sin(0.5 * theta)
            acc = 0.0
            for r in ratios:
                acc += asin(min(1.0, r * half_sin))
            return (2.0 * acc - theta) / theta

        theta, _, _, ok = _brent(
            excess, 0.0, two_pi, problem.total / dist - 1.0, -1.0, 1e-15, max_iter
        )
        half_sin = math.sin(0.5 * theta)
        steps = [2.0 * asin(min(1.0, r * half_sin)) for r in ratios]
        radius = dist / (2.0 * half_sin)
    else:

        def major(x: float) -> float:
            nonlocal count
            count += 1
            acc = asin(min(1.0, dist * x))
            for d in lengths:
                acc += asin(min(1.0, d * x))
            return 2.0 * acc - two_pi

        x_max = 1.0 / d_max
        g_top = major(x_max)
        if g_top < 0.0:
            return Candidate(None, "arc", evaluations=count)
        x, _, _, ok = _brent(major, 0.0, x_max, -two_pi, g_top, 1e-18, max_iter)
        if x <= 0.0:
            return Candidate(None, "arc", evaluations=count, converged=False)
        steps = [2.0 * asin(min(1.0, d * x)) for d in lengths]
        radius = 0.5 / x
        theta = two_pi - 2.0 * asin(min(1.0, dist * x))
    half = 0.5 * dist
    cy = -radius * math.cos(0.5 * theta)  # centre below the chord for minor arcs, above for major
    start = math.atan2(-cy, -half)
    angles = [start]
    for step in steps:
        angles.append(angles[-1] - step)  # clockwise in the local frame: over the bulge
    joints = f.points((half + radius * math.cos(a), cy + radius * math.sin(a)) for a in angles)
    weight = math.cos(0.5 * theta)
    control = None
    if dist > 0.0 and abs(weight) > 1e-9:
        control = _control(problem, f, half, half * math.tan(0.5 * theta))
    # World angles: the local frame is the world frame rotated by atan2(u), reflected if side < 0.
    base_angle = math.atan2(f.uy, f.ux)
    info = {
        "arc": {
            "center": np.array(f.world(half, cy)),
            "radius": radius,
            "start": base_angle + side * start,
            "sweep": side * (angles[-1] - angles[0]),
        },
        "side": side,
        "arc_angle": theta,
    }
    return Candidate(joints, "arc", control, weight, count, ok, info)


# --------------------------------------------------------------------------- exact fold


def _reach(lengths: Sequence[float]) -> tuple[float, float]:
    total = math.fsum(lengths)
    return max(0.0, 2.0 * max(lengths) - total), total


def fold_candidate(problem: Problem, side: int) -> Candidate:
    """Exact pose by successive circle-circle intersections (no curve); always succeeds.

    Joint ``i + 1`` is placed at distance ``d_i`` from joint ``i`` and at a distance ``rho`` from
    the target that the rest of the chain can span, ``rho`` chosen proportionally to the rest's
    share of the chain and clamped to the feasible interval; each joint goes to the ``side`` of
    the line from the previous joint to the target.
    """
    lengths = problem.lengths.tolist()
    f = frame(problem, side)
    tx, ty = problem.target.tolist()
    px, py = f.ox, f.oy
    joints = [(px, py)]
    for i in range(len(lengths) - 1):
        d = lengths[i]
        r_lo, r_hi = _reach(lengths[i + 1 :])
        dist = math.hypot(tx - px, ty - py)
        lo, hi = max(r_lo, abs(dist - d)), min(r_hi, dist + d)
        # Keep rho off the ends of its interval when it has room: there the two circles only
        # touch, and the intersection would amplify rounding to sqrt(eps).
        inset = 0.1 * (hi - lo) if hi > lo else 0.0
        rho = (
            min(max(dist * r_hi / (r_hi + d), lo + inset), hi - inset)
            if lo <= hi
            else 0.5 * (lo + hi)
        )
        if dist > 1e-15 * problem.total:
            ex, ey = (tx - px) / dist, (ty - py) / dist
            along = (d * d - rho * rho + dist * dist) / (2.0 * dist)
        else:
            ex, ey, along = f.ux, f.uy, 0.0
        off = math.sqrt(max(0.0, (d - along) * (d + along)))
        px, py = px + along * ex - side * off * ey, py + along * ey + side * off * ex
        joints.append((px, py))
    dist = math.hypot(tx - px, ty - py)
    ex, ey = ((tx - px) / dist, (ty - py) / dist) if dist > 0 else (f.ux, f.uy)
    joints.append((px + lengths[-1] * ex, py + lengths[-1] * ey))
    return Candidate(np.array(joints), "fold", info={"side": side})


# --------------------------------------------------------------------------- boundary poses


def straight_candidate(problem: Problem) -> Candidate:
    """The chain stretched toward the target (on or beyond the outer boundary)."""
    f = frame(problem, 1)
    return Candidate(
        stretched_pose(problem.base, problem.lengths, np.array([f.ux, f.uy])), "straight"
    )


def folded_candidate(problem: Problem) -> Candidate:
    """The chain folded flat toward the target: the closest pose inside the inner disc."""
    f = frame(problem, 1)
    lengths = problem.lengths
    signs = -np.ones(len(lengths))
    signs[int(np.argmax(lengths))] = 1.0
    offsets = np.concatenate([[0.0], np.cumsum(signs * lengths)])
    return Candidate(problem.base + offsets[:, None] * np.array([f.ux, f.uy]), "folded")


# --------------------------------------------------------------------------- selection


def exact_candidates(
    problem: Problem, *, side: int, along: float, curve: str, max_iter: int
) -> tuple[Candidate, list[Candidate]]:
    """The default exact pose for one side and P1 position, and the families tried before it."""
    tried: list[Candidate] = []
    families = ("quadratic", "arc", "fold") if curve == "auto" else (curve,)
    for family in families:
        if family == "quadratic":
            cand = quadratic_candidate(problem, side, along, max_iter)
        elif family == "arc":
            cand = arc_candidate(problem, side, max_iter)
        else:
            cand = fold_candidate(problem, side)
        if cand.joints is not None and cand.converged:
            return cand, tried
        tried.append(cand)
    return Candidate(None, curve, evaluations=sum(c.evaluations for c in tried)), tried


def candidate_result(
    problem: Problem,
    cand: Candidate,
    *,
    solver: str,
    tol: float,
    min_clearance: float,
    evaluations: int,
    tried: Iterable[str] = (),
    extra: dict[str, Any] | None = None,
    blocked: bool = False,
) -> IKResult:
    """Measure a candidate pose and wrap it as an :class:`IKResult`."""
    joints = np.array(cand.joints)
    joints[0] = problem.base  # the base is fixed exactly, whatever rounding the curve did
    info: dict[str, Any] = dict(cand.info or {})
    info["weights"] = (1.0, cand.weight, 1.0)
    info["families_tried"] = tuple(tried)
    if extra:
        info.update(extra)
    return finish(
        problem,
        joints,
        solver=solver,
        iterations=evaluations,
        tol=tol,
        converged=cand.converged,
        min_clearance=min_clearance,
        blocked=blocked,
        control_points=cand.control_points,
        curve=cand.curve,
        info=info,
    )
