"""What every problem set draws with: named random streams, points, reachable tips, ``Case``.

numpy only.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from bezier_ik.chain import forward_kinematics, link_lengths
from bezier_ik.obstacles import Capsule
from bezier_ik.scenes import PAPER_JOINTS

__all__ = ["MAX_DRAWS", "Case", "annulus_points", "fk_targets", "limit_targets", "stream"]

MAX_DRAWS = 1000
"""Rejection-sampling attempts per target and per obstacle before giving up."""


@dataclass(frozen=True)
class Case:
    """One IK problem.

    Attributes:
        set: Name of the set it belongs to.
        joints: Start pose (m, 2) [link units].
        target: Target (2,) [link units].
        obstacles: Capsule obstacles.
        link_radius: Link capsule radius [link units].
    """

    set: str
    joints: np.ndarray
    target: np.ndarray
    obstacles: tuple[Capsule, ...] = ()
    link_radius: float = 0.0


def stream(seed: int, name: str) -> np.random.Generator:
    """The random stream of one named set for one seed (independent of every other set)."""
    return np.random.default_rng([int(seed), zlib.crc32(name.encode())])


def _polar(distance: np.ndarray, angle: np.ndarray) -> np.ndarray:
    return distance[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])


def annulus_points(
    rng: np.random.Generator,
    n: int,
    r_lo: float,
    r_hi: float,
    angles: tuple[float, float] = (0.0, 2.0 * math.pi),
    *,
    by_area: bool = True,
) -> np.ndarray:
    """Points (n, 2) around the origin with distance in [r_lo, r_hi) and angle in ``angles``.

    Uniform by area when ``by_area`` (radius ``sqrt(U(r_lo^2, r_hi^2))``), else uniform in
    distance. One (distance, angle) pair is drawn per point, so a prefix does not depend on n.
    """
    u = rng.uniform(0.0, 1.0, (n, 2))
    if by_area:
        radius = np.sqrt(r_lo**2 + (r_hi**2 - r_lo**2) * u[:, 0])
    else:
        radius = r_lo + (r_hi - r_lo) * u[:, 0]
    return _polar(radius, angles[0] + (angles[1] - angles[0]) * u[:, 1])


def fk_targets(
    rng: np.random.Generator, n: int, joints: npt.ArrayLike = PAPER_JOINTS
) -> np.ndarray:
    """Tips (n, 2) of forward kinematics of joint angles uniform in [-pi, pi): all reachable."""
    chain = np.asarray(joints, dtype=float)
    lengths = link_lengths(chain)
    return np.array(
        [
            forward_kinematics(chain[0], lengths, rng.uniform(-math.pi, math.pi, len(lengths)))[-1]
            for _ in range(n)
        ]
    ).reshape(n, 2)


def limit_targets(
    rng: np.random.Generator,
    n: int,
    limits: npt.ArrayLike,
    joints: npt.ArrayLike = PAPER_JOINTS,
    *,
    base_angle: float = math.pi / 2,
) -> tuple[np.ndarray, np.ndarray]:
    """Targets with a pose within ``limits`` by construction, and the angles that make them.

    Each target is the tip of forward kinematics of relative joint angles drawn uniformly
    within the limits (one row of angles per target, so a prefix does not depend on ``n``);
    the first angle is measured from ``base_angle``, as :func:`bezier_ik.relative_angles`.

    Args:
        rng: The set's random stream (:func:`stream`).
        n: Number of targets.
        limits: One ``(low, high)`` pair per link (n_links, 2) [rad].
        joints: The chain (m, 2) [link units]; only its base and link lengths are used.
        base_angle: Direction of the first link at angle 0 [rad].

    Returns:
        ``(targets (n, 2) [link units], angles (n, n_links) [rad])``.

    Raises:
        ValueError: ``limits`` is not one ``(low, high)`` pair per link with low <= high.
    """
    chain = np.asarray(joints, dtype=float)
    lengths = link_lengths(chain)
    pairs = np.asarray(limits, dtype=float)
    if pairs.shape != (len(lengths), 2) or not np.all(pairs[:, 0] <= pairs[:, 1]):
        raise ValueError(
            f"limits: expected {len(lengths)} (low, high) pairs with low <= high [rad], got "
            f"{np.asarray(limits).tolist()!r}"
        )
    angles = rng.uniform(pairs[:, 0], pairs[:, 1], (n, len(lengths)))
    tips = [forward_kinematics(chain[0], lengths, a, base_angle=base_angle)[-1] for a in angles]
    return np.array(tips).reshape(n, 2), angles
