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
from functools import cached_property

import numpy as np
import numpy.typing as npt

__all__ = [
    "MAX_JOINT_ACCEL",
    "QUINTIC_PEAK",
    "QUINTIC_PEAK_CURVATURE",
    "RestToRest", "TipLine", "quintic", "quintic_rates", "ramp_time"]

QUINTIC_PEAK = 1.875
"""Peak slope of :func:`quintic` (at s = 1/2)."""
MAX_JOINT_ACCEL = 25.0
"""Peak joint acceleration of the harness's ramps [rad/s^2]: a ramp of 1 rad at 4 rad/s
accelerates at 26 rad/s^2, and a short segment of a planned path at that speed at 105 rad/s^2,
where the servos, even with the feedforward of :mod:`sim.pipeline.servo`, strayed 0.018 from the
path in the random obstacle scenes (0.004 at this limit)."""
QUINTIC_PEAK_CURVATURE = 10.0 / math.sqrt(3.0)
"""Peak second derivative of :func:`quintic` (at s = 1/2 -+ sqrt(3)/6): a ramp over a distance
``d`` in time ``T`` accelerates at most ``5.774 d / T^2``."""


def quintic(s: float) -> float:
    """Quintic minimum-jerk profile on [0, 1] (clamped outside): 0 -> 0, 1 -> 1, zero slopes."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def quintic_rates(s: float) -> tuple[float, float]:
    """First and second derivatives of :func:`quintic` with respect to ``s`` (0 outside [0, 1])."""
    if not 0.0 <= s <= 1.0:
        return 0.0, 0.0
    return 30.0 * s * s * (1.0 - s) ** 2, 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)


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
        max_accel: float | None = None,
        min_time: float = 0.0,
        quantum: float | None = None,
    ) -> RestToRest:
        """The schedule whose segments peak at ``max_speed`` (max-norm of joint speeds).

        Args:
            waypoints: Joint angles (k, n) [rad].
            max_speed: Peak joint speed of every segment [rad/s], > 0.
            max_accel: Peak joint acceleration of every segment [rad/s^2]: short segments at
                full speed would accelerate more than the servos can follow.
            min_time: Shortest whole motion [s]; shared evenly among the segments.
            quantum: When given, every segment lasts a whole number (>= 1) of ``quantum`` [s]
                (a control period), rounded up.
        """
        points = np.asarray(waypoints, dtype=float)
        lengths = np.abs(np.diff(points, axis=0)).max(axis=1)
        durations = np.maximum(ramp_time(lengths, max_speed), min_time / len(lengths))
        if max_accel is not None:
            durations = np.maximum(durations, np.sqrt(QUINTIC_PEAK_CURVATURE * lengths / max_accel))
        if quantum is not None:
            durations = np.maximum(1.0, np.ceil(durations / quantum)) * quantum
        return cls(points, durations)

    @property
    def starts(self) -> np.ndarray:
        """Start time of each segment and the end of the last (k,) [s]."""
        return np.concatenate([[0.0], np.cumsum(self.durations)])

    @cached_property
    def duration(self) -> float:
        """Duration of the whole motion [s] (summed once: the control loop reads it often)."""
        return float(self.durations.sum())

    def _segment(self, t: float) -> tuple[int, float]:
        """The segment in effect at time ``t`` [s] and the fraction of it elapsed (unclamped)."""
        starts = self.starts
        k = min(int(np.searchsorted(starts, t, side="right")) - 1, len(self.durations) - 1)
        k = max(k, 0)
        return k, (t - starts[k]) / self.durations[k]

    def at(self, t: float) -> np.ndarray:
        """The setpoints at time ``t`` [s] from the start (the ends before and after)."""
        k, u = self._segment(t)
        a, b = self.waypoints[k], self.waypoints[k + 1]
        return a + quintic(u) * (b - a)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint angles [rad], speeds [rad/s] and accelerations [rad/s^2] at time ``t`` [s]."""
        k, u = self._segment(t)
        a, b = self.waypoints[k], self.waypoints[k + 1]
        rate, curvature = quintic_rates(u)
        duration = self.durations[k]
        delta = b - a
        return a + quintic(u) * delta, (rate / duration) * delta, (curvature / duration**2) * delta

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


    def state_many(self, times: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`state` of every time (K,) at once: angles, speeds, accelerations (K, n).

        The trial's control loop shapes a stretch of setpoints with it, so it costs few numpy
        calls (each one, not the arithmetic, is the cost at these sizes): one segment needs no
        look-up, and times all past the end are one row repeated.
        """
        t = np.asarray(times, dtype=float)
        starts, durations, points = self._starts, self.durations, self.waypoints
        if len(t) and t.min() > starts[-1]:  # after the motion: at rest at its end
            return self._rest_at_end(len(t))
        if len(durations) == 1:  # a straight ramp: every time in segment 0, which starts at 0
            a, delta, duration = points[0], points[1] - points[0], durations[0]
            u = t / duration
        else:
            k = np.searchsorted(starts, t, side="right") - 1
            k = np.maximum(np.minimum(k, len(durations) - 1), 0)
            a, delta, duration = points[k], points[k + 1] - points[k], durations[k]
            u = (t - starts[k]) / duration
        # The operations, and their order, of the scalar state(): the same floats.
        inside = (u >= 0.0) & (u <= 1.0)
        s = np.minimum(np.maximum(u, 0.0), 1.0)
        rest = 1.0 - s
        profile = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
        rate = np.where(inside, 30.0 * s * s * (rest * rest), 0.0) / duration
        curve = np.where(inside, 60.0 * s * rest * (1.0 - 2.0 * s), 0.0) / (duration * duration)
        return a + profile[:, None] * delta, rate[:, None] * delta, curve[:, None] * delta

    def _rest_at_end(self, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`state_many` of ``count`` times past the end, as its formulas give them."""
        a, b = self.waypoints[-2], self.waypoints[-1]
        delta = b - a
        still = np.broadcast_to(0.0 * delta, (count, len(delta)))
        return np.tile(a + delta, (count, 1)), still.copy(), still.copy()

    @cached_property
    def _starts(self) -> np.ndarray:
        starts = self.starts
        starts.setflags(write=False)
        return starts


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
