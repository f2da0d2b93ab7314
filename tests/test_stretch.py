"""Stretches: mujoco.rollout with trial sensors gives the step loop's trial, bit for bit."""

import math

import mujoco
import numpy as np
import pytest

from bezier_ik import Capsule
from bezier_ik.problem import finish, make_problem
from bezier_ik.scenes import PAPER_JOINTS
from sim.pipeline import loop, trial
from sim.pipeline.arm import Arm
from sim.pipeline.motion import RestToRest
from sim.pipeline.scene import build_scene
from sim.pipeline.sensors import add_trial_sensors
from sim.pipeline.setpoints import joint_positions
from sim.pipeline.stretch import BOUND_SLACK, Roller

CHAIN = np.array(PAPER_JOINTS, dtype=float)
DISC_ON_PATH = Capsule.disc((3 * np.sin(0.4), 3 * np.cos(0.4)), 0.1)
DISC_BESIDE = Capsule.disc((-(0.05 + 0.1 + 0.005), 2.5), 0.1)  # 0.005 left of the start pose


def rotate_base(joints, target, *, obstacles=(), link_radius=0.0, angle=-0.8):
    """A stand-in solver that ignores obstacles: the straight arm turned at its base."""
    problem = make_problem(joints, target, obstacles, link_radius)
    pose = joint_positions([angle, 0, 0, 0, 0], problem.lengths, base=problem.base)
    return finish(problem, pose, solver="rotate-base", iterations=1, tol=10.0, unreachable=False)


def stepwise(arm, motion, record_hz, timeout):
    """The control loop as it was before stretches: Python between every physics step."""
    t0 = arm.time
    steps = max(1, round(loop.CONTROL_DT / arm.model.opt.timestep))
    control_dt = steps * arm.model.opt.timestep
    record_dt = 1.0 / record_hz
    rec = loop.Recording([0.0], [arm.qpos], [motion.ik])
    next_record = record_dt
    hold_start = None
    tip_before = arm.tip()
    while True:
        arm.set_setpoints(motion.setpoint(arm.time - t0, arm))
        arm.step(steps)
        t = arm.time - t0
        if t + 1e-9 >= next_record:
            rec.times.append(t)
            rec.frames.append(arm.qpos)
            rec.iks.append(motion.ik)
            next_record += record_dt
        tip_now = arm.tip()
        if t >= motion.duration and not motion.moving:
            slow = (
                float(np.abs(arm.data.qvel).max()) < loop.SETTLE_JOINT_SPEED
                and float(np.hypot(*(tip_now - tip_before))) / control_dt < loop.SETTLE_TIP_SPEED
            )
            if not slow:
                hold_start = None
            elif hold_start is None:
                hold_start = t
            elif t - hold_start >= loop.SETTLE_HOLD - 1e-9:
                rec.settled, rec.settle_time = True, hold_start
                break
            if t - motion.duration >= timeout:
                break
        tip_before = tip_now
    if rec.times[-1] < arm.time - t0 - 1e-9:
        rec.times.append(arm.time - t0)
        rec.frames.append(arm.qpos)
        rec.iks.append(motion.ik)
    return rec


CASES = {
    "free target": dict(target=(3.0, 2.0), solver="fabrik", tol=1e-9),
    "collision (straight ramp through a disc)": dict(
        target=(3.6, 3.5), obstacles=[DISC_ON_PATH], solver=rotate_base, plan=False
    ),
    "near miss": dict(target=(3.6, 3.5), obstacles=[DISC_BESIDE], solver=rotate_base),
    "track": dict(target=(4.0, 3.0), solver="bezier", motion="track"),
    # The arm barely moves: it is slow already when the target stops (the settle rule's start).
    "track a target 3e-6 from the tip": dict(target=(3e-6, 5.0), solver="bezier", motion="track"),
    "step into the floor": dict(target=(3.0, 2.0), solver=rotate_base, motion="step", angle=-1.7),
    "record faster than control": dict(target=(3.0, 2.0), solver=rotate_base, record_hz=250.0),
}


@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_stretches_give_the_step_loops_trial_bit_for_bit(case, monkeypatch):
    kwargs = dict(CASES[case])
    target = kwargs.pop("target")
    fast = trial.run_trial(target, **kwargs)
    monkeypatch.setattr(trial, "simulate", stepwise)
    slow = trial.run_trial(target, **kwargs)
    np.testing.assert_array_equal(fast.times, slow.times)
    np.testing.assert_array_equal(fast.qpos, slow.qpos)
    assert fast.contacts == slow.contacts and fast.near_misses == slow.near_misses
    assert (fast.settled, fast.reach_error, fast.sim_time) == (
        slow.settled,
        slow.reach_error,
        slow.sim_time,
    )
    assert fast.settle_time == slow.settle_time or (
        math.isnan(fast.settle_time) and math.isnan(slow.settle_time)
    )
    assert [ik.status for ik in fast.ik_frames] == [ik.status for ik in slow.ik_frames]
    if case.startswith("collision"):
        assert fast.collided and {c.kind for c in fast.contacts} == {"obstacle"}
    if case == "near miss":
        assert [m.geoms for m in fast.near_misses] == [("link3", "obstacle0")]
    if case.startswith("step into"):
        assert {c.kind for c in fast.contacts} == {"floor"}


@pytest.fixture()
def arm():
    return Arm(build_scene(CHAIN, obstacle_slots=2, extend=add_trial_sensors))


def test_rollout_and_accept_log_the_same_events_as_stepping(arm):
    def events(advance):
        from sim.pipeline.index import set_obstacles

        set_obstacles(arm.model, [DISC_ON_PATH, DISC_BESIDE], arm.index)
        arm.reset()
        advance()
        return arm.events(), arm.qpos, arm.time

    # Through the disc, back out, through again: events of one pair, apart in time.
    setpoints = np.array([[-0.8, 0, 0, 0, 0]] * 25 + [[0.0] * 5] * 30 + [[-0.8, 0, 0, 0, 0]] * 25)

    def stepping():
        for q in setpoints:
            arm.set_setpoints(q)
            arm.step(5)

    def stretches():
        for chunk in (setpoints[:7], setpoints[7:8], setpoints[8:]):
            arm.accept(arm.rollout(chunk, 5))

    a, b = events(stepping), events(stretches)
    hits = [c for c in a[0] if c.geoms == ("link3", "obstacle0") and c.depth > 0]
    assert len(hits) >= 2 and hits[0].time + hits[0].duration < hits[1].time
    assert a[0] == b[0]
    np.testing.assert_array_equal(a[1], b[1])
    assert a[2] == b[2]


def test_a_pair_seen_again_after_a_quiet_period_is_a_new_event():
    """An event ends at the first period nothing is near, even when no pair is a candidate.

    With no near-miss gap the floor bound is exact, so the period after a floor contact ends
    is quiet (no candidate at all): the event must close there, not merge with the next touch.
    """

    def floor_events(advance):
        arm = Arm(build_scene(CHAIN, extend=add_trial_sensors), near_gap=0.0)
        arm.reset()
        advance(arm)
        return [c for c in arm.events() if c.geoms == ("link5", "floor")]

    down = [[-1.7, 0.0, 0.0, 0.0, 0.0]]
    setpoints = np.array(down * 30 + [[0.0] * 5] * 30 + down * 30)

    def stepping(arm):
        for q in setpoints:
            arm.set_setpoints(q)
            arm.step(5)

    stepped = floor_events(stepping)
    rolled = floor_events(lambda arm: arm.accept(arm.rollout(setpoints, 5)))
    # The tip lands, bounces off, lands again, leaves; and lands once more after the lift.
    assert len(stepped) == 3 and stepped[0].time + stepped[0].duration < stepped[1].time
    assert rolled == stepped


def test_a_stretch_taken_in_part_leaves_the_arm_at_that_period(arm):
    arm.reset()
    stretch = arm.rollout(np.full((10, 5), 0.3), 5)
    arm.accept(stretch, 4)
    assert arm.time == stretch.times[3]
    np.testing.assert_array_equal(arm.qpos, stretch.qpos[3])
    np.testing.assert_array_equal(arm.tip(), stretch.tips[3])
    with pytest.raises(RuntimeError, match="reset"):
        arm.rollout(np.zeros((1, 5)), 5)
    arm.reset()
    arm.rollout(np.zeros((1, 5)), 5)


def test_accept_takes_only_the_last_stretch_and_at_most_its_length(arm):
    arm.reset()
    old = arm.rollout(np.zeros((2, 5)), 5)
    new = arm.rollout(np.zeros((2, 5)), 5)
    with pytest.raises(ValueError, match="last rollout"):
        arm.accept(old)
    with pytest.raises(ValueError, match="at most 2"):
        arm.accept(new, 3)


def test_a_mujoco_warning_inside_the_taken_periods_raises_with_its_time(arm, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo appends the warning to ./MUJOCO_LOG.TXT
    arm.reset()
    arm.data.qvel[0] = 1e12  # MuJoCo resets the state of a simulation this fast
    stretch = arm.rollout(np.zeros((3, 5)), 5)
    assert stretch.warnings == ("mjWARN_BADQVEL",) and stretch.warning == 0
    with pytest.raises(RuntimeError, match=r"mjWARN_BADQVEL at t = 0.0020 s"):
        arm.accept(stretch)


@pytest.mark.parametrize(
    ("setpoints", "match"),
    [(np.zeros((0, 5)), "K >= 1"), (np.zeros((2, 4)), r"\(K, 5\)"), ([[math.nan] * 5], "finite")],
)
def test_bad_setpoints_for_a_stretch_raise_a_clear_error(arm, setpoints, match):
    with pytest.raises(ValueError, match=match):
        arm.rollout(setpoints, 5)


def test_a_scene_without_trial_sensors_cannot_roll_out():
    plain = Arm(build_scene(CHAIN))
    with pytest.raises(ValueError, match="add_trial_sensors"):
        plain.rollout(np.zeros((1, 5)), 5)


def test_the_planar_bound_never_exceeds_mujocos_distance():
    """The near-miss filter is sound: a pair it drops is never closer than the gap."""
    rng = np.random.default_rng(7)
    arm = Arm(build_scene(CHAIN, obstacle_slots=3, extend=add_trial_sensors))
    roller = Roller(arm.model, arm.index)
    bounds = roller._bounds
    from sim.pipeline.index import set_obstacles

    worst = -math.inf
    for _ in range(30):
        obstacles = [
            Capsule(rng.uniform(-4, 4, 2), rng.uniform(-4, 4, 2), rng.uniform(0.05, 0.4)),
            Capsule.disc(rng.uniform(-4, 4, 2) * [1, 0.5] + [0, 2], rng.uniform(0.05, 0.4)),
            Capsule.disc(rng.uniform(-3, 3, 2) + [0, 2], 0.1),
        ]
        set_obstacles(arm.model, obstacles, arm.index)
        poses = rng.uniform(-2.5, 2.5, (20, 5))
        chains, exact = [], []
        for q in poses:
            arm.set_pose(q)
            chains.append(arm.joint_positions())
            exact.append(
                [
                    mujoco.mj_geomDistance(arm.model, arm.data, int(a), int(b), 10.0, None)
                    for a, b in roller._pairs
                ]
            )
        # With a gap as wide as the scene, every pair is a candidate: compare the bound itself.
        for gap in (0.01, 0.5, 2.0):
            candidates = bounds.candidates(np.array(chains), gap)
            missed = (np.array(exact) < gap) & ~candidates
            assert not missed.any(), f"gap {gap}: pairs closer than the gap were filtered out"
        worst = max(worst, float(np.min(exact)))
    assert worst > -math.inf and BOUND_SLACK < 1e-6


def test_a_floor_that_is_not_level_has_no_bound_its_pairs_are_always_measured():
    model = build_scene(CHAIN, extend=add_trial_sensors)
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    model.geom_quat[floor] = [np.cos(0.05), np.sin(0.05), 0.0, 0.0]  # tilted a little
    roller = Roller(model, Arm(model).index)
    arm = Arm(model)
    chains = np.array([arm.joint_positions()] * 3)
    candidates = roller._bounds.candidates(chains, 0.01)
    on_floor = roller._pairs[:, 1] == floor
    assert on_floor.any() and candidates[:, on_floor].all()
    assert not candidates[:, ~on_floor].any()  # the straight arm is far from itself


def test_rest_to_rest_at_many_is_at_for_every_time_bit_for_bit():
    schedule = RestToRest.along([[0, 0, 0], [1.0, -0.5, 0.2], [0.3, 0.3, 2.0]], 4.0, min_time=0.2)
    times = np.concatenate([np.linspace(-0.1, schedule.duration + 0.1, 397), schedule.starts])
    many = schedule.at_many(times)
    for t, row in zip(times, many, strict=True):
        np.testing.assert_array_equal(row, schedule.at(float(t)))


def test_period_starts_are_mujocos_times():
    arm = trial.arm_for(CHAIN, 0.05, 0)
    arm.reset()
    clock = loop._Clock(arm.time, 5, 0.01, 1 / 30)
    starts = clock.period_starts(arm.time, 40, arm.model.opt.timestep)
    stretch = arm.rollout(np.zeros((40, 5)), 5)
    arm.accept(stretch)
    np.testing.assert_array_equal(starts[1:], stretch.times[:-1])


def test_the_settle_rule_measures_the_first_periods_tip_speed_from_the_last_stretch():
    from types import SimpleNamespace

    clock = loop._Clock(0.0, 5, 0.01, 1 / 30)
    rule = loop._SettleRule(duration=0.0, timeout=5.0, control_dt=0.01)
    still = np.zeros((10, 2)) + [1.0, 2.0]
    stretch = SimpleNamespace(tips=still, qvel=np.zeros((10, 5)), times=0.01 * np.arange(1, 11))
    # The tip arrived from 1e-3 away during the first period: 0.1 link units/s, not slow.
    end, _ = rule.scan(stretch, clock, still[0] - [1e-3, 0.0])
    assert rule.settled and rule.settle_time == pytest.approx(0.02)
    rule = loop._SettleRule(duration=0.0, timeout=5.0, control_dt=0.01)
    rule.scan(stretch, clock, still[0])
    assert rule.settle_time == pytest.approx(0.01)


def test_the_contact_sensor_counts_mujocos_contacts():
    """The trial sensor reads how many contacts MuJoCo's collision found (the stretch's steps
    with contacts are those where it is not zero): poses with none, one and several."""
    from sim.pipeline.index import set_obstacles
    from sim.pipeline.sensors import TrialSensors

    arm = Arm(build_scene(CHAIN, obstacle_slots=3, extend=add_trial_sensors))
    column = TrialSensors(arm.model, arm.index).contacts_column
    # Discs on the straight arm's axis; the folded pose touches only one, the turned one none.
    discs = [Capsule.disc((0, 1.5), 0.3), Capsule.disc((0, 3.5), 0.3), Capsule.disc((0, 4.5), 0.2)]
    set_obstacles(arm.model, discs, arm.index)
    seen = set()
    for q in ([0.0, 0, 0, 0, 0], [1.2, 0, 0, 0, 0], [0.0, 3.0, -3.0, 0, 0]):
        arm.set_pose(q)
        assert arm.data.sensordata[column] == arm.data.ncon
        seen.add(min(int(arm.data.ncon), 2))
    assert seen == {0, 1, 2}  # none, one, and more than one contact
