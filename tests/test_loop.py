"""The control loop's per-stretch numpy: batched feedforward, frames due, the settle rule.

Each vectorised piece is checked against the period-by-period rule it replaces, written out
here in plain Python (the reference), bit for bit.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bezier_ik import Capsule
from bezier_ik.scenes import PAPER_JOINTS
from sim.pipeline import loop
from sim.pipeline.index import set_obstacles
from sim.pipeline.motion import RestToRest
from sim.pipeline.scene import build_scene
from sim.pipeline.servo import Feedforward


def _inverse_reference(model, q, qdot, qddot):
    """The feedforward of one state as servo.py documents it: q + tau / kp (q at rest)."""
    if not (np.any(qdot) or np.any(qddot)):
        return np.array(q, dtype=float)
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:], data.qacc[:] = q, qdot, qddot
    mujoco.mj_inverse(model, data)
    return q + data.qfrc_inverse / model.actuator_gainprm[:, 0]


def test_batched_feedforward_is_each_states_inverse_dynamics_bit_for_bit():
    model = build_scene(PAPER_JOINTS)
    schedule = RestToRest.along(
        [np.zeros(5), [-1.0, 0.8, -0.6, 0.9, -0.5], [0.2, 0.1, 0.0, -0.3, 0.4]], 4.0
    )
    # Before, along and after the motion: rows at rest and rows moving, mixed.
    times = np.linspace(-0.05, schedule.duration + 0.05, 61)
    q, qdot, qddot = schedule.state_many(times)
    assert 0 < int(np.sum(~np.any(qdot, axis=1))) < len(times)
    shaped = Feedforward(model).setpoints(q, qdot, qddot)
    for k in range(len(times)):
        np.testing.assert_array_equal(shaped[k], _inverse_reference(model, q[k], qdot[k], qddot[k]))
    moving = np.any(qdot, axis=1)
    assert np.abs(shaped[moving] - q[moving]).max() > 1e-3  # the shaping does something


def test_one_state_feedforward_is_the_batch_of_one():
    model = build_scene(PAPER_JOINTS)
    ff = Feedforward(model)
    q, qdot, qddot = np.full(5, 0.2), np.full(5, 1.5), np.full(5, -3.0)
    np.testing.assert_array_equal(
        ff.setpoint(q, qdot, qddot), _inverse_reference(model, q, qdot, qddot)
    )
    np.testing.assert_array_equal(ff.setpoint(q, np.zeros(5), np.zeros(5)), q)


def test_feedforward_at_a_pose_in_contact_is_the_free_space_one():
    """Contacts at a desired pose add no force: the obstacle-free setpoint, bit for bit."""
    model = build_scene(PAPER_JOINTS, [Capsule.disc((0.0, 2.5), 0.2)])  # across link 3
    q, qdot, qddot = np.zeros(5), np.full(5, -1.5), np.full(5, 3.0)  # pushing into the disc
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_forward(model, data)
    assert data.ncon > 0  # the pose touches the disc
    shaped = Feedforward(model).setpoint(q, qdot, qddot)
    assert model.opt.disableflags == 0  # the shared model is left as it was
    touching = _inverse_reference(model, q, qdot, qddot)
    set_obstacles(model, [])  # the same arm, nothing to touch
    np.testing.assert_array_equal(shaped, _inverse_reference(model, q, qdot, qddot))
    assert not np.array_equal(shaped, touching)  # MuJoCo's contact forces are left out


@given(
    st.lists(st.floats(1e-4, 0.03), min_size=1, max_size=60),
    st.sampled_from([1 / 30, 0.01, 0.004, 0.025]),
    st.integers(1, 4),
)
def test_frames_due_in_a_stretch_are_those_of_the_period_by_period_check(gaps, record_dt, parts):
    times = np.cumsum(gaps)
    # The rule period by period: a frame at the first time that reaches the next record time
    # (1e-9 early counts), then the next record time moves on by one interval.
    next_record, expected = record_dt, []
    for k, t in enumerate(times.tolist()):
        if t + 1e-9 >= next_record:
            expected.append(k)
            next_record += record_dt
    clock = loop._Clock(0.0, 5, 0.01, record_dt)
    got: list[int] = []
    for chunk in np.array_split(np.arange(len(times)), parts):  # stretch after stretch
        if len(chunk):
            got += [int(chunk[0]) + k for k in clock.records_due(times[chunk])]
    assert got == expected
    assert clock.next_record == next_record


def _settle_reference(duration, timeout, times, fastest, moved):
    """The settle rule period by period, as the loop applied it before it ran on arrays."""
    hold = None
    for k, t in enumerate(times):
        if t < duration:
            continue
        if not (fastest[k] < loop.SETTLE_JOINT_SPEED and moved[k] < loop.SETTLE_TIP_SPEED):
            hold = None
        elif hold is None:
            hold = t
        elif t - hold >= loop.SETTLE_HOLD - 1e-9:
            return k, True, hold
        if t - duration >= timeout:
            return k, False, math.nan
    return -1, False, math.nan


@given(
    st.lists(st.tuples(st.booleans(), st.integers(1, 9)), min_size=1, max_size=12),
    st.integers(0, 20),
    st.sampled_from([0.03, 0.2, 5.0]),
    st.integers(1, 4),
)
def test_the_settle_rule_on_stretches_ends_where_the_period_by_period_rule_does(
    runs, start, timeout, parts
):
    slow_ = np.concatenate([np.full(n, value) for value, n in runs])  # runs of slow periods
    times = 0.01 * np.arange(1, len(slow_) + 1)
    fastest = np.where(slow_, 0.5, 2.0) * loop.SETTLE_JOINT_SPEED
    moved = np.where(slow_, 0.5, 1.0) * loop.SETTLE_TIP_SPEED  # the tip alone can break it
    duration = float(times[min(start, len(times) - 1)]) - 0.005
    expected = _settle_reference(duration, timeout, times.tolist(), fastest, moved)
    rule = loop._SettleRule(duration, timeout, 0.01)
    end = -1
    for chunk in np.array_split(np.arange(len(times)), parts):  # the runs span stretches
        if len(chunk) and not rule.done:
            k = rule._apply(times[chunk], fastest[chunk], moved[chunk])
            end = int(chunk[0]) + k if k >= 0 else -1
    assert (end, rule.settled) == expected[:2]
    assert rule.settle_time == expected[2] or (
        math.isnan(expected[2]) and math.isnan(rule.settle_time)
    )
    assert rule.done == (end >= 0)


def test_the_settle_rule_waits_for_the_motion_to_end():
    rule = loop._SettleRule(duration=0.5, timeout=5.0, control_dt=0.01)
    times = 0.01 * np.arange(1, 40)
    assert rule._apply(times, np.zeros(39), np.zeros(39)) == -1
    assert not rule.started and rule.hold_start is None


@pytest.mark.parametrize("hold", [None, 0.02, 0.0])
def test_a_slow_run_carried_from_the_last_stretch_counts_from_its_start(hold):
    rule = loop._SettleRule(duration=0.0, timeout=5.0, control_dt=0.01)
    rule.hold_start, rule.started = hold, hold is not None
    times = 0.01 * np.arange(5, 12)
    end = rule._apply(times, np.zeros(7), np.zeros(7))
    if hold is None:  # the run starts at 0.05: held 0.05 at 0.10
        assert (end, rule.settle_time) == (5, pytest.approx(0.05))
    elif hold:  # held since 0.02: 0.05 later is 0.07
        assert (end, rule.settle_time) == (2, 0.02)
    else:  # held since 0.0: the stretch's first period already ends the trial
        assert (end, rule.settle_time) == (0, 0.0)


def test_the_trial_gives_up_exactly_timeout_after_the_motion():
    times = 0.01 * np.arange(1, 10)
    rule = loop._SettleRule(duration=0.0, timeout=float(times[4]), control_dt=0.01)
    fast = np.ones(9)
    assert rule._apply(times, fast, fast) == 4
    assert rule.done and not rule.settled and rule.hold_start is None


def test_a_frame_is_due_when_the_time_meets_the_record_time_within_1e_9():
    record_dt = 0.05
    clock = loop._Clock(0.0, 5, 0.01, record_dt)
    times = np.array([record_dt - 2e-9, record_dt - 1e-9, record_dt])
    assert times[1] + 1e-9 == record_dt  # the tie the check resolves as due
    assert clock.records_due(times) == [1]


def test_a_trial_that_never_settles_takes_a_few_growing_stretches_and_none_past_its_timeout(
    monkeypatch,
):
    from sim.pipeline import trial

    lengths = _stretch_lengths(monkeypatch)
    monkeypatch.setattr(loop, "SETTLE_JOINT_SPEED", 0.0)  # nothing is ever slow enough
    result = trial.run_trial((3.0, 2.0), solver="fabrik", timeout=2.0)
    assert not result.settled
    assert result.sim_time == pytest.approx(result.motion_time + 2.0, abs=0.011)
    hold = round(loop.STRETCH_HOLD / loop.CONTROL_DT)
    assert hold <= lengths[1] <= hold + 1  # the first later stretch, then each one doubles
    assert all(
        2 * a - 1 <= b <= 2 * a + 1 for a, b in zip(lengths[1:-2], lengths[2:-1], strict=True)
    )
    assert len(lengths) <= 7, lengths  # 0.05 s stretches would take 40
    # The last stretch stops at the timeout: nothing simulated past the period that ends it.
    assert 0.01 * sum(lengths) == pytest.approx(result.sim_time, abs=1e-9)


def _stretch_lengths(monkeypatch) -> list[int]:
    from sim.pipeline.arm import Arm

    lengths: list[int] = []
    rollout = Arm.rollout

    def counted(arm, setpoints, steps):
        lengths.append(len(setpoints))
        return rollout(arm, setpoints, steps)

    monkeypatch.setattr(Arm, "rollout", counted)
    return lengths


@pytest.mark.parametrize("target", [(3.0, 2.0), (-2.0, 0.5), (1.0, 4.0)])
def test_a_step_trial_simulates_at_most_one_stretch_past_its_settle_point(monkeypatch, target):
    from sim.pipeline import trial

    lengths = _stretch_lengths(monkeypatch)
    result = trial.run_trial(target, motion="step")
    assert result.settled
    assert lengths[0] == round(loop.STEP_LOOKAHEAD / loop.CONTROL_DT)
    # A later stretch that starts inside the settled hold ends where the hold completes: the
    # periods simulated past the trial's end are those of at most one stretch that found the
    # arm still moving (0.05 s), never the 0.1-0.2 s of a grown one.
    wasted = 0.01 * sum(lengths) - result.sim_time
    assert -1e-9 <= wasted <= loop.STRETCH_HOLD + 1e-9, (lengths, result.sim_time)
    assert len(lengths) <= 3, lengths


def test_a_later_stretch_ends_where_a_running_hold_completes():
    from sim.pipeline import trial
    from sim.pipeline.trial import arm_for

    chain = np.asarray(PAPER_JOINTS, dtype=float)
    arm = arm_for(chain, 0.05, 0)
    goal = np.zeros(5)
    arm.reset(goal)
    rule = loop._SettleRule(0.0, 5.0, loop.CONTROL_DT)
    rule.started, rule.hold_start = True, 0.02  # slow since t = 0.02 s, 0.03 s ago
    clock = loop._Clock(arm.time - 0.05, 5, loop.CONTROL_DT, 1 / 30)
    hold = trial._Hold(goal, None)  # type: ignore[arg-type]
    ahead = loop._setpoints_ahead(hold, arm, clock, rule)
    assert len(ahead) == round((0.02 + loop.SETTLE_HOLD - 0.05) / loop.CONTROL_DT)  # 2 periods
    rule.hold_start = None  # moving at the end of the last stretch: the stretch grows
    stretch = loop._setpoints_ahead(hold, arm, clock, rule)
    assert len(stretch) == round(loop.STRETCH_HOLD / loop.CONTROL_DT)


@given(
    st.integers(2, 5),
    st.integers(0, 2**32 - 1),
    st.sampled_from(["along", "past the end", "spanning"]),
)
def test_states_of_a_stretch_are_each_times_scalar_state_bit_for_bit(points, seed, when):
    rng = np.random.default_rng(seed)
    schedule = RestToRest.along(rng.normal(size=(points, 5)), 4.0, max_accel=25.0, min_time=0.2)
    end = schedule.duration
    times = {
        "along": np.sort(rng.uniform(0.0, end, 40)),
        "past the end": end + 1e-12 + np.sort(rng.uniform(0.0, 0.3, 7)),
        "spanning": np.linspace(-0.05, end + 0.05, 50),
    }[when]
    many = schedule.state_many(times)
    for k, t in enumerate(times.tolist()):
        for got, want in zip(many, schedule.state(t), strict=True):
            assert got[k].tobytes() == np.asarray(want, dtype=float).tobytes(), (when, t)


def test_a_period_that_is_not_slow_restarts_the_hold():
    # Slow 0.01-0.03, fast at 0.04, slow again from 0.05: held 0.05 only at 0.10.
    slow = np.array([1, 1, 1, 0, 1, 1, 1, 1, 1, 1], dtype=bool)
    times = 0.01 * np.arange(1, 11)
    fastest = np.where(slow, 0.5, 2.0) * loop.SETTLE_JOINT_SPEED
    moved = np.zeros(10)
    rule = loop._SettleRule(duration=0.0, timeout=5.0, control_dt=0.01)
    assert rule._apply(times[:8], fastest[:8], moved[:8]) == -1
    assert rule.hold_start == pytest.approx(0.05)
    assert rule._apply(times[8:], fastest[8:], moved[8:]) == 1  # 0.10, the second of these
    assert rule.settle_time == pytest.approx(0.05)
    expected = _settle_reference(0.0, 5.0, times.tolist(), fastest, moved)
    assert expected == (9, True, rule.settle_time)
