"""The Bezier solver in exact mode: joints at exact chord distances, P1 found to machine precision.

The method is the paper's (quadratic Bezier from the base P0 through P1 to the target P2,
interior joints placed on the curve at link-length distances, P1 moved until the last link
fits), made exact, frame-invariant and whole-workspace:

* **Frame.** P1 lives in the base->target frame: ``P1 = P0 + a*D*u + h*n`` with ``u`` the unit
  vector to the target, ``D`` the distance, ``n`` the unit normal on the side the arm bends to,
  ``a`` the position along the line (option ``p1_along``, default 0.5: symmetric, the smoothest
  pose, cf. the paper's Fig. 5) and ``h >= 0`` the height that the root finder solves for.
  Rotating and translating the problem therefore rotates and translates the answer.
* **Side.** The curve bends toward the side of the base->target line on which the current arm
  lies: the sign of the sum of the joints' signed distances from that line. From the paper's
  straight start pose that is the side of the end effector (the paper starts P1 there); for a
  bent arm it is the side of its bulge, which does not flicker when the target moves along the
  tip (tracking). A chain lying on the line bends left (counter-clockwise of base->target).
* **Exact joints.** Each joint is the first crossing of the curve with the circle of radius
  ``d_i`` around the previous joint, solved by safeguarded Newton on the continuous curve; the
  end effector is placed the same way and the residual is ``t_tip - 1``.
* **Continuity.** Along the extended parabola the distance from a curve point ``C(t)`` to a
  later point ``C(t + s)`` grows while ``2|B|^2 s^2 + 3(v.B) s + |v|^2 > 0`` (``v`` the tangent
  at ``t``, ``B = P0 - 2 P1 + P2``). A walk is *valid* when every joint's crossing lies before
  the first root of that quadratic: then each crossing is the unique first one and moves
  smoothly with ``h`` (implicit function theorem), so the residual is continuous and
  differentiable on every stretch of valid walks; its derivative comes out of the same walk.
  With the closed-form bound ``h < h_hi(a)`` (``sqrt(2) D`` at ``a = 0.5``) every walk is
  valid whatever the link lengths. P1's height is found by Newton's method kept inside a
  bracket, started where the parabola's arc length equals the chain's length; an invalid walk
  ends the search in this family instead of letting a root finder converge onto a jump.
* **Whole workspace.** Near the base the paper's parabola cannot hold the chain with valid walks
  (its "safe zone" fold). The solver then uses the circular arc through P0 and P2 - the
  rational quadratic Bezier on the same three control points with weight ``w = cos(theta/2)``,
  negative for a major arc - whose chord equation ``sum 2 asin(d_i / 2R) = theta`` is smooth
  in the arc angle ``theta`` (Brent's method). Chains that fit neither (a dominant link close
  to its inner unreachable disc) are placed by an exact fold: each joint at a circle-circle
  intersection that keeps the rest of the chain able to reach the target. ``IKResult.curve``
  records ``"quadratic"``, ``"arc"`` or ``"fold"`` (``"straight"`` and ``"folded"`` on the
  workspace's outer and inner boundaries). Switching family is a jump in the pose: a target
  moving across the switch sees the arm change shape at once.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy.typing as npt

from .admissible import Admissible
from .avoid import search_pose
from .errors import InvalidOptionError
from .families import (
    bend_side,
    candidate_result,
    exact_candidates,
    folded_candidate,
    straight_candidate,
)
from .problem import (
    LIMIT_OPTIONS,
    Problem,
    finish,
    limit_options,
    make_problem,
    option,
    unknown_options,
)
from .result import IKResult

__all__ = ["solve", "solve_exact"]

_OPTIONS = ("tol", "max_iter", "side", "p1_along", "min_clearance", "curve", "search")
_CURVES = ("auto", "quadratic", "arc", "fold")
_EPS = 2.220446049250313e-16


def _parse_side(value: Any) -> int | None:
    if isinstance(value, bool) or not isinstance(value, str | int | float | None):
        value = repr(value)  # only strings, +-1 or None are accepted below
    if value in ("auto", None):
        return None
    if value in ("left", 1, +1.0):
        return 1
    if value in ("right", -1, -1.0):
        return -1
    raise InvalidOptionError(
        f"bezier: side expected 'auto', 'left' or 'right', got {value!r}",
        "side",
        value,
        ("auto", "left", "right"),
    )


def solve_exact(
    problem: Problem,
    *,
    tol: float | None = None,
    max_iter: int = 100,
    side: Any = "auto",
    p1_along: float = 0.5,
    min_clearance: float = 0.0,
    curve: str = "auto",
    search: bool = True,
    solver: str = "bezier",
) -> IKResult:
    """Solve a validated problem in exact mode (see :func:`solve` for the options)."""
    tol_abs = 1e-12 * problem.total if tol is None else tol
    dist = problem.distance
    bend = _parse_side(side)
    chosen_side = bend_side(problem) if bend is None else bend
    # On the workspace's boundaries the pose is forced: stretched (a target within tol beyond
    # full reach is reached by the stretched arm) or folded flat (inside the inner disc).
    boundary = None
    if dist >= problem.total * (1.0 - 4.0 * _EPS):
        boundary = straight_candidate(problem), problem.beyond_reach(tol_abs)
    elif dist < problem.r_min:
        boundary = folded_candidate(problem), problem.inside_inner_disc(tol_abs)
    if boundary is not None:
        pose, unreachable = boundary
        return finish(
            problem,
            pose.joints,
            solver=solver,
            iterations=0,
            tol=tol_abs,
            unreachable=unreachable,
            min_clearance=min_clearance,
            curve=pose.curve,
            info={"side": chosen_side},
        )
    cand, tried = exact_candidates(
        problem, side=chosen_side, along=p1_along, curve=curve, max_iter=max_iter
    )
    evaluations = cand.evaluations + sum(c.evaluations for c in tried)
    if cand.joints is None:
        # A forced family that cannot hold this chain: report the stretched pose, honestly.
        fallback = straight_candidate(problem)
        return finish(
            problem,
            fallback.joints,
            solver=solver,
            iterations=evaluations,
            tol=tol_abs,
            converged=False,
            min_clearance=min_clearance,
            curve=None,
            info={"side": chosen_side, "reason": f"curve {curve!r} cannot hold this chain"},
        )
    check = Admissible(problem, min_clearance)
    if search:
        return search_pose(
            problem,
            cand,
            side=chosen_side,
            along=p1_along,
            curve=curve,
            max_iter=max_iter,
            tol=tol_abs,
            check=check,
            solver=solver,
            fixed_side=bend is not None,
            evaluations=evaluations,
            tried=tuple(c.curve for c in tried),
        )
    return candidate_result(
        problem,
        cand,
        solver=solver,
        tol=tol_abs,
        check=check,
        evaluations=evaluations,
        tried=[c.curve for c in tried],
    )


def solve(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] = (),
    link_radius: float = 0.0,
    **options: Any,
) -> IKResult:
    """Solve planar IK with the Bezier method in exact mode.

    Args:
        joints: Current joint positions (m, 2), m >= 2; row 0 is the fixed base [link units].
        target: Target position (2,) [link units].
        obstacles: :class:`~bezier_ik.Capsule` and :class:`~bezier_ik.Floor` obstacles; when the
            default pose is not admissible (it collides, crosses itself, or leaves the joint
            limits), P1, the side, the family and the first link's direction are searched
            for an admissible exact pose (:mod:`bezier_ik.avoid`).
        link_radius: Radius of the link capsules for clearance [link units].
        **options: ``tol`` (tip and link tolerance for REACHED [link units], default 1e-12 times
            the chain length), ``max_iter`` (residual evaluations per root find, default 100),
            ``side`` ('auto', 'left', 'right'), ``p1_along`` (P1's position along the
            base->target line as a fraction of the distance, default 0.5), ``min_clearance``
            (clearance REACHED requires, >= 0 [link units], default 0), ``curve`` ('auto',
            'quadratic', 'arc', 'fold': force one family), ``search`` (the pose search on/off),
            ``joint_limits`` (one ``(low, high)`` pair per link on the relative angles [rad];
            the search then looks for an exact pose within them) and ``base_angle`` (the
            direction of the first link at angle 0 [rad], default pi/2).

    Returns:
        The result; ``iterations`` counts residual evaluations (each one a full joint placement).

    Raises:
        BezierIKError: Bad joints, target, obstacles, link radius or options.
    """
    unknown_options("bezier", options, (*_OPTIONS, *LIMIT_OPTIONS))
    problem = make_problem(joints, target, obstacles, link_radius, **limit_options(options))
    return solve_exact(problem, **_parse_options(options))


def _parse_options(options: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if options.get("tol") is not None:
        out["tol"] = option("bezier", "tol", options["tol"], float, low=0.0, low_open=True)
    if "max_iter" in options:
        out["max_iter"] = option("bezier", "max_iter", options["max_iter"], int, low=1)
    if "side" in options:
        _parse_side(options["side"])
        out["side"] = options["side"]
    if "p1_along" in options:
        out["p1_along"] = option("bezier", "p1_along", options["p1_along"], float, low=-10, high=10)
    if "min_clearance" in options:
        out["min_clearance"] = option(
            "bezier", "min_clearance", options["min_clearance"], float, low=0.0
        )
    if "curve" in options:
        if options["curve"] not in _CURVES:
            raise InvalidOptionError(
                f"bezier: curve expected one of {', '.join(_CURVES)}, got {options['curve']!r}",
                "curve",
                options["curve"],
                _CURVES,
            )
        out["curve"] = options["curve"]
    if "search" in options:
        if not isinstance(options["search"], bool):
            raise InvalidOptionError(
                f"bezier: search expected True or False, got {options['search']!r}",
                "search",
                options["search"],
                (True, False),
            )
        out["search"] = options["search"]
    return out
