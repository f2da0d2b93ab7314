"""Motion profiles, one owner: the minimum-jerk ramp, rest-to-rest schedules, the moving target.

Trials (:mod:`sim.pipeline.trial`) and the gymnasium policies (:mod:`sim.gym.policy`) move the
arm with the same profiles:

- :func:`quintic`, the minimum-jerk profile on [0, 1]; a ramp over a distance ``d`` in time
  ``T`` peaks at :data:`QUINTIC_PEAK` ``* d / T``.
- :class:`RestToRest`, setpoints along joint-space waypoints that come to rest at every
  waypoint: the servos lag a moving setpoint (by about ``2 zeta / omega`` times its speed), and
  at a waypoint a lagging arm would cut the corner, off the checked path.
- :class:`TipLine`, the moving target of ``track`` motion: a straight line in the plane.

numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["QUINTIC_PEAK", "RestToRest", "TipLine", "quintic", "ramp_time"]

QUINTIC_PEAK = 1.875
"""Peak slope of :func:`quintic` (at s = 1/2)."""


def quintic(s: float) -> float:
    """Quintic minimum-jerk profile on [0, 1] (clamped outside): 0 -> 0, 1 -> 1, zero slopes."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def ramp_time(distance: float, peak_speed: float) -> float:
    """Duration of a quintic ramp over ``distance`` whose peak speed is ``peak_speed`` [s]."""
    return QUINTIC_PEAK * distance / peak_speed


@dataclass(frozen=True)
class RestToRest:
    """Setpoints along joint-space waypoints, each segment a quintic ramp from rest to rest.

    Attributes:
        waypoints: Joint angles (k, n) [rad], k >= 2; consecutive ones are joined straight.
        durations: Duration of each segment (k-1,) [s], > 0.
    """

    waypoints: np.ndarray
    durations: np.ndarray

    @classmethod
    def along(
        cls,
        waypoints: npt.ArrayLike,
        max_speed: float,
        *,
        min_time: float = 0.0,
        quantum: float | None = None,
    ) -> RestToRest:
        """The schedule whose segments peak at ``max_speed`` (max-norm of joint speeds).

        Args:
            waypoints: Joint angles (k, n) [rad].
            max_speed: Peak joint speed of every segment [rad/s], > 0.
            min_time: Shortest whole motion [s]; shared evenly among the segments.
            quantum: When given, every segment lasts a whole number (>= 1) of ``quantum`` [s]
                (a control period), rounded up.
        """
        points = np.asarray(waypoints, dtype=float)
        lengths = np.abs(np.diff(points, axis=0)).max(axis=1)
        if quantum is not None:
            steps = [max(1, math.ceil(ramp_time(d, max_speed * quantum))) for d in lengths]
            durations = np.array(steps, dtype=float) * quantum
        else:
            durations = np.maximum(ramp_time(lengths, max_speed), min_time / len(lengths))
        return cls(points, durations)

    @property
    def starts(self) -> np.ndarray:
        """Start time of each segment and the end of the last (k,) [s]."""
        return np.concatenate([[0.0], np.cumsum(self.durations)])

    @property
    def duration(self) -> float:
        """Duration of the whole motion [s]."""
        return float(self.durations.sum())

    def at(self, t: float) -> np.ndarray:
        """The setpoints at time ``t`` [s] from the start (the ends before and after)."""
        starts = self.starts
        k = min(int(np.searchsorted(starts, t, side="right")) - 1, len(self.durations) - 1)
        k = max(k, 0)
        s = quintic((t - starts[k]) / self.durations[k])
        a, b = self.waypoints[k], self.waypoints[k + 1]
        return a + s * (b - a)

    def at_many(self, times: npt.ArrayLike) -> np.ndarray:
        """:meth:`at` of every time (K,) at once (K, n) [rad]: the same floats, vectorised.

        The trial's control loop computes a stretch of setpoints ahead with it.
        """
        t = np.asarray(times, dtype=float)
        starts = self.starts
        last = len(self.durations) - 1
        k = np.maximum(np.minimum(np.searchsorted(starts, t, side="right") - 1, last), 0)
        # quintic(), operation by operation, so that every float equals the scalar one's.
        s = np.minimum(np.maximum((t - starts[k]) / self.durations[k], 0.0), 1.0)
        s = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
        a, b = self.waypoints[k], self.waypoints[k + 1]
        return a + s[:, None] * (b - a)


@dataclass(frozen=True)
class TipLine:
    """A target moving on a straight line from ``start`` to ``goal`` with a quintic profile.

    Attributes:
        start: Where the target starts (2,) [link units].
        goal: Where it stops (2,) [link units].
        duration: Time it takes [s].
    """

    start: np.ndarray
    goal: np.ndarray
    duration: float

    @classmethod
    def at_speed(
        cls, start: npt.ArrayLike, goal: npt.ArrayLike, peak_speed: float, min_time: float = 0.0
    ) -> TipLine:
        """The line whose target peaks at ``peak_speed`` [link units/s], lasting >= min_time."""
        a, b = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
        distance = float(np.hypot(*(b - a)))
        return cls(a, b, max(min_time, ramp_time(distance, peak_speed)))

    def at(self, t: float) -> np.ndarray:
        """The target at time ``t`` [s]; ``goal`` from ``duration`` on."""
        if t >= self.duration:
            return self.goal.copy()
        return self.start + quintic(t / self.duration) * (self.goal - self.start)
