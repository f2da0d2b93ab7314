"""The control loop of a trial: setpoints in stretches, recorded frames, the settle rule.

Every :data:`CONTROL_DT` the loop sends the motion's setpoints to the servos, advances the
physics, records a frame when one is due (:func:`simulate`'s ``record_hz``) and applies the
settle rule: after the motion has ended, every joint slower than :data:`SETTLE_JOINT_SPEED` and
the tip slower than :data:`SETTLE_TIP_SPEED`, continuously for :data:`SETTLE_HOLD`; the trial
gives up :data:`SETTLE_TIMEOUT` after the motion ended.

Setpoints known ahead (a planned ramp, a held pose) are simulated in stretches of periods, one
``mujoco.rollout`` call each (:meth:`sim.pipeline.arm.Arm.rollout`): no Python runs between
the physics steps, and contacts come from MuJoCo's contact sensors. A motion that re-solves
from the measured pose (``track``) runs one period per stretch until its target stops. The
trajectory, events and verdict are those of stepping period by period. What the loop does
between stretches is numpy over the whole stretch, not Python per period: the setpoints and
their feedforward (:meth:`sim.pipeline.servo.Feedforward.setpoints`), the settle rule, the
frames due.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from bezier_ik.result import IKResult

from .arm import Arm
from .stretch import Stretch

__all__ = [
    "CONTROL_DT",
    "SETTLE_HOLD",
    "SETTLE_JOINT_SPEED",
    "SETTLE_TIMEOUT",
    "SETTLE_TIP_SPEED",
    "STEP_LOOKAHEAD",
    "STRETCH_HOLD",
    "STRETCH_LOOKAHEAD",
    "Motion",
    "Recording",
    "simulate",
]

CONTROL_DT = 0.01
"""Control period [s] (100 Hz): setpoints, track re-solves and settle checks run this often."""
SETTLE_JOINT_SPEED = 1e-4
"""Settled: every joint slower than this [rad/s] ..."""
SETTLE_TIP_SPEED = 1e-4
"""... and the tip slower than this [link units/s] ..."""
SETTLE_HOLD = 0.05
"""... for this long without a break [s]."""
SETTLE_TIMEOUT = 5.0
"""Simulated time allowed after the motion ends before a trial counts as not settled [s]."""


class Motion(Protocol):
    """What the control loop asks of a motion.

    Attributes:
        duration: When the commanded motion ends [s] from the trial's start.
        ik: The solver result in effect (updated by ``track`` as it re-solves).
        out_of_range: Indices of setpoints found outside their actuator's range.
        moving: Whether the setpoints still depend on the arm's measured state (``track``
            before its target stops): the loop then runs one period at a time, and the settle
            rule waits.

    A motion may also have ``lookahead``: how long past its end the first stretch runs [s]
    (default :data:`STRETCH_LOOKAHEAD`).
    """

    duration: float
    ik: IKResult
    out_of_range: set[int]
    moving: bool

    def setpoint(self, t: float, arm: Arm) -> np.ndarray:
        """The setpoints to send at time ``t`` [s] from the trial's start."""

    def setpoints(self, times: np.ndarray, arm: Arm) -> np.ndarray:
        """:meth:`setpoint` at each of ``times`` (K,) [s], while not ``moving`` (K, n).

        A motion may also define ``observe(times, qpos)``: the loop then passes it the angles
        the arm reached (K, n) at the end of each period it took, at ``times`` [s].
        """


@dataclass
class Recording:
    """The trajectory sampled at the record rate, and the settle verdict."""

    times: list[float]
    frames: list[np.ndarray]
    iks: list[IKResult]
    settled: bool = False
    settle_time: float = math.nan


def simulate(arm: Arm, motion: Motion, record_hz: float, timeout: float) -> Recording:
    """Run the control loop until the arm settles after the motion, or the timeout.

    Period by period the loop sends the motion's setpoint, steps the physics, records a frame
    when one is due and applies the settle rule. MuJoCo runs the periods whose setpoints are
    known ahead in stretches (:meth:`Arm.rollout`): the rule reads the stretch, and the arm
    takes it up to the period where the trial ends. A motion that re-solves from the measured
    pose (``track`` while its target moves) needs Python every period: :meth:`Arm.step`.
    """
    t0 = arm.time
    steps = max(1, round(CONTROL_DT / arm.model.opt.timestep))
    clock = _Clock(t0, steps, steps * arm.model.opt.timestep, 1.0 / record_hz)
    rec = Recording([0.0], [arm.qpos], [motion.ik])
    rule = _SettleRule(motion.duration, timeout, clock.control_dt)
    tip_before = arm.tip()
    while not rule.done:
        if motion.moving:
            arm.set_setpoints(motion.setpoint(arm.time - t0, arm))
            rule.duration = motion.duration  # a re-solving motion may extend itself (track)
            arm.step(steps)
            t = arm.time - t0
            if clock.records_due(np.array([t])):
                rec.times.append(t)
                rec.frames.append(arm.qpos)
                rec.iks.append(motion.ik)
            tip_now = arm.tip()
            if t >= motion.duration and not motion.moving:  # the last solve, at the goal
                moved = float(np.hypot(*(tip_now - tip_before))) / clock.control_dt
                rule.check(t, float(np.abs(arm.data.qvel).max()), moved)
            tip_before = tip_now
            continue
        setpoints = _setpoints_ahead(motion, arm, clock, rule)
        stretch = arm.rollout(setpoints, steps)
        end, tip_before = rule.scan(stretch, clock, tip_before)
        arm.accept(stretch, end + 1)
        times = stretch.times[: end + 1] - t0
        observe = getattr(motion, "observe", None)
        if observe is not None:  # a motion that measures how the arm followed it
            observe(times, stretch.qpos[: end + 1, : arm.n_joints])
        due = clock.records_due(times)
        if due:
            rec.times += times[due].tolist()
            rec.frames += list(stretch.qpos[due, : arm.n_joints])  # rows of one new array
            rec.iks += [motion.ik] * len(due)
    rec.settled, rec.settle_time = rule.settled, rule.settle_time
    if rec.times[-1] < arm.time - t0 - 1e-9:
        rec.times.append(arm.time - t0)
        rec.frames.append(arm.qpos)
        rec.iks.append(motion.ik)
    return rec


@dataclass
class _Clock:
    """The loop's times: the control period, the record rate, the trial's start [s]."""

    t0: float
    steps: int
    control_dt: float
    record_dt: float
    next_record: float = field(init=False)

    def __post_init__(self) -> None:
        self.next_record = self.record_dt

    def records_due(self, times: np.ndarray) -> list[int]:
        """Indices of the periods ending at ``times`` (K,) [s] at which a frame is due.

        A frame is due at the first period ending at or after the next record time (1e-9
        early counts), at most one per period, the next record time set after each; the loop
        jumps from frame to frame instead of stepping period by period.
        """
        due = (times + 1e-9).tolist()  # bisect on floats: a fraction of numpy's call cost
        out: list[int] = []
        k = bisect.bisect_left(due, self.next_record)
        while k < len(due):
            out.append(k)
            self.next_record += self.record_dt
            k = bisect.bisect_left(due, self.next_record, lo=k + 1)
        return out

    def period_starts(self, now: float, periods: int, timestep: float) -> np.ndarray:
        """Start times of the next ``periods`` periods from ``now`` [s], as MuJoCo counts.

        MuJoCo adds the timestep to ``time`` at every step; accumulating in the same order
        gives the same floats, so the setpoints computed ahead are those of the step loop.
        """
        increments = np.full(periods * self.steps, timestep)
        times = np.add.accumulate(np.concatenate([[now], increments]))
        return times[: periods * self.steps : self.steps]


STRETCH_LOOKAHEAD = 0.23
"""Simulated time run past the end of the motion in the first stretch [s]. A trial ends
0.14-0.30 s after its motion (median 0.21 s over the random sweep's 360 trials, 0.20-0.28 s
over the paper's nine targets); steps simulated past that end are wasted, and so is each
later stretch's Python (~0.17 ms, as much as ~45 physics steps): 0.23 simulated 331 steps
per paper trial for 324 used (0.33: 372), 344 per random target (0.33: 390), and was 2-3 %
faster than 0.33 on both (0.25 and 0.28 in between)."""
STRETCH_HOLD = 0.05
"""Simulated time of the first later stretch while waiting for the arm to settle [s]; each
one after it runs as long as everything simulated past the first stretch's lookahead (about
0.05, 0.1, 0.2, ...), up to the timeout: a trial that never settles (5 s) takes a few
stretches, not one per 0.05 s. A stretch that starts while the arm holds still is shorter:
it ends where the hold would complete (:func:`_setpoints_ahead`)."""


STEP_LOOKAHEAD = 0.45
"""The first stretch's lookahead after a motion that ends at once (``step``: the setpoints
jump, the servos saturate) [s]. Such a trial ends 0.41-0.53 s after its start (median 0.475 s
over 130 random targets); 0.23 took four stretches and simulated 1.2x the steps counted, 0.45
takes two and 1.03x."""


def _setpoints_ahead(motion: Motion, arm: Arm, clock: _Clock, rule: _SettleRule) -> np.ndarray:
    """The setpoints of the next stretch (K, n), for a motion that does not re-solve.

    The first stretch runs the motion and its lookahead (``motion.lookahead`` where the motion
    has one, else :data:`STRETCH_LOOKAHEAD`). A later one ends where the arm would have held
    still for :data:`SETTLE_HOLD` when it is still at the end of the last (the earliest the
    trial can end then), else it grows (:data:`STRETCH_HOLD`).
    """
    now = arm.time
    elapsed = now - clock.t0
    lookahead = getattr(motion, "lookahead", STRETCH_LOOKAHEAD)
    if not rule.started:
        ahead = max(0.0, motion.duration - elapsed) + lookahead
    else:
        if rule.hold_start is not None:
            ahead = rule.hold_start + SETTLE_HOLD - elapsed
        else:
            ahead = STRETCH_HOLD + max(0.0, elapsed - motion.duration - lookahead)
        ahead = min(ahead, motion.duration + rule.timeout - elapsed)
    periods = max(1, math.ceil(ahead / clock.control_dt - 1e-9))
    starts = clock.period_starts(now, periods, arm.model.opt.timestep)
    return motion.setpoints(starts - clock.t0, arm)


@dataclass
class _SettleRule:
    """Settled: after the motion, joints and tip slow for :data:`SETTLE_HOLD` without a break."""

    duration: float
    timeout: float
    control_dt: float
    started: bool = False
    hold_start: float | None = None
    done: bool = False
    settled: bool = False
    settle_time: float = math.nan

    def check(self, t: float, fastest: float, moved: float) -> bool:
        """Apply the rule at the end of one period after the motion; returns ``done``.

        Args:
            t: Time from the trial's start [s].
            fastest: The fastest joint's speed [rad/s].
            moved: The tip's speed over the period [link units/s].
        """
        self._apply(np.array([t]), np.array([fastest]), np.array([moved]))
        return self.done

    def scan(
        self, stretch: Stretch, clock: _Clock, tip_before: np.ndarray
    ) -> tuple[int, np.ndarray]:
        """Apply the rule to each period of ``stretch`` (open-loop setpoints) in turn.

        Returns:
            The index of the period at which the trial ends (else the last one), and the tip
            position there.
        """
        tips = stretch.tips
        step = np.empty_like(tips)  # each period's tip displacement
        step[0] = tips[0] - tip_before
        np.subtract(tips[1:], tips[:-1], out=step[1:])
        moved = np.hypot(step[:, 0], step[:, 1]) / self.control_dt
        fastest = np.abs(stretch.qvel).max(axis=1)
        end = self._apply(stretch.times - clock.t0, fastest, moved)
        k = len(tips) - 1 if end < 0 else end
        return k, tips[k]

    def _apply(self, times: np.ndarray, fastest: np.ndarray, moved: np.ndarray) -> int:
        """The rule over consecutive periods ending at ``times`` (K,) [s], in turn.

        It keeps the start of the current run of slow periods (reset by a period that is not
        slow) and ends at the first period whose run has lasted :data:`SETTLE_HOLD`, or that
        is :attr:`timeout` past the motion; a run may go on from the last call
        (:attr:`hold_start`). Which periods are slow is numpy over the stretch; the run is
        Python floats over the periods after the motion (a stretch has a few tens: fewer
        numpy calls than a vectorised run, which cost more than the loop).

        Returns:
            The index of the period at which the trial ends, or -1 if it goes on.
        """
        clock = times.tolist()
        first = bisect.bisect_left(clock, self.duration)  # times increase
        if first == len(clock):
            return -1
        self.started = True
        slow = (fastest[first:] < SETTLE_JOINT_SPEED) & (moved[first:] < SETTLE_TIP_SPEED)
        hold = self.hold_start
        for k, (t, still) in enumerate(zip(clock[first:], slow.tolist(), strict=True)):
            if not still:
                hold = None
            elif hold is None:
                hold = t  # a run starts: it cannot have lasted yet
            elif t - hold >= SETTLE_HOLD - 1e-9:
                self.hold_start, self.done, self.settled, self.settle_time = hold, True, True, hold
                return first + k
            if t - self.duration >= self.timeout:
                self.hold_start, self.done = hold, True
                return first + k
        self.hold_start = hold
        return -1
