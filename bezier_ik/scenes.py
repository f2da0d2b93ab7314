"""The paper's test configurations: its arm, its nine targets, its two obstacle scenes.

Section IV of the paper: a six-joint planar arm with unit links standing straight up from the
origin; targets (4, 0), (4, 1.5), (4, 3), (3, 0), (3, 2), (3, 4), (2, 0), (2, 2), (2, 4); for the
obstacle test, target (2, 4) with round obstacles at (1.5, 3.9), then at (1.5, 3.9) and
(1.7, 3.5). The paper gives no obstacle radius: we use 0.1 with links of radius 0.05.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .obstacles import Capsule

__all__ = [
    "PAPER_JOINTS",
    "PAPER_LINK_RADIUS",
    "PAPER_OBSTACLE_RADIUS",
    "PAPER_OBSTACLE_SCENES",
    "PAPER_TARGETS",
    "Scene",
]


def _frozen(values: object) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array


PAPER_JOINTS = _frozen([(0, 0), (0, 1), (0, 2), (0, 3), (0, 4), (0, 5)])
"""The paper's arm at its initial pose: five unit links straight up (6, 2)."""

PAPER_TARGETS = _frozen([(4, 0), (4, 1.5), (4, 3), (3, 0), (3, 2), (3, 4), (2, 0), (2, 2), (2, 4)])
"""The paper's nine targets, Fig. 8 (9, 2); all but (2, 2) are in its "safe zone"."""

PAPER_OBSTACLE_RADIUS = 0.1
"""Radius of the paper's round obstacles; not given in the paper, chosen by us."""

PAPER_LINK_RADIUS = 0.05
"""Radius of the link capsules in the obstacle scenes; not given in the paper, chosen by us."""


@dataclass(frozen=True)
class Scene:
    """A named IK problem: start pose, target, obstacles, link radius."""

    name: str
    joints: np.ndarray
    target: np.ndarray
    obstacles: tuple[Capsule, ...] = ()
    link_radius: float = 0.0


PAPER_OBSTACLE_SCENES = (
    Scene(
        "paper-fig10a",
        PAPER_JOINTS,
        _frozen((2.0, 4.0)),
        (Capsule.disc((1.5, 3.9), PAPER_OBSTACLE_RADIUS),),
        PAPER_LINK_RADIUS,
    ),
    Scene(
        "paper-fig10b",
        PAPER_JOINTS,
        _frozen((2.0, 4.0)),
        (
            Capsule.disc((1.5, 3.9), PAPER_OBSTACLE_RADIUS),
            Capsule.disc((1.7, 3.5), PAPER_OBSTACLE_RADIUS),
        ),
        PAPER_LINK_RADIUS,
    ),
)
"""The paper's obstacle scenes, Fig. 10 a) and b)."""
