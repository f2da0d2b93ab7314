"""FABRIK: forward and backward reaching IK, and the passes its obstacle variant shares.

:func:`fabrik` is Aristidou & Lasenby's method (2011, "FABRIK: A fast, iterative solver for the
Inverse Kinematics problem"): each iteration places the tip on the target and walks the chain
back to the base (forward pass), then pins the base and walks out to the tip (backward pass),
keeping every link's length. With joint limits both passes turn each repositioned link into
its joint's range (constrained FABRIK). :mod:`bezier_ik.fabrik_obstacles` runs the same passes
with a link-clearing step after each placed link.

The inner loops run on Python floats: for chains of a few links they beat numpy, whose
per-call overhead dominates arrays this small.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable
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

__all__ = ["fabrik"]

# An iteration that changes the tip error by less than this fraction of the chain's length has
# reached a fixed point (the inner disc of a dominant-link chain, or a pose obstacles pin down).
_STALL_FRACTION = 1e-13

# With obstacles, rotations and reaching passes can settle into a slow cycle instead of a fixed
# point: an attempt that has not cut its error by 10 % in 50 iterations is stalled. (Plain
# FABRIK's slowest steady convergence, near full reach, still gains ~40 % per 50.)
_WINDOW = 50
_WINDOW_GAIN = 0.9


def at_or_beyond_reach(problem: Problem) -> bool:
    # At exactly full stretch FABRIK (like every iterative method) converges only sublinearly;
    # the stretched pose is the exact answer there and beyond it the closest pose.
    return problem.distance >= problem.total


def stretched(problem: Problem, solver: str, tol: float) -> IKResult:
    direction = (problem.target - problem.base) / problem.distance
    pose = stretched_pose(problem.base, problem.lengths, direction)
    return finish(
        problem,
        pose,
        solver=solver,
        iterations=0,
        tol=tol,
        unreachable=problem.beyond_reach(tol),
    )


def settings(
    solver: str, tol: Any, max_iter: Any, options: dict[str, Any], valid: Iterable[str]
) -> tuple[float, int]:
    unknown_options(solver, options, valid)
    return (
        None if tol is None else option(solver, "tol", tol, float, low=0.0, low_open=True),
        option(solver, "max_iter", max_iter, int, low=1),
    )


Clear = Callable[[list[float], list[float], int, int, int], int]
"""``clear(xs, ys, pivot, moving, link)``: rotate joint ``moving`` about ``pivot`` until link
``link`` is clear; 1 if it rotated, else 0 (:mod:`bezier_ik.fabrik_obstacles`)."""


@dataclasses.dataclass
class _Passes:
    """What the reaching passes of one solve need, and the link rotations they made."""

    lengths: list[float]
    clear: Clear | None
    limits: JointLimits | None
    base_angle: float
    rotations: int = 0


def _forward_pass(xs: list[float], ys: list[float], tx: float, ty: float, c: _Passes) -> None:
    """Pin the tip on the target and walk to the base.

    Joint ``i`` moves onto the line from joint ``i + 1`` (just placed), one link length away;
    with limits, link ``i`` then turns into the range that joint ``i + 1``'s limits allow
    against the link placed before it (the base joint's own limit is the backward pass's).
    """
    lengths = c.lengths
    n = len(lengths)
    px, py = tx, ty
    xs[n] = tx
    ys[n] = ty
    for i in range(n - 1, -1, -1):
        dx = xs[i] - px
        dy = ys[i] - py
        r = math.hypot(dx, dy)
        if r > 0.0:
            f = lengths[i] / r
            px += dx * f
            py += dy * f
        else:  # coincident joints: any direction keeps the length
            py += lengths[i]
        if c.limits is not None and i < n - 1:
            after = math.atan2(ys[i + 2] - ys[i + 1], xs[i + 2] - xs[i + 1])
            psi = math.atan2(ys[i + 1] - py, xs[i + 1] - px)
            angle = c.limits.represent(i + 1, wrap(after - psi))
            allowed = c.limits.clamp(i + 1, angle)
            if allowed != angle:
                psi = after - allowed
                px = xs[i + 1] - lengths[i] * math.cos(psi)
                py = ys[i + 1] - lengths[i] * math.sin(psi)
        xs[i] = px
        ys[i] = py
        if c.clear is not None:
            c.rotations += c.clear(xs, ys, i + 1, i, i)
            px, py = xs[i], ys[i]


def _backward_pass(
    xs: list[float], ys: list[float], bx: float, by: float, c: _Passes
) -> tuple[float, float]:
    """Pin the base and walk out to the tip; with limits each link turns into its joint's range.

    Returns the tip.
    """
    lengths = c.lengths
    px, py = bx, by
    xs[0] = bx
    ys[0] = by
    before = c.base_angle
    for i in range(len(lengths)):
        dx = xs[i + 1] - px
        dy = ys[i + 1] - py
        r = math.hypot(dx, dy)
        if r > 0.0:
            f = lengths[i] / r
            qx, qy = px + dx * f, py + dy * f
        else:
            qx, qy = px, py + lengths[i]
        if c.limits is not None:
            psi = math.atan2(qy - py, qx - px)
            angle = c.limits.represent(i, wrap(psi - before))
            allowed = c.limits.clamp(i, angle)
            if allowed != angle:
                psi = before + allowed
                qx, qy = px + lengths[i] * math.cos(psi), py + lengths[i] * math.sin(psi)
            before = psi
        xs[i + 1] = qx
        ys[i + 1] = qy
        if c.clear is not None:
            c.rotations += c.clear(xs, ys, i, i + 1, i)
            qx, qy = xs[i + 1], ys[i + 1]
            if c.limits is not None:
                before = math.atan2(qy - py, qx - px)
        px, py = qx, qy
    return px, py


def solve_passes(
    problem: Problem, *, solver: str, tol: float, max_iter: int, clear: Clear | None = None
) -> IKResult:
    """Iterate forward and backward passes until ``tol``, a fixed point, or ``max_iter``.

    With ``clear`` (obstacles) an iteration is also stalled when 50 of them cut the error by
    less than 10 %, and ``info["rotations"]`` counts the link rotations.
    """
    xs = [float(v) for v in problem.joints[:, 0]]
    ys = [float(v) for v in problem.joints[:, 1]]
    passes = _Passes([float(v) for v in problem.lengths], clear, problem.limits, problem.base_angle)
    n = problem.n_links
    bx, by = xs[0], ys[0]
    tx, ty = float(problem.target[0]), float(problem.target[1])
    stall = _STALL_FRACTION * problem.total
    error = math.hypot(xs[n] - tx, ys[n] - ty)
    window_error = error
    iterations = 0
    stalled = False
    while error > tol and iterations < max_iter:
        iterations += 1
        _forward_pass(xs, ys, tx, ty, passes)
        px, py = _backward_pass(xs, ys, bx, by, passes)
        new_error = math.hypot(px - tx, py - ty)
        if new_error > tol and abs(new_error - error) <= stall:
            error = new_error
            stalled = True
            break
        error = new_error
        if clear is not None and iterations % _WINDOW == 0:
            if error > _WINDOW_GAIN * window_error:
                stalled = True
                break
            window_error = error
    info: dict[str, Any] = {"stalled": stalled}
    if clear is not None:
        info["rotations"] = passes.rotations
    return finish(
        problem,
        np.column_stack([xs, ys]),
        solver=solver,
        iterations=iterations,
        tol=tol,
        unreachable=problem.inside_inner_disc(tol),
        converged=error <= tol,
        info=info,
    )


def fabrik(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
    tol: float | None = None,
    max_iter: int = 2000,
    joint_limits: Any = None,
    base_angle: float = math.pi / 2,
    **options: Any,
) -> IKResult:
    """FABRIK (Aristidou & Lasenby 2011); obstacles are not avoided, only measured.

    With ``joint_limits`` this is constrained FABRIK: in both passes each repositioned link
    is turned into the range its joint's limits allow against the link already placed (in
    the backward pass, from the base out, the base joint's against ``base_angle``), so the
    pose after every iteration is within the limits.

    Args:
        joints: Start pose (m, 2) [link units]; row 0 is the fixed base.
        target: Target (2,) [link units].
        obstacles: Capsules/floor; ignored by the solve but reported in ``clearance`` (a
            reached pose that collides, with them or with itself, is ``BLOCKED``).
        link_radius: Radius of the link capsules for the clearance [link units].
        tol: Tip-to-target tolerance [link units]; default 2e-7 times the chain's length
            (1e-6 on the paper's arm).
        max_iter: Most iterations; one iteration is a forward plus a backward pass. FABRIK
            converges linearly: on the paper's arm random reachable targets need a median of
            ~7 iterations for 1e-6, but targets within 3 % of full reach a median of ~150 and
            up to ~1500 (500 left 16 % of those unreached, 2000 none).
        joint_limits: ``[(low, high), ...]`` per link on the relative angles [rad], or None.
        base_angle: Direction of the first link at relative angle 0 [rad].
        **options: None other; unknown names raise.

    Returns:
        The result; ``UNREACHABLE`` with the arm stretched toward a target beyond reach (no
        iteration), or with the best folded pose for a target inside the inner disc of a
        dominant-link chain. ``info["stalled"]`` says the iteration stopped at a fixed point.

    Raises:
        BezierIKError: Bad joints, target, obstacles or options.
    """
    tol, max_iter = settings("fabrik", tol, max_iter, options, ("tol", "max_iter"))
    problem = make_problem(
        joints, target, obstacles, link_radius, joint_limits=joint_limits, base_angle=base_angle
    )
    tol = tolerance("fabrik", tol, problem, BASELINE_TOL)
    if at_or_beyond_reach(problem):
        return stretched(problem, "fabrik", tol)
    return solve_passes(problem, solver="fabrik", tol=tol, max_iter=max_iter)
