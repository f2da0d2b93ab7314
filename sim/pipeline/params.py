"""Every number of the harness's arm models, once: geometry, servos, ranges, contacts, cameras.

The solver's plane (paper x, y) is MuJoCo's world x-z plane: a paper point ``(x, y)`` is the
world point ``(x, 0, y)``. :func:`sim.pipeline.scene.build_scene` uses these constants, and the
shipped ``sim/models/arm5/*.xml`` repeats them for the paper's arm (``tests/test_scene.py``
checks that the shipped files and ``build_scene`` compile to the same model).

Values and where they come from:

- Link radius 0.05 and obstacle radius 0.1: :mod:`bezier_ik.scenes` (the paper gives none).
- Link mass 1 kg per link unit (a slender rod); the paper's arm is kinematic and gives none.
- Joint ranges: base +-100 deg (the first link may dip 10 deg below horizontal, into the floor's
  clearance), other joints +-170 deg (room for the folded poses of near-base targets).
- Servos: each joint is a position servo tuned on its own inertia ``I`` (the distal sub-chain,
  straight, about the joint, plus armature): ``kp = I w^2``, joint damping ``2 zeta I w``, with
  ``w`` = :data:`SERVO_OMEGA` (100 rad/s) and ``zeta`` = :data:`DAMPING_RATIO` (1.5;
  ``dampratio`` uses a reflected inertia and is badly underdamped on this chain). Force limit
  ``kp *`` :data:`FORCE_LIMIT_ERROR`: the servo saturates on large jumps.
- Gravity is fully compensated on every link (``gravcomp="1"``), as a real arm's controller
  would; the servos then hold any pose with zero steady-state error.
- ``implicitfast`` at 2 ms: stiff servo damping is integrated implicitly.
- Contacts: margin = gap = 0 on every geom, so there is a contact (and a force) only where geoms
  touch; near misses (closer than :data:`NEAR_MISS_GAP`) are measured by
  :class:`sim.pipeline.contacts.ContactLog` with ``mj_geomDistance``, not by MuJoCo's contact
  margin (which would exert forces).
- A gradient skybox (:data:`SKYBOX_RGB`), so renders above the horizon are not black.

numpy only (no MuJoCo import).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from bezier_ik.chain import link_lengths

__all__ = [
    "ARMATURE",
    "BASE_RANGE",
    "DAMPING_RATIO",
    "FLOOR_CLEARANCE",
    "FLOOR_HALF_SIZE",
    "FLOOR_THICKNESS",
    "FORCE_LIMIT_ERROR",
    "INTEGRATOR",
    "JOINT_RANGE",
    "LINK_MASS_PER_LENGTH",
    "LINK_RADIUS",
    "NEAR_MISS_GAP",
    "OBSTACLE_HALF_WIDTH",
    "SERVO_OMEGA",
    "SKYBOX_RGB",
    "SKYBOX_SIZE",
    "TIMESTEP",
    "camera_poses",
    "floor_height",
    "joint_ranges",
    "link_inertial",
    "look_at",
    "rounded",
    "servo_parameters",
    "to_world",
]

LINK_RADIUS = 0.05
"""Radius of the link capsules [link units] (``bezier_ik.scenes.PAPER_LINK_RADIUS``)."""
LINK_MASS_PER_LENGTH = 1.0
"""Mass of a link per unit of length [kg / link unit]."""
TIMESTEP = 0.002
"""Physics step [s]."""
INTEGRATOR = "implicitfast"
"""MuJoCo integrator: implicit in velocity, so stiff damping stays stable at 2 ms."""
BASE_RANGE = math.radians(100.0)
"""Half range of the base joint [rad]."""
JOINT_RANGE = math.radians(170.0)
"""Half range of every other joint [rad]."""
ARMATURE = 0.05
"""Rotor inertia added to every joint [kg m^2]; keeps the distal joints' inertia well posed."""
SERVO_OMEGA = 100.0
"""Natural frequency of every joint servo on its own inertia [rad/s]."""
DAMPING_RATIO = 1.5
"""Damping ratio of every joint servo on its own inertia: overdamped, because the coupled chain
rings at 1.0 (a floor-level target then dips the tip 0.07 below it; 0.024 at 1.5)."""
FORCE_LIMIT_ERROR = 0.25
"""Force limit of each servo, as the angle error at which it saturates [rad]."""
FLOOR_CLEARANCE = 0.05
"""Gap between the floor and a link capsule lying on the paper's x axis [link units]."""
FLOOR_HALF_SIZE = 20.0
"""Smallest half width of the (box) floor [link units]; at least four chain lengths."""
FLOOR_THICKNESS = 0.1
"""Thickness of the floor box [link units]; its top face is the floor surface."""
OBSTACLE_HALF_WIDTH = 0.25
"""Half length of a disc obstacle's capsule across the arm's plane (world y) [link units]."""
NEAR_MISS_GAP = 0.01
"""Distance within which a link pair counts as a near miss [link units]. Not a contact margin:
every geom has margin = gap = 0, so MuJoCo makes contacts (and forces) only when geoms touch;
the contact log measures near misses with ``mj_geomDistance`` instead. (A margin would push
the arm away: MuJoCo adds both geoms' margins and ``gap`` does not lower the pair's
``includemargin``, so margin = gap = 0.01 made pairs 0.02 apart exert forces.)"""
SKYBOX_RGB = ((0.3, 0.5, 0.7), (0.0, 0.0, 0.0))
"""Top and bottom colours of the gradient skybox."""
SKYBOX_SIZE = 64
"""Width of the skybox texture [px] (height 6x): a smooth gradient needs few pixels."""

_SIG_DIGITS = 4


def rounded(x: float) -> float:
    """``x`` to a few significant digits, so that the shipped MJCF can state the same numbers."""
    if x == 0:
        return 0.0
    return float(f"{x:.{_SIG_DIGITS}g}")


def to_world(point: npt.ArrayLike) -> np.ndarray:
    """A paper-plane point (x, y) as a MuJoCo world point (x, 0, y), shape (3,)."""
    p = np.asarray(point, dtype=float)
    return np.array([p[0], 0.0, p[1]])


def floor_height(link_radius: float = LINK_RADIUS) -> float:
    """World z of the floor surface: a link lying on paper y = 0 clears it [link units]."""
    return -(float(link_radius) + FLOOR_CLEARANCE)


def joint_ranges(n_links: int) -> np.ndarray:
    """Joint ranges (n_links, 2) [rad]: base +-BASE_RANGE, others +-JOINT_RANGE."""
    half = np.full(n_links, JOINT_RANGE)
    half[0] = BASE_RANGE
    return np.column_stack([-half, half])


def link_inertial(length: float, radius: float) -> tuple[float, np.ndarray]:
    """Mass [kg] and principal inertia (3,) [kg m^2] about the centre of a link along z."""
    mass = LINK_MASS_PER_LENGTH * length
    transverse = mass * (3.0 * radius**2 + length**2) / 12.0
    axial = mass * radius**2 / 2.0
    return rounded(mass), np.array([rounded(transverse), rounded(transverse), rounded(axial)])


def servo_parameters(
    lengths: npt.ArrayLike, link_radius: float = LINK_RADIUS
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position-servo gains tuned on each joint's own inertia.

    Joint ``k`` sees the sub-chain of links ``k..n`` standing straight (its largest inertia)
    plus :data:`ARMATURE`; its servo is a second-order system of natural frequency
    :data:`SERVO_OMEGA` and damping ratio :data:`DAMPING_RATIO` (overdamped) on that inertia.

    Args:
        lengths: Link lengths (n,) [link units].
        link_radius: Link capsule radius [link units].

    Returns:
        ``(kp, damping, force_limit)``, each (n,): stiffness [N m / rad], joint damping
        [N m s / rad] and actuator force limit [N m], rounded to 4 significant digits.
    """
    lengths = np.asarray(lengths, dtype=float)
    n = len(lengths)
    inertia = np.full(n, ARMATURE)
    for k in range(n):
        offset = 0.0
        for j in range(k, n):
            mass, principal = link_inertial(lengths[j], link_radius)
            inertia[k] += principal[0] + mass * (offset + lengths[j] / 2.0) ** 2
            offset += lengths[j]
    kp = np.array([rounded(i * SERVO_OMEGA**2) for i in inertia])
    damping = np.array([rounded(2.0 * DAMPING_RATIO * i * SERVO_OMEGA) for i in inertia])
    force = np.array([rounded(k * FORCE_LIMIT_ERROR) for k in kp])
    return kp, damping, force


def look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Camera ``xyaxes`` (6,) for a camera at ``eye`` looking at ``target``, world z up."""
    forward = target - eye
    forward /= np.linalg.norm(forward)
    x = np.cross(forward, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(x, forward)
    return np.round(np.concatenate([x, y]), 4)


def camera_poses(joints: npt.ArrayLike) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Positions and ``xyaxes`` of the cameras ``side`` and ``overview``, scaled to the chain.

    ``side`` looks along +y at the arm's plane, framing the half disc the arm can reach;
    ``overview`` looks at the same centre from the front left, above.

    Returns:
        Mapping from camera name to ``(pos (3,), xyaxes (6,))`` [link units].
    """
    chain = np.asarray(joints, dtype=float)
    total = float(link_lengths(chain).sum())
    centre = to_world(chain[0] + np.array([0.3, 0.5]) * total)
    side = np.round(centre + np.array([0.0, -1.7, 0.0]) * total, 4)
    over = np.round(centre + np.array([-0.9, -1.5, 0.8]) * total, 4)
    return {
        "side": (side, np.array([1.0, 0.0, 0.0, 0.0, 0.0, 1.0])),
        "overview": (over, look_at(over, centre)),
    }
