"""ikpy's optimiser on the same planar chain, behind the project's solver signature.

The chain is built as ikpy links in the paper's plane, which is ikpy's x-y plane: every hinge
turns about +z (counter-clockwise, as the paper's and MuJoCo's angles), zero is straight up
(+y), link ``k`` is translated by the previous link's length along +y, and a fixed ``tip`` link
carries the last length. The bounds of the hinges are the arm model's joint ranges (the same
``joint_limits`` option as mink, :mod:`sim.external.common`). ikpy's default optimiser
(``scipy.optimize.least_squares``, trust-region reflective within the bounds, finite-difference
Jacobian) runs from the start pose with ikpy's own stopping rule; ``max_iter`` caps its cost
evaluations (ikpy's ``optimizer_budget``), and the tip tolerance only judges the result.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable
from typing import Any

import numpy as np
import numpy.typing as npt
from ikpy.chain import Chain
from ikpy.link import OriginLink, URDFLink

from bezier_ik.problem import BASELINE_TOL, make_problem, option, tolerance, unknown_options
from bezier_ik.result import IKResult

from .common import ChainKey, Limits, as_limits, chain_key, start_angles, verdict

__all__ = ["ikpy_solve"]

_OPTIONS = ("joint_limits", "max_iter", "tol")


class _CountingChain(Chain):
    """An ikpy chain that counts its forward-kinematics calls (the optimiser's evaluations)."""

    calls = 0

    def forward_kinematics(self, joints: Any, full_kinematics: bool = False) -> Any:
        """Forward kinematics as ikpy computes it, counted."""
        self.calls += 1
        return super().forward_kinematics(joints, full_kinematics)


@functools.lru_cache(maxsize=32)
def _chain(key: ChainKey, limits: Limits) -> _CountingChain:
    """The ikpy chain of a planar arm (base translation applied by the caller)."""
    lengths = key[1]
    bounds = [(-math.inf, math.inf)] * len(lengths) if limits is None else list(limits)
    links: list[Any] = [OriginLink()]
    for k, offset in enumerate([0.0, *lengths[:-1]]):
        links.append(
            URDFLink(
                name=f"joint{k + 1}",
                origin_translation=[0.0, offset, 0.0],
                origin_orientation=[0.0, 0.0, 0.0],
                rotation=[0.0, 0.0, 1.0],
                bounds=tuple(bounds[k]),
            )
        )
    links.append(
        URDFLink(
            name="tip",
            origin_translation=[0.0, lengths[-1], 0.0],
            origin_orientation=[0.0, 0.0, 0.0],
            joint_type="fixed",
        )
    )
    return _CountingChain(links, active_links_mask=[False] + [True] * len(lengths) + [False])


def ikpy_solve(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
    tol: float | None = None,
    max_iter: int | None = None,
    joint_limits: Any = "model",
    **options: Any,
) -> IKResult:
    """Solve with ikpy from ``joints`` toward ``target`` (see the module docstring).

    Not thread-safe: one ikpy chain (with its evaluation counter) is kept per chain.

    Args:
        joints: Start pose (m, 2) [link units]; row 0 is the fixed base.
        target: Target (2,) [link units].
        obstacles: Capsules/floor; ikpy does not see them, the result measures them (a
            reaching pose that collides is ``BLOCKED``).
        link_radius: Radius of the link capsules for the clearance [link units].
        tol: Tip-to-target tolerance that judges the result [link units]; default 2e-7 times
            the chain's length (1e-6 on the paper's arm).
        max_iter: Most cost evaluations of the optimiser (ikpy's ``optimizer_budget``; it may
            overshoot by one finite-difference Jacobian); ``None`` is SciPy's default.
        joint_limits: ``"model"`` (the MJCF's ranges), ``None`` or one ``(low, high)`` pair per
            link [rad] (:mod:`sim.external.common`).
        **options: None other; unknown names raise.

    Returns:
        The result; ``iterations`` counts the optimiser's forward-kinematics evaluations.

    Raises:
        BezierIKError: Bad joints, target, obstacles or options.
        ImportError: ikpy is not installed (extra ``baselines``).
    """
    name = "ikpy"
    unknown_options(name, options, _OPTIONS)
    if max_iter is not None:
        max_iter = option(name, "max_iter", max_iter, int, low=1)
    problem = make_problem(joints, target, obstacles, link_radius)
    tol = tolerance(name, tol, problem, BASELINE_TOL)
    limits = as_limits(name, joint_limits, problem)
    chain = _chain(chain_key(problem), limits)
    start, clipped = start_angles(problem, limits)
    goal = [*(problem.target - problem.base).tolist(), 0.0]
    chain.calls = 0
    full = chain.inverse_kinematics(
        goal, initial_position=[0.0, *start.tolist(), 0.0], optimizer_budget=max_iter
    )
    angles = np.asarray(full[1:-1], dtype=float)
    info = {"start_clipped": clipped}
    return verdict(problem, angles, limits, solver=name, iterations=chain.calls, tol=tol, info=info)
