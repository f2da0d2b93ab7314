"""Arms kept per process for the trials: compiled scenes per chain, the start pose's angles.

Building a scene costs about as much as simulating a short trial, and a sweep runs thousands
of trials on a few chains from one start pose: :func:`arm_for` compiles each scene once (a
small cache keyed on the chain's base, link lengths, link radius and obstacle slots), and
:func:`start_angles_of` computes the start pose's angles once.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bezier_ik.chain import link_lengths

from .arm import Arm
from .scene import build_scene
from .sensors import add_trial_sensors
from .setpoints import joint_angles

__all__ = ["arm_for", "start_angles_of"]

# Compiled scenes, per chain and link radius, reused across trials in one process: building a
# scene costs about as much as simulating a short trial.
_ARMS: dict[tuple[Any, ...], Arm] = {}
_MAX_CACHED = 16
# The same chain, radius and slots as an earlier call, by exact value: a sweep starts every
# trial from one pose, and rounding its link lengths for the key cost ~20 us per trial.
_LAST: dict[tuple[bytes, float, int], Arm] = {}


def arm_for(chain: np.ndarray, link_radius: float, n_obstacles: int) -> Arm:
    """A cached :class:`Arm` for this chain's base and link lengths, with enough obstacle slots."""
    # No slots for a free target: four empty ones cost 15 % of a physics step (broad phase).
    slots = 4 * math.ceil(n_obstacles / 4)
    exact = (np.ascontiguousarray(chain, dtype=float).tobytes(), float(link_radius), slots)
    arm = _LAST.get(exact)
    if arm is not None and any(arm is cached for cached in _ARMS.values()):
        return arm
    key = (
        tuple(np.round(chain[0], 12)),
        tuple(np.round(link_lengths(chain), 12)),
        float(link_radius),
        slots,
    )
    arm = _ARMS.get(key)
    if arm is None:
        if len(_ARMS) >= _MAX_CACHED:
            _ARMS.pop(next(iter(_ARMS)))
        arm = Arm(
            build_scene(
                chain, link_radius=link_radius, obstacle_slots=slots, extend=add_trial_sensors
            )
        )
        _ARMS[key] = arm
    _LAST.clear()  # one entry: the exact key of the last chain asked for
    _LAST[exact] = arm
    return arm


_START: dict[bytes, np.ndarray] = {}


def start_angles_of(chain: np.ndarray) -> np.ndarray:
    """:func:`sim.pipeline.setpoints.joint_angles` of a start pose, read only.

    A sweep starts every trial from the same pose: the angles of the last one are kept (each
    call validates the chain again, ~40 us).
    """
    key = chain.tobytes()
    angles = _START.get(key)
    if angles is None:
        angles = joint_angles(chain)
        angles.setflags(write=False)
        _START.clear()
        _START[key] = angles
    return angles
