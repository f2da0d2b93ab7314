"""The exact solver's default pose as one continuous function of the target (P1 centred).

The order of the families, for a fixed bend side (see :mod:`bezier_ik.bezier` for why the
result is continuous):

1. the paper's parabola (:mod:`bezier_ik.quadratic`, searched over ``h <= 3 D`` stepping over
   up to four invalid walks); its pose is returned unchanged when its walk's margin is at
   least :data:`~bezier_ik.blend.BLEND_START` and it is no taller than ``h = 2 D``;
2. otherwise, while it holds, the blend of strength
   :func:`~bezier_ik.blend.blend_strength` toward the circular arc (:mod:`bezier_ik.blend`),
   solved between the parabola's and the arc's solutions;
3. the circular arc (:mod:`bezier_ik.arc`) where the parabola does not hold the chain, or
   its margin is at most :data:`~bezier_ik.blend.BLEND_FULL`, or it is a hairpin
   (``h >= 3 D``);
4. closer than ``D_af``, where no arc holds the chain, the bridge fold
   (:mod:`bezier_ik.bridge`) that starts from the arc's last pose.

The two fallbacks at the end (a blend that does not converge; no arc where the parabola still
holds with a margin) would be seams; neither was met in the tests or the benchmark.
"""

from __future__ import annotations

import functools
import math

from .arc import arc_candidate, arc_solution
from .blend import TALL_FULL, blend_candidate, blend_strength
from .bridge import arc_fold_distance, bridge_candidate
from .frame import Candidate
from .problem import Problem
from .quadratic import quadratic_candidate

__all__ = ["continuous_candidate"]


@functools.lru_cache(maxsize=256)
def _fold_distance(lengths: tuple[float, ...]) -> float | None:
    """:func:`~bezier_ik.bridge.arc_fold_distance`, once per chain (it depends on it alone)."""
    return arc_fold_distance(lengths)


def continuous_candidate(
    problem: Problem, side: int, max_iter: int
) -> tuple[Candidate, list[Candidate]]:
    """The continuous default pose for one side, and the families tried before it."""
    tried: list[Candidate] = []
    quad = quadratic_candidate(
        problem, side, 0.5, max_iter, h_bounds=(0.0, 2.0 * TALL_FULL), robust=True
    )
    lam = 1.0
    if quad.joints is not None and quad.converged:
        aspect = 0.5 * quad.info["p1_height"] / problem.distance
        lam = blend_strength(quad.info["margin"], aspect)
        if lam == 0.0:
            return quad, tried
    tried.append(quad)
    d_af = _fold_distance(tuple(problem.lengths_list))
    arc = None
    if d_af is None or problem.distance >= d_af:
        arc = arc_solution(problem, max_iter)
        if arc is None or not arc.converged:
            tried.append(arc_candidate(problem, side, max_iter, arc))
            arc = None
    if arc is None:
        # No arc holds the chain. The parabola holding it with a margin here, so that the
        # blend has no circle to go to, has not been seen (see bezier.py); it keeps its pose.
        if lam < 1.0:
            return quad, tried
        if d_af is None:  # the arc ran out of budget: the caller's fold stands in
            return Candidate(None, "arc", converged=False), tried
        return bridge_candidate(problem, side, d_af), tried
    if lam == 1.0:
        return arc_candidate(problem, side, max_iter, arc), tried
    tried.append(Candidate(None, "arc", evaluations=arc.evaluations))
    m_circle = 0.5 * problem.distance * math.tan(0.25 * arc.theta)
    m_parabola = 0.5 * quad.info["p1_height"]
    blend = blend_candidate(problem, side, lam, (m_circle, m_parabola), max_iter)
    if blend.joints is not None and blend.converged:
        return blend, tried
    tried.append(blend)
    # Not seen either: a blend that cannot be bracketed or walked. The nearer family stands in.
    return (arc_candidate(problem, side, max_iter, arc) if lam >= 0.5 else quad), tried
