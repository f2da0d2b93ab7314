"""Motion profiles: the quintic, rest-to-rest schedules along waypoints, the moving target."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.pipeline.motion import QUINTIC_PEAK, RestToRest, TipLine, quintic, ramp_time


def slopes(f, t0: float, t1: float, n: int = 4001) -> tuple[np.ndarray, np.ndarray]:
    """Samples of ``f`` on [t0, t1] and their central-difference derivative."""
    t = np.linspace(t0, t1, n)
    values = np.array([np.atleast_1d(f(x)) for x in t], dtype=float)
    return t, np.gradient(values, t, axis=0)


def peak_speed(schedule: RestToRest, start: float, end: float) -> float:
    """Largest joint speed (max-norm over joints) on [start, end], sampled densely [rad/s]."""
    _, rate = slopes(schedule.at, start, end)
    return float(np.abs(rate).max())


def tip_speed(line: TipLine) -> float:
    """Largest speed of the moving target, sampled densely [link units/s]."""
    _, rate = slopes(line.at, 0.0, line.duration)
    return float(np.hypot(*rate.T).max())


def test_quintic_goes_from_rest_at_zero_to_rest_at_one():
    assert quintic(0.0) == 0.0 and quintic(1.0) == 1.0
    assert quintic(-0.5) == 0.0 and quintic(1.5) == 1.0  # clamped outside [0, 1]
    h = 1e-6
    assert quintic(h) / h < 1e-9  # no slope at the start ...
    assert (1.0 - quintic(1.0 - h)) / h < 1e-9  # ... nor at the end
    s = np.linspace(0.0, 1.0, 101)
    np.testing.assert_allclose([quintic(x) + quintic(1 - x) for x in s], 1.0, atol=1e-12)


def test_quintic_peak_slope_is_the_documented_constant_at_one_half():
    s, rate = slopes(quintic, 0.0, 1.0)
    assert rate.max() == pytest.approx(QUINTIC_PEAK, rel=1e-6)
    assert s[np.argmax(rate)] == pytest.approx(0.5, abs=1e-3)
    assert QUINTIC_PEAK == pytest.approx(15.0 / 8.0)  # 30 s^2 (1 - s)^2 at s = 1/2


def test_a_ramp_of_ramp_time_peaks_at_the_requested_speed():
    distance, speed = 1.7, 3.0
    duration = ramp_time(distance, speed)
    _, rate = slopes(lambda t: distance * quintic(t / duration), 0.0, duration)
    assert rate.max() == pytest.approx(speed, rel=1e-6)


WAYPOINTS = np.array([[0.0, 0.0, 0.0], [0.4, -0.2, 0.1], [0.4, 0.9, 0.1], [-0.3, 0.9, 0.5]])


def test_rest_to_rest_passes_every_waypoint_at_rest():
    schedule = RestToRest.along(WAYPOINTS, max_speed=2.0)
    starts = schedule.starts
    assert len(starts) == len(WAYPOINTS)
    assert starts[0] == 0.0 and starts[-1] == pytest.approx(schedule.duration)
    for k, t in enumerate(starts):
        np.testing.assert_allclose(schedule.at(t), WAYPOINTS[k], atol=1e-12)
        # At rest there: the setpoints barely move within a microsecond either side.
        h = 1e-6
        for u in (max(t - h, 0.0), min(t + h, schedule.duration)):
            assert np.abs(schedule.at(u) - WAYPOINTS[k]).max() < 1e-9
    np.testing.assert_array_equal(schedule.at(-1.0), WAYPOINTS[0])
    np.testing.assert_allclose(schedule.at(schedule.duration + 1.0), WAYPOINTS[-1], atol=1e-15)


def test_each_segment_peaks_at_the_max_speed_and_moves_straight():
    speed = 2.0
    schedule = RestToRest.along(WAYPOINTS, max_speed=speed)
    for k in range(len(WAYPOINTS) - 1):
        t0, t1 = schedule.starts[k], schedule.starts[k + 1]
        assert peak_speed(schedule, t0, t1) == pytest.approx(speed, rel=1e-5)
        a, b = WAYPOINTS[k], WAYPOINTS[k + 1]
        for t in np.linspace(t0, t1, 7):
            point = schedule.at(t)
            s = np.dot(point - a, b - a) / np.dot(b - a, b - a)
            np.testing.assert_allclose(point, a + s * (b - a), atol=1e-12)  # on the segment


def test_a_short_motion_shares_min_time_evenly_among_its_segments():
    tiny = np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]])
    schedule = RestToRest.along(tiny, max_speed=4.0, min_time=0.3)
    np.testing.assert_allclose(schedule.durations, [0.1, 0.1, 0.1])
    assert schedule.duration == pytest.approx(0.3)


def test_quantised_segments_last_whole_quanta_and_never_exceed_the_speed():
    quantum, speed = 0.1, 4.0
    # 0.5 rad at 4 rad/s is a 0.234 s ramp: three quanta, not two (two would peak at 4.7 rad/s).
    points = np.array([[0.0], [0.5], [0.5 + 1e-6], [2.0]])
    schedule = RestToRest.along(points, speed, quantum=quantum)
    quanta = schedule.durations / quantum
    np.testing.assert_allclose(quanta, np.round(quanta), atol=1e-9)
    assert quanta.tolist() == pytest.approx([3.0, 1.0, 8.0])
    for k in range(len(points) - 1):
        assert peak_speed(schedule, schedule.starts[k], schedule.starts[k + 1]) <= speed + 1e-6


def test_the_tip_line_goes_straight_from_start_to_goal_at_its_peak_speed():
    start, goal, speed = np.array([0.0, 5.0]), np.array([3.0, 1.0]), 4.0
    line = TipLine.at_speed(start, goal, speed)
    assert line.duration == pytest.approx(QUINTIC_PEAK * 5.0 / speed)
    np.testing.assert_array_equal(line.at(0.0), start)
    np.testing.assert_allclose(line.at(line.duration), goal, atol=1e-15)
    np.testing.assert_array_equal(line.at(line.duration + 1.0), goal)
    assert tip_speed(line) == pytest.approx(speed, rel=1e-5)
    h = 1e-6
    assert math.dist(line.at(h), start) / h < 1e-6  # starts at rest
    direction = (goal - start) / 5.0
    for t in np.linspace(0.0, line.duration, 9):
        offset = line.at(t) - start
        assert abs(offset[0] * direction[1] - offset[1] * direction[0]) < 1e-12


def test_a_short_tip_line_lasts_min_time_and_stays_slower():
    line = TipLine.at_speed((0.0, 0.0), (0.1, 0.0), 4.0, min_time=0.2)
    assert line.duration == pytest.approx(0.2)
    assert tip_speed(line) == pytest.approx(QUINTIC_PEAK * 0.1 / 0.2, rel=1e-5)
