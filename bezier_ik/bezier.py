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
* **Valid walks.** Along the extended parabola the distance from a curve point ``C(t)`` to a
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
  (its "safe zone" fold). There the solver uses the circular arc through P0 and P2 - the
  rational quadratic Bezier on the same three control points with weight ``w = cos(theta/2)``,
  negative for a major arc (:mod:`bezier_ik.arc`). Chains that no arc holds (a long link
  close to the base: ``D < D_af``, in closed form) are placed by an exact fold, each joint at
  a circle-circle intersection that keeps the rest of the chain able to reach the target.
  ``IKResult.curve`` records the family: ``"quadratic"``, ``"blend"``, ``"arc"``,
  ``"bridge"`` (and ``"fold"`` when forced or with ``p1_along != 0.5``; ``"straight"`` and
  ``"folded"`` on the workspace's outer and inner boundaries).
* **Continuity** (P1 centred, the default; a fixed bend side). The families meet without a
  jump (:mod:`bezier_ik.continuous`): the pose is a continuous function of the target over the
  whole reachable workspace. All curves are symmetric rational quadratics through base and
  target (:mod:`bezier_ik.conic`: homogeneous form ``q = w P1``, regular for ``w > -1``, with
  an exact, closed-form validity test and walk *margin*, 0 at a tangent crossing). The
  argument, step by step:

  1. *Parabola.* Its solution ``h*`` is the sign change of ``t_tip(h) - 1`` for the walk with
     every joint at its first crossing; on valid walks that residual is smooth in ``(h, D)``.
     For ``h`` below the height where the parabola is as long as the chain it is positive
     (a chord is shorter than its arc). It changes sign once (measured: every one of 1500
     random chains and targets), so a valid solution is unique, and a simple root (implicit
     function theorem) moves continuously with the target; it can only vanish by its walk
     losing validity, where the margin (continuous in ``(h, D)``) reaches 0, or by leaving
     the searched heights ``h <= 3 D``.
  2. *Strength.* ``lam = max(S(margin), S(h / 2D))`` (:func:`~bezier_ik.blend.blend_strength`,
     smoothsteps) is therefore continuous where the parabola holds, and reaches 1 (margin
     ``<= BLEND_FULL`` or ``h >= 3 D``) before the solution vanishes; ``lam = 1`` where it
     does not hold. ``lam = 0`` (margin ``>= BLEND_START`` and ``h <= 2 D``) returns the
     paper's pose unchanged.
  3. *Arc.* For ``D >= d_max`` the chord equation ``sum 2 asin(d_i sin(theta/2) / D) = theta``
     has one root in ``(0, 2 pi)``: ``asin(r sin x)`` is concave in ``x`` on ``(0, pi)`` for
     ``r <= 1``, so the excess is concave, 0 at 0 with positive slope. For ``D < d_max`` it is
     strictly increasing in ``y = asin(d_max / 2R)``. So the arc's solution is unique and
     simple, and moves continuously; it exists exactly for ``D >= D_af``.
  4. *Blend.* Its conic runs from the parabola (``lam = 0``) to the circle (``lam = 1``), so its
     solution, the mid-height found between theirs, is theirs at the ends and, on valid walks,
     moves continuously with ``(lam, D)`` (same implicit-function argument; validity is checked
     at every solution, and a solution that is not valid is refused, not used).
  5. *Bridge.* Below ``D_af`` a fold with the arc's fold angles at ``D_af``, clamped into the
     feasible intervals (:mod:`bezier_ik.bridge`): continuous, and equal to the arc's pose at
     ``D_af``.
  6. *Boundaries.* Every exact pose tends to the straight one as ``D -> L``
     (``L - D = sum d_i (1 - cos phi_i)`` for the link directions ``phi_i`` from the target's)
     and, for a dominant link, to the one flat pose as ``D -> r_min``.

  **What is not removed, and why.** (a) Near the workspace's edges the pose is continuous but
  not Lipschitz: ``L - D = sum d_i (1 - cos phi_i) <= (L / 2) max phi_i^2``, so *any* exact
  solver turns some link by at least ``sqrt(2 (L - D) / L)`` on the last step ``L - D`` into
  the straight pose (2.6 deg for 0.005 on the paper's arm; the symmetric parabola turns its base
  joint by 3.6 deg there), and likewise at a dominant chain's inner
  radius and everywhere near the edges of two-link chains, which have one pose per side.
  (b) Measured, not proven: the single sign change of step 1; that the blend's solution lies
  between the parabola's and the circle's (237 of 237 blends sampled); and that the parabola's
  search, which gives up after four invalid walks or at an invalid walk beyond which the root
  would lie (an island of valid walks), misses only solutions with a margin below
  ``BLEND_FULL`` (islands sampled: margin <= 0.094), where ``lam = 1`` anyway. A failure of
  any of these is a seam; a blend that does not converge falls back to the nearer family
  (reported in ``info["families_tried"]``). None was met: 20 000 random problems, and radial
  sweeps at 0.005 on 450 random chains of 2-10 links, where every jump over 5 deg was on a
  two-link chain (one pose per side, so every exact solver has it) or within three steps of a
  workspace edge. (c) ``p1_along != 0.5`` (the obstacle search) and forced
  families keep the paper's order ``quadratic -> arc -> fold`` and its seams; so does a change
  of bend side with ``side="auto"``. ``scripts/bench_continuity.py`` measures all of this.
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
_VALID = frozenset((*_OPTIONS, *LIMIT_OPTIONS))
_SIDE_TYPES = str | int | float | None
_EPS = 2.220446049250313e-16


def _parse_side(value: Any) -> int | None:
    if isinstance(value, bool) or not isinstance(value, _SIDE_TYPES):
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
    evaluations = cand.evaluations + sum([c.evaluations for c in tried])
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
            tried=tuple([c.curve for c in tried]),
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
    if not _VALID.issuperset(options):
        unknown_options("bezier", options, _VALID)  # raises, naming the option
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
