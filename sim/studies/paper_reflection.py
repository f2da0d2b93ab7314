"""The paper's Fig. 7: shifting P1,1 fails, reflecting it and shifting succeeds.

Section III.G: "If several attempts to reach the target by shifting the control point P1,1
fails, reflecting it and shifting it ... can be performed", assuming nothing under the base.
The paper gives no scene; :data:`FIG7_SCENE` is ours. In the paper's mode every shift of
:data:`FIG7_SHIFTS` is tried as it is, then reflected (P1,1 mirrored about the horizontal line
through the base, see :mod:`sim.studies.paper_obstacles`), up to the first collision-free pose;
the exact solver's automatic search (:mod:`bezier_ik.avoid`, which reflects by itself) runs on
the same scene.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from bezier_ik.obstacles import Capsule
from bezier_ik.result import IKResult, Status
from bezier_ik.scenes import PAPER_JOINTS, PAPER_LINK_RADIUS, Scene
from bezier_ik.solvers import SOLVERS

from .paper_obstacles import Attempt, Solves, first_free

__all__ = ["FIG7_SCENE", "FIG7_SHIFTS", "Reflection", "run_reflection"]


FIG7_SCENE = Scene(
    "fig7-reflection",
    PAPER_JOINTS,
    np.array((3.0, 0.0)),
    (
        *(Capsule.disc((x, 1.45), 0.45) for x in (0.6, 1.5, 2.4, 3.3)),
        Capsule.disc((1.9, -1.15), 0.15),
    ),
    PAPER_LINK_RADIUS,
)
"""Our scene for Fig. 7 (the paper gives none): target (3, 0), a ceiling of four discs over
every pose that bends up (the paper's "several obstacles blocking the path") and one disc under
the reflected pose of the unshifted P1,1; nothing under the base, as the paper assumes."""

FIG7_SHIFTS = (0.0, 0.5, -0.5, 1.0, -1.0, 1.5, -1.5, 2.0, -2.0)
"""Shifts of P1,1 tried in Fig. 7, first as it is, then reflected: growing, + before - [link
units]; the paper names no step."""


@dataclass(frozen=True)
class Reflection:
    """Fig. 7: shifting alone, then reflecting and shifting, in the paper's mode, and exact.

    The exact solver's automatic search runs on the same scene.

    Attributes:
        scene: The scene.
        attempts: Every shift as it is, then reflected shifts up to the first free one.
        winner: Index of the attempt that reached collision-free, or None.
        exact: The exact solver's result (its rejected poses are in ``info["attempts"]``).
    """

    scene: Scene
    attempts: tuple[Attempt, ...]
    winner: int | None
    exact: IKResult


def run_reflection(options: Mapping[str, Any], scene: Scene = FIG7_SCENE) -> Reflection:
    """Fig. 7 in the paper's mode (``options``: its n, k) and in the exact mode."""
    solves = Solves(scene.joints, scene.target, options)
    radii = tuple(float(o.radius) for o in scene.obstacles)
    attempts = [solves.attempt(scene.obstacles, s) for s in FIG7_SHIFTS]
    winner = first_free(attempts, radii, scene.link_radius)
    if winner is None:
        for shift in FIG7_SHIFTS:
            attempts.append(solves.attempt(scene.obstacles, shift, reflected=True))
            if attempts[-1].status(radii, scene.link_radius) is Status.REACHED:
                winner = len(attempts) - 1
                break
    exact = SOLVERS["bezier"](
        scene.joints, scene.target, obstacles=scene.obstacles, link_radius=scene.link_radius
    )
    return Reflection(scene, tuple(attempts), winner, exact)
