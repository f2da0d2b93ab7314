"""One loop of the Jacobian baselines and its steps: forward kinematics, direction, clamps.

See :mod:`bezier_ik.jacobian` for the methods. A step, in order: forward kinematics from the
link directions; the tip's error vector clamped to ``max_step`` (Buss's target clamping); the
joint change from the method's inverse of the 2 x n Jacobian (column j is
``z x (tip - joint_j)``); the change scaled so that no joint turns more than ``max_angle``
(Buss's joint-change clamp); and, with joint limits, the clamping loop: a joint whose change
would leave its limits moves exactly to the limit and drops out of the Jacobian, and the free
joints re-solve what is left of the error, until every joint is within its limits (at most
one round per joint). All 2 x 2 algebra is closed-form on Python floats.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .chain import absolute_angles
from .limits import JointLimits, wrap
from .problem import Problem, finish
from .result import IKResult

__all__ = ["DLS", "PINV", "TRANSPOSE", "Method", "run"]

TRANSPOSE, PINV, DLS = 0, 1, 2

# A step whose largest joint change is below this has stalled (singular or at a fixed point).
_STALL_ANGLE = 1e-14  # [rad]


@dataclass(frozen=True)
class Method:
    """How one Jacobian solver steps.

    Attributes:
        kind: :data:`TRANSPOSE`, :data:`PINV` or :data:`DLS`.
        param: lambda^2 [link units^2] (DLS), the singular-value cut-off (pinv), else 0.
        max_step: Longest error vector used in one step [link units].
        max_angle: Largest joint change in one step [rad].
    """

    kind: int
    param: float
    max_step: float
    max_angle: float


def _pinv_solve(  # noqa: PLR0917 (hot path: plain floats)
    a: float, b: float, c: float, ex: float, ey: float, cutoff: float
) -> tuple[float, float]:
    """``(J J^T)^+ e`` for ``J J^T = [[a, b], [b, c]]``, dropping small singular values.

    A singular value sigma of J is the square root of an eigenvalue of J J^T; those below
    ``cutoff`` times the largest are treated as zero (Buss's threshold).
    """
    half_trace = 0.5 * (a + c)
    root = math.hypot(0.5 * (a - c), b)
    big = half_trace + root
    small = half_trace - root
    if big <= 0.0:
        return 0.0, 0.0
    if small > cutoff * cutoff * big:
        det = a * c - b * b
        return (c * ex - b * ey) / det, (a * ey - b * ex) / det
    # Rank one: keep the eigenvector of the large eigenvalue only.
    if abs(b) > 0.0 or a != c:
        vx, vy = (b, big - a) if abs(big - a) > abs(big - c) else (big - c, b)
    else:
        vx, vy = 1.0, 0.0
    norm = math.hypot(vx, vy)
    vx /= norm
    vy /= norm
    k = (vx * ex + vy * ey) / big
    return k * vx, k * vy


def _direction(  # noqa: PLR0917 (hot path: plain floats)
    m: Method, jx: list[float], jy: list[float], ex: float, ey: float, free: list[bool] | None
) -> list[float]:
    """The joint change of the method for error ``(ex, ey)``, over the ``free`` joints only."""
    n = len(jx)
    cols = range(n) if free is None else [j for j in range(n) if free[j]]
    d = [0.0] * n
    if m.kind == TRANSPOSE:
        ux = uy = 0.0
        for j in cols:
            d[j] = jx[j] * ex + jy[j] * ey
            ux += jx[j] * d[j]
            uy += jy[j] * d[j]
        norm = ux * ux + uy * uy
        # Buss's step length: the alpha that best matches J (alpha J^T e) to e.
        alpha = (ex * ux + ey * uy) / norm if norm > 0.0 else 0.0
        for j in cols:
            d[j] *= alpha
        return d
    a = b = c = 0.0
    for j in cols:
        a += jx[j] * jx[j]
        b += jx[j] * jy[j]
        c += jy[j] * jy[j]
    if m.kind == DLS:
        a += m.param
        c += m.param
        det = a * c - b * b
        fx = (c * ex - b * ey) / det
        fy = (a * ey - b * ex) / det
    else:
        fx, fy = _pinv_solve(a, b, c, ex, ey, m.param)
    for j in cols:
        d[j] = jx[j] * fx + jy[j] * fy
    return d


def _scaled(d: list[float], max_angle: float) -> list[float]:
    biggest = max(abs(v) for v in d)
    if biggest > max_angle:
        scale = max_angle / biggest
        return [v * scale for v in d]
    return d


def _clamped_step(  # noqa: PLR0917 (hot path: plain floats)
    m: Method,
    jx: list[float],
    jy: list[float],
    ex: float,
    ey: float,
    angles: list[float],
    limits: JointLimits,
) -> list[float]:
    """The clamping loop: the step that keeps every joint within its limits (module doc)."""
    n = len(jx)
    free = [True] * n
    fixed = [0.0] * n
    d = _scaled(_direction(m, jx, jy, ex, ey, None), m.max_angle)
    for _ in range(n):
        hit = [
            j for j in range(n) if free[j] and limits.clamp(j, angles[j] + d[j]) != angles[j] + d[j]
        ]
        if not hit:
            break
        for j in hit:
            free[j] = False
            fixed[j] = limits.clamp(j, angles[j] + d[j]) - angles[j]
            ex -= jx[j] * fixed[j]  # what the clamped joint still does is no longer asked
            ey -= jy[j] * fixed[j]
        if not any(free):
            d = [0.0] * n
            break
        d = _scaled(_direction(m, jx, jy, ex, ey, free), m.max_angle)
    # A final guard: rounding must not carry a free joint past its limit either.
    return [
        limits.clamp(j, angles[j] + (d[j] if free[j] else fixed[j])) - angles[j] for j in range(n)
    ]


def run(problem: Problem, *, solver: str, method: Method, tol: float, max_iter: int) -> IKResult:
    """Step until the tip is within ``tol``, the steps stall, or ``max_iter`` steps."""
    n = problem.n_links
    lengths = [float(v) for v in problem.lengths]
    phi = [float(v) for v in absolute_angles(problem.joints)]  # link directions [rad]
    limits = problem.limits
    bx, by = float(problem.base[0]), float(problem.base[1])
    tx, ty = float(problem.target[0]), float(problem.target[1])
    xs = [0.0] * (n + 1)
    ys = [0.0] * (n + 1)
    best = ([], [], math.inf)
    iterations = 0
    stalled = False
    while True:
        x, y = bx, by
        xs[0], ys[0] = x, y
        for i in range(n):
            x += lengths[i] * math.cos(phi[i])
            y += lengths[i] * math.sin(phi[i])
            xs[i + 1], ys[i + 1] = x, y
        ex, ey = tx - x, ty - y
        error = math.hypot(ex, ey)
        if error < best[2]:  # clamped steps can overshoot and cycle: keep the best pose
            best = (list(xs), list(ys), error)
        if error <= tol or iterations >= max_iter or stalled:
            break
        iterations += 1
        if error > method.max_step:
            ex, ey = ex * method.max_step / error, ey * method.max_step / error
        jx = [ys[j] - y for j in range(n)]
        jy = [x - xs[j] for j in range(n)]
        if limits is None:
            d = _scaled(_direction(method, jx, jy, ex, ey, None), method.max_angle)
        else:
            before = [problem.base_angle, *phi[:-1]]
            angles = [
                limits.represent(k, wrap(p - q))
                for k, (p, q) in enumerate(zip(phi, before, strict=True))
            ]
            d = _clamped_step(method, jx, jy, ex, ey, angles, limits)
        stalled = max(abs(v) for v in d) < _STALL_ANGLE
        turn = 0.0
        for i in range(n):  # relative angle changes accumulate along the chain
            turn += d[i]
            phi[i] += turn
    return finish(
        problem,
        np.column_stack([best[0], best[1]]),
        solver=solver,
        iterations=iterations,
        tol=tol,
        unreachable=problem.inside_inner_disc(tol),
        converged=best[2] <= tol,
        info={"stalled": stalled and error > tol},
    )
