"""The observation of ``BezierIK/PlanarArmReach-v0``: its blocks, in order, and the obstacle block.

The table in :class:`sim.gym.env.PlanarArmReachEnv`'s docstring is the specification;
:func:`observation_slices` gives the same blocks by name.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from gymnasium.spaces import Box

from bezier_ik.obstacles import Capsule

__all__ = ["OBSTACLE_FEATURES", "obstacle_block", "observation_slices", "observation_space"]

OBSTACLE_FEATURES = 6
"""Observation entries per obstacle slot: first end (2), second end (2), radius, present."""


def observation_slices(n: int, slots: int) -> dict[str, slice]:
    """Where each block of the observation lies, for ``n`` joints and ``slots`` obstacle slots.

    Returns:
        ``qpos``, ``qvel``, ``tip``, ``target``, ``tip_to_target`` and ``obstacles`` (the slots,
        :data:`OBSTACLE_FEATURES` entries each), in this order, as slices of the observation.
    """
    sizes = {"qpos": n, "qvel": n, "tip": 2, "target": 2, "tip_to_target": 2}
    sizes["obstacles"] = OBSTACLE_FEATURES * slots
    slices, start = {}, 0
    for name, size in sizes.items():
        slices[name] = slice(start, start + size)
        start += size
    return slices


def observation_space(n: int, slots: int) -> Box:
    """``Box(-inf, inf, (2n + 6 + 6 slots,), float64)``."""
    size = observation_slices(n, slots)["obstacles"].stop
    return Box(low=-np.inf, high=np.inf, shape=(size,), dtype=np.float64)


def obstacle_block(obstacles: Sequence[Capsule], slots: int) -> np.ndarray:
    """The obstacle block, shape (``slots * OBSTACLE_FEATURES``,).

    Per obstacle, in order: ``a``, ``b``, radius, 1; empty slots are all zeros.
    """
    block = np.zeros((slots, OBSTACLE_FEATURES))
    for k, obstacle in enumerate(obstacles):
        block[k] = (*obstacle.a, *obstacle.b, obstacle.radius, 1.0)
    return block.ravel()
