"""The Bezier solver's pose search: one bounded, deterministic search for an admissible pose.

The paper (section III.G, Fig. 10) steers the arm around round obstacles by shifting P1
sideways and, when shifting fails, by reflecting it to the other side; its shifts were chosen
by hand. Here the search is automatic and deterministic, and it looks for a pose that passes
the one acceptance rule of :class:`~bezier_ik.admissible.Admissible` (obstacle clearance at
least ``min_clearance``, no overlapping non-adjacent links), the rule by which
:func:`~bezier_ik.problem.finish` assigns ``REACHED``. Every candidate is a full exact solve,
so whatever pose is returned reaches the target exactly.

Search order (the documented selection rule):

1. The default pose (P1 at ``p1_along``, bending to the chosen side) - returned if admissible.
2. On the same side, P1 shifted along the base->target line by ``+-step, +-2 step, ...`` up to
   ``max_shift`` (in units of the base->target distance); at each shift size the two
   directions are both tried and the freer admissible pose (larger obstacle clearance, then
   larger self-clearance) wins. Then the circular arc and the exact fold on that side. A
   direction stops once it has left the interval of P1 positions where the parabola holds
   the chain. The shifts are tried only when the default pose is on the parabola: where it
   is an arc or a fold (near the base) the parabola cannot hold the chain at the default P1,
   and on 187 near-base and joint-limit searches that needed more than the default, no
   shifted one ever gave the answer (the anchored stage did), while trying them cost ~60
   failed root finds per search.
3. The same on the reflected side (the paper's reflection), unless the side was fixed.
4. Anchored poses (:mod:`bezier_ik.anchor`): the first link turned from the default pose's
   direction by ``0, +ANCHOR_STEP, -ANCHOR_STEP, +2 ANCHOR_STEP, ...`` (36 directions), the
   rest of the chain on an exact curve bending away from the base, then to the other side
   (unless the side was fixed); directions whose first link alone collides are skipped, and
   the first admissible pose is taken. This finds the poses near the base that stand clear of
   a floor and of themselves, where every curve through base and target dips under the floor.

In stages 2-3 the first shift size that yields an admissible pose decides: the admissible
pose closest to the unobstructed one in P1's position, ties broken as above. The work is
bounded: at most ``2 (2 + 2 MAX_SHIFT / SHIFT_STEP + 2)`` candidates in stages 1-3 and
``2 pi / ANCHOR_STEP`` directions of two curves each in stage 4. With no admissible pose the
status is ``BLOCKED`` and the pose is the least-violating candidate (smallest
:meth:`~bezier_ik.admissible.Admissible.deficit`). Targets or bases inside an obstacle, and
targets closer to the base than two link radii on chains of three or more links (the first
and last links would overlap whatever the pose), are ``BLOCKED`` at once, with the reason in
``info``. Rejected candidates of stages 1-3 are listed in ``info["attempts"]``; the number of
all rejected candidates is ``info["rejected"]``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .admissible import Admissible, Measure
from .anchor import ANCHOR_STEP, anchor_stage
from .families import arc_candidate, candidate_result, fold_candidate, quadratic_candidate
from .frame import Candidate
from .obstacles import Floor, point_segment_distance
from .problem import Problem
from .result import IKResult

__all__ = ["ANCHOR_STEP", "MAX_SHIFT", "SHIFT_STEP", "Search", "hopeless", "search_pose"]

SHIFT_STEP = 0.1
"""Step of P1's shift along the base->target line, as a fraction of the distance."""

MAX_SHIFT = 1.5
"""Largest shift of P1 from its default position, as a fraction of the distance."""


def hopeless(problem: Problem, check: Admissible) -> str | None:
    """Why no pose can be admissible (base or target inside an obstacle, ...), or None."""
    r = problem.link_radius
    for k, obstacle in enumerate(problem.obstacles):
        if isinstance(obstacle, Floor):
            if problem.target[1] - r < obstacle.height:
                return f"target is below the floor (obstacle {k}) by the link radius"
            continue
        for name, point in (("target", problem.target), ("base", problem.base)):
            gap = float(point_segment_distance(point, obstacle.a, obstacle.b)) - obstacle.radius - r
            if gap < 0.0:
                return f"{name} {tuple(point.tolist())} is inside obstacle {k} ({obstacle!r})"
    return check.impossible


class Search:
    """What one search has seen: evaluations spent, rejected attempts, the least-violating.

    Shared by the stages of :func:`search_pose` (and :func:`bezier_ik.anchor.anchor_stage`).
    """

    def __init__(
        self,
        problem: Problem,
        check: Admissible,
        default: Candidate,
        evaluations: int,
        measure: Measure | None = None,
    ) -> None:
        self.problem = problem
        self.check = check
        self.evaluations = evaluations
        self.attempts: list[dict[str, Any]] = []
        self.rejected = 0
        self.default = default
        self.best = default
        # ``measure``: check's measure of the default pose, if the caller has it already.
        self.best_measure = check.measure(default.joints) if measure is None else measure
        self._best_deficit: float | None = None  # computed on the first rejection only

    @property
    def best_deficit(self) -> float:
        """The least-violating pose's deficit (see :meth:`Admissible.deficit`)."""
        if self._best_deficit is None:
            self._best_deficit = self.check.deficit(self.best_measure)
        return self._best_deficit

    def measure(self, cand: Candidate) -> Measure | None:
        """Count a candidate's work; its measure, or None when the family has no pose."""
        self.evaluations += cand.evaluations
        if cand.joints is None or not cand.converged:
            return None
        return self.check.measure(cand.joints)

    def reject(self, cand: Candidate, m: Measure, label: str, *, record: bool = True) -> None:
        """Note a candidate that is not taken (listed if ``record``); keep the least-violating."""
        self.rejected += 1
        if record:
            self.attempts.append(
                {
                    "joints": cand.joints,
                    "control_points": cand.control_points,
                    "clearance": m.clearance,
                    "self_clearance": m.self_clearance,
                    "curve": cand.curve,
                    "label": label,
                    "reason": m.reason,
                }
            )
        deficit = self.check.deficit(m)
        if deficit < self.best_deficit:
            self.best, self.best_measure, self._best_deficit = cand, m, deficit

    def pick(self, found: list[tuple[Measure, Candidate, str]]) -> tuple[Candidate, str] | None:
        """The freest of a group's admissible poses (the others become attempts), or None."""
        if not found:
            return None
        m, cand, label = max(found, key=lambda item: item[0].key)
        for other_m, other, other_label in found:
            if other is not cand:
                self.reject(other, other_m, other_label)
        return cand, label


def _shift_groups(side: int, s: int, along: float, curve: str, parabola: bool) -> list[list[tuple]]:
    """Groups of (label, family, P1 along, shift direction) for one side, in the rule's order.

    The parabola's groups only when ``parabola`` (the default pose is on it).
    """
    steps = round(MAX_SHIFT / SHIFT_STEP)
    groups: list[list[tuple[str, str, float, float]]] = []
    if parabola and curve in ("auto", "quadratic"):
        if s != side:
            groups.append([(f"reflected side={s:+d} along={along:g}", "q", along, 1.0)])
        for j in range(1, steps + 1):
            shifts = (along + j * SHIFT_STEP, along - j * SHIFT_STEP)
            groups.append(
                [
                    (f"side={s:+d} along={a:g}", "q", a, d)
                    for a, d in zip(shifts, (1.0, -1.0), strict=True)
                ]
            )
    if curve in ("auto", "arc"):
        groups.append([(f"arc side={s:+d}", "arc", along, 0.0)])
    if curve in ("auto", "fold"):
        groups.append([(f"fold side={s:+d}", "fold", along, 0.0)])
    return groups


def _shift_stage(
    search: Search, s: int, groups: list[list[tuple]], max_iter: int
) -> tuple[Candidate, str] | None:
    """Run one side's groups; the first group with an admissible pose decides."""
    problem = search.problem
    # Nearby shifts have nearby solutions: each direction warm-starts from its last one.
    warm: dict[float, dict[str, Any]] = {1.0: {}, -1.0: {}}
    # The positions of P1 where the parabola holds the chain form an interval: once a
    # direction has left it (a failure after a success, or P1 beyond the family's domain),
    # that direction is closed.
    entered = {1.0: False, -1.0: False}
    closed = {1.0: False, -1.0: False}
    for group in groups:
        found = []
        for label, kind, value, direction in group:
            if kind == "q":
                if closed[direction]:
                    continue
                state = warm[direction]
                cand = quadratic_candidate(problem, s, value, max_iter, warm=state)
                if cand.joints is None or not cand.converged:
                    state.clear()  # a failed solve leaves no useful start behind
                    if entered[direction] or cand.evaluations == 0:
                        closed[direction] = True
                else:
                    entered[direction] = True
            elif kind == "arc":
                cand = arc_candidate(problem, s, max_iter)
            else:
                cand = fold_candidate(problem, s)
            m = search.measure(cand)
            if m is None:
                continue
            if m.admissible:
                found.append((m, cand, label))
            else:
                search.reject(cand, m, label)
        chosen = search.pick(found)
        if chosen is not None:
            return chosen
    return None


def _with_exact_base(problem: Problem, cand: Candidate) -> Candidate:
    """The candidate with its base exactly on the problem's (the result fixes it so)."""
    if tuple(cand.joints[0].tolist()) == problem.base_xy:
        return cand
    joints = np.array(cand.joints)
    joints[0] = problem.base
    return Candidate(
        joints, cand.curve, cand.control_points, cand.weight, cand.evaluations, cand.converged,
        cand.info,
    )  # fmt: skip


def search_pose(
    problem: Problem,
    default: Candidate,
    *,
    side: int,
    along: float,
    curve: str,
    max_iter: int,
    tol: float,
    check: Admissible,
    solver: str,
    fixed_side: bool,
    evaluations: int,
    tried: tuple[str, ...] = (),
) -> IKResult:
    """Search P1, the side and the family for an admissible exact pose (see the module doc).

    ``evaluations`` counts the residual evaluations already spent on ``default`` and on the
    families tried before it (``tried``); the result's ``iterations`` adds the search's own.
    """
    default = _with_exact_base(problem, default)  # measured once, as the result will be
    first = check.measure(default.joints)
    default_free = first.admissible
    plain = {"solver": solver, "tol": tol, "check": check, "tried": tried}
    if default_free and not problem.obstacles and problem.limits is None:
        # Nothing was searched for: the plain result, without the search's bookkeeping.
        return candidate_result(problem, default, evaluations=evaluations, measure=first, **plain)
    search = Search(problem, check, default, evaluations, first)

    def result(cand: Candidate, *, blocked: bool = False, **extra: Any) -> IKResult:
        rejected = tuple(a for a in search.attempts if a["joints"] is not cand.joints)
        book = {"attempts": rejected, "rejected": search.rejected, "default_free": default_free}
        measure = search.best_measure if cand is default else None
        return candidate_result(
            problem, cand, evaluations=search.evaluations, blocked=blocked, measure=measure,
            extra={**book, **extra}, **plain,
        )  # fmt: skip

    if default_free:
        return result(default)
    search.reject(default, search.best_measure, f"default side={side:+d} along={along:g}")
    reason = hopeless(problem, check)
    if reason is not None:
        return result(default, blocked=True, reason=reason)
    sides = (side,) if fixed_side else (side, -side)
    chosen = None
    for s in sides:
        groups = _shift_groups(side, s, along, curve, default.curve == "quadratic")
        chosen = chosen or _shift_stage(search, s, groups, max_iter)
    if chosen is None and problem.n_links >= 2:
        chosen = anchor_stage(search, sides, along=along, curve=curve, max_iter=max_iter)
    if chosen is not None:
        return result(chosen[0], chosen=chosen[1])
    return result(
        search.best,
        reason=f"no admissible pose found by the search; the least-violating one: "
        f"{search.best_measure.reason}",
    )
