"""Cyclic coordinate descent (CCD), the classic joint-by-joint IK baseline.

One iteration (sweep) visits the joints from the last to the base; at each it rotates the
rest of the chain about that joint so that the tip points straight at the target (Wang & Chen
1991, "A combined optimization method for solving the inverse kinematics problem of
mechanical manipulators"). Rotations keep link lengths; obstacles are not avoided.

The inner loop runs on Python floats and rotates with the cosine and sine built from the two
direction vectors (no trigonometric calls): for chains of a few links this beats numpy.
With joint limits each rotation is clamped at the joint's limits (clamped CCD), which needs
the joint's current angle and so two ``atan2`` per joint and sweep.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np
import numpy.typing as npt

from .chain import stretched_pose
from .limits import JointLimits, wrap
from .problem import (
    BASELINE_TOL,
    Problem,
    finish,
    make_problem,
    option,
    tolerance,
    unknown_options,
)
from .result import IKResult

__all__ = ["ccd"]

# A sweep that changes the tip error by less than this fraction of the chain's length has
# reached a fixed point (for example the inner disc of a dominant-link chain).
_STALL_FRACTION = 1e-13


def ccd(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
    tol: float | None = None,
    max_iter: int = 5000,
    joint_limits: Any = None,
    base_angle: float = math.pi / 2,
    **options: Any,
) -> IKResult:
    """Cyclic coordinate descent; obstacles are not avoided, only measured.

    With ``joint_limits`` this is clamped CCD: each joint's rotation is cut short where its
    relative angle would leave its limits, so every pose the sweeps visit is within them.

    Args:
        joints: Start pose (m, 2) [link units]; row 0 is the fixed base.
        target: Target (2,) [link units].
        obstacles: Capsules/floor; ignored by the solve but reported in ``clearance`` (a
            reached pose that collides, with them or with itself, is ``BLOCKED``).
        link_radius: Radius of the link capsules for the clearance [link units].
        tol: Tip-to-target tolerance [link units]; default 2e-7 times the chain's length
            (1e-6 on the paper's arm).
        max_iter: Most sweeps (one rotation per joint each). CCD converges linearly and
            crawls where the chain must straighten: on the paper's arm random reachable
            targets need a median of ~6 sweeps for 1e-6, targets within 3 % of full reach a
            median of ~1300, and 5000 sweeps still leave ~12 % of those unreached (10000: 4 %).
        joint_limits: ``[(low, high), ...]`` per link on the relative angles [rad], or None.
        base_angle: Direction of the first link at relative angle 0 [rad].
        **options: None other; unknown names raise.

    Returns:
        The result; ``UNREACHABLE`` with the arm stretched toward a target beyond reach (no
        sweep), or with the best folded pose for a target inside the inner disc of a
        dominant-link chain. ``info["stalled"]`` says the sweeps stopped at a fixed point.

    Raises:
        BezierIKError: Bad joints, target, obstacles, limits or options.
    """
    unknown_options("ccd", options, ("max_iter", "tol"))
    max_iter = option("ccd", "max_iter", max_iter, int, low=1)
    problem = make_problem(
        joints, target, obstacles, link_radius, joint_limits=joint_limits, base_angle=base_angle
    )
    tol = tolerance("ccd", tol, problem, BASELINE_TOL)
    if problem.distance >= problem.total:
        # Full stretch is the exact answer on the boundary (where CCD converges only
        # sublinearly) and the closest pose beyond it.
        direction = (problem.target - problem.base) / problem.distance
        pose = stretched_pose(problem.base, problem.lengths, direction)
        return finish(
            problem,
            pose,
            solver="ccd",
            iterations=0,
            tol=tol,
            unreachable=problem.beyond_reach(tol),
        )
    xs = [float(v) for v in problem.joints[:, 0]]
    ys = [float(v) for v in problem.joints[:, 1]]
    iterations, error, stalled = _sweeps(problem, xs, ys, tol, max_iter)
    return finish(
        problem,
        np.column_stack([xs, ys]),
        solver="ccd",
        iterations=iterations,
        tol=tol,
        unreachable=problem.inside_inner_disc(tol),
        converged=error <= tol,
        info={"stalled": stalled},
    )


def _sweeps(
    problem: Problem, xs: list[float], ys: list[float], tol: float, max_iter: int
) -> tuple[int, float, bool]:
    """Sweep until the tip is within ``tol``, a fixed point, or ``max_iter``; moves xs, ys."""
    n = problem.n_links
    tx, ty = float(problem.target[0]), float(problem.target[1])
    limits = problem.limits
    stall = _STALL_FRACTION * problem.total
    error = math.hypot(xs[n] - tx, ys[n] - ty)
    iterations = 0
    while error > tol and iterations < max_iter:
        iterations += 1
        for i in range(n - 1, -1, -1):
            px = xs[i]
            py = ys[i]
            ex = xs[n] - px
            ey = ys[n] - py
            gx = tx - px
            gy = ty - py
            norm = math.hypot(ex, ey) * math.hypot(gx, gy)
            if norm == 0.0:  # tip or target on this joint: any rotation is as good
                continue
            c = (ex * gx + ey * gy) / norm
            s = (ex * gy - ey * gx) / norm
            if limits is not None:
                c, s = _clamped(problem, limits, xs, ys, i, c, s)
            for j in range(i + 1, n + 1):
                dx = xs[j] - px
                dy = ys[j] - py
                xs[j] = px + c * dx - s * dy
                ys[j] = py + s * dx + c * dy
        new_error = math.hypot(xs[n] - tx, ys[n] - ty)
        if new_error > tol and abs(new_error - error) <= stall:
            return iterations, new_error, True
        error = new_error
    return iterations, error, False


def _clamped(  # noqa: PLR0917 (hot path: plain floats)
    problem: Problem,
    limits: JointLimits,
    xs: list[float],
    ys: list[float],
    i: int,
    c: float,
    s: float,
) -> tuple[float, float]:
    """The rotation (cos, sin) of joint ``i``, cut short at the joint's limits."""
    before = math.atan2(ys[i] - ys[i - 1], xs[i] - xs[i - 1]) if i > 0 else problem.base_angle
    angle = limits.represent(i, wrap(math.atan2(ys[i + 1] - ys[i], xs[i + 1] - xs[i]) - before))
    turn = math.atan2(s, c)
    allowed = limits.clamp(i, angle + turn) - angle
    if allowed == turn:
        return c, s
    return math.cos(allowed), math.sin(allowed)
