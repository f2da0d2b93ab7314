"""The reward of ``BezierIK/PlanarArmReach-v0``: terms, the collision penalty and its bound.

Every collision-free step costs at most ``c_max`` (the distance term is bounded by the chain's
reach plus the target's distance from the base, the control term by the action box), so a
collision-free episode of at most ``horizon`` steps returns at least ``-horizon * c_max``. The
collision penalty is ``w_collision + horizon * c_max``: one collision puts an episode below
every collision-free one, whenever the collision happens and however short it makes the episode
(:class:`Reward`; the reasoning is in :class:`sim.gym.env.PlanarArmReachEnv`'s docstring).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from gymnasium import logger

from .. import _checks

__all__ = ["Reward"]


class Reward:
    """Reward terms of one env: distance, control change and collision, with the penalty bound.

    Call :meth:`start` at every reset, then :meth:`step` once per env step. All terms are <= 0.

    Args:
        weights: ``(w_dist, w_ctrl, w_collision)``, each >= 0: per link unit of tip error, per
            rad^2 of setpoint change, and what a collision costs beyond the bound.
        horizon: Longest episode the penalty covers [steps] (the ``TimeLimit``'s); a longer
            episode logs one warning.
        reach: Length of the chain [link units].
        base: The chain's base (2,) [link units].
        box: The action box, ``(low, high)`` per joint (n, 2) [rad] (``ctrlrange``).

    Raises:
        TypeError, ValueError: A weight < 0 or not finite, or ``horizon`` < 1.
    """

    def __init__(
        self,
        *,
        weights: tuple[float, float, float],
        horizon: int,
        reach: float,
        base: npt.ArrayLike,
        box: npt.ArrayLike,
    ) -> None:
        names = ("reward_dist_weight", "reward_control_weight", "reward_collision_weight")
        checked = [_checks.number(name, w, low=0.0) for name, w in zip(names, weights, strict=True)]
        self.dist_weight, self.control_weight, self.collision_weight = checked
        self.horizon = _checks.count("horizon", horizon, low=1)
        self.reach = float(reach)
        self.base = np.asarray(base, dtype=float).copy()
        self.low, self.high = np.array(box, dtype=float).T.copy()
        span = self.high - self.low
        # Both the action and the previous action lie in the box once clamped.
        self.control_bound = self.control_weight * float(span @ span)
        self.penalty = self.collision_weight
        self._previous = np.zeros_like(self.low)
        self._steps = 0
        self._warned = False

    def step_bound(self, target: npt.ArrayLike) -> float:
        """``c_max``: the largest cost of a collision-free step toward ``target`` [reward].

        The tip stays within ``reach`` of the base, so ``|tip - target| <= reach +
        |target - base|``; a clamped setpoint moves at most across the box.
        """
        offset = np.asarray(target, dtype=float) - self.base
        return self.dist_weight * (self.reach + math.hypot(*offset)) + self.control_bound

    def start(self, target: npt.ArrayLike, pose: npt.ArrayLike) -> float:
        """Begin an episode toward ``target`` from joint angles ``pose`` (n,) [rad].

        Returns:
            The episode's collision penalty ``w_collision + horizon * c_max`` [reward].
        """
        self.penalty = self.collision_weight + self.horizon * self.step_bound(target)
        self._previous = self.clamp(pose)
        self._steps = 0
        return self.penalty

    def clamp(self, action: npt.ArrayLike) -> np.ndarray:
        """The setpoints MuJoCo applies: ``action`` clamped to the box (``ctrlrange``) [rad]."""
        return np.minimum(np.maximum(action, self.low), self.high)

    def step(self, distance: float, collided: bool, applied: np.ndarray) -> dict[str, float]:
        """The terms of one step; ``applied`` is the clamped action (see :meth:`clamp`).

        Returns:
            ``reward_dist``, ``reward_ctrl``, ``reward_collision`` [reward].
        """
        change = applied - self._previous
        self._previous = applied.copy()
        self._steps += 1
        if self._steps > self.horizon and not self._warned:
            self._warned = True
            logger.warn(
                f"PlanarArmReachEnv: the episode is longer than horizon={self.horizon} steps, so "
                "a collision may no longer score below every collision-free episode; pass "
                "horizon= equal to the TimeLimit's max_episode_steps"
            )
        return {
            "reward_dist": -self.dist_weight * distance,
            "reward_ctrl": -self.control_weight * float(change @ change),
            "reward_collision": -self.penalty if collided else 0.0,
        }
