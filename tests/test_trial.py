"""Reach trials: the paper's targets in MuJoCo, collisions, motions, reports, the CLI."""

import functools
import json
import math
import pickle

import numpy as np
import pytest

from bezier_ik import Capsule, Floor
from bezier_ik.problem import finish, make_problem
from bezier_ik.scenes import PAPER_JOINTS, PAPER_TARGETS
from sim.pipeline import loop
from sim.pipeline.params import JOINT_RANGE, floor_height
from sim.pipeline.result import TrialResult
from sim.pipeline.runner import run_trials
from sim.pipeline.setpoints import joint_angles, joint_positions
from sim.pipeline.trial import CONTROL_DT, MIN_MOVE_TIME, SETTLE_HOLD, arm_for, run_trial
from sim.reports.trials import write as write_report

# The Bezier solver, and FABRIK at a tight tolerance (both must be registered).
SOLVER_OPTIONS = {"bezier": {}, "fabrik": {"tol": 1e-9}}


def rotate_base(joints, target, *, obstacles=(), link_radius=0.0, angle=-0.8):
    """A stand-in solver that ignores obstacles: the straight arm turned at its base."""
    problem = make_problem(joints, target, obstacles, link_radius)
    pose = joint_positions([angle, 0, 0, 0, 0], problem.lengths, base=problem.base)
    far = problem.distance > problem.total
    return finish(problem, pose, solver="rotate-base", iterations=1, tol=10.0, unreachable=far)


@pytest.mark.parametrize("solver", sorted(SOLVER_OPTIONS))
@pytest.mark.parametrize("target", [tuple(t) for t in PAPER_TARGETS], ids=str)
def test_paper_targets_settle_within_1e_5_without_contact(solver, target):
    result = run_trial(target, solver=solver, **SOLVER_OPTIONS[solver])
    assert result.ik.reached
    assert result.settled
    assert result.reach_error <= 1e-5
    assert not result.collided and result.contacts == ()
    assert result.out_of_range == ()
    np.testing.assert_allclose(result.setpoints, result.qpos[-1], atol=1e-5)


def test_an_obstacle_planted_on_the_path_is_a_collision():
    planted = Capsule.disc((3 * np.sin(0.4), 3 * np.cos(0.4)), 0.1)
    # The straight joint-space ramp (no planning) sweeps link 3 through the disc.
    result = run_trial((3.6, 3.5), obstacles=[planted], solver=rotate_base, plan=False)
    assert result.collided
    assert {c.kind for c in result.contacts} == {"obstacle"}
    assert max(c.depth for c in result.contacts) > 0.01
    assert result.path_clearance < 0


def test_a_planned_path_goes_around_the_obstacle_the_straight_ramp_hits():
    planted = Capsule.disc((3 * np.sin(0.4), 3 * np.cos(0.4)), 0.1)
    result = run_trial((3.6, 3.5), obstacles=[planted], solver=rotate_base)
    assert result.planned and len(result.path) > 2
    assert result.path_clearance > 0
    assert not result.collided and result.settled


def test_a_near_miss_is_not_a_collision():
    beside = Capsule.disc((-(0.05 + 0.1 + 0.005), 2.5), 0.1)  # 0.005 left of the start pose
    result = run_trial((3.6, 3.5), obstacles=[beside], solver=rotate_base)
    assert not result.collided
    assert [m.geoms for m in result.near_misses] == [("link3", "obstacle0")]


def test_same_trial_gives_the_same_trajectory():
    a = run_trial((3.0, 2.0), solver=rotate_base)
    b = run_trial((3.0, 2.0), solver=rotate_base)
    np.testing.assert_array_equal(a.qpos, b.qpos)
    np.testing.assert_array_equal(a.times, b.times)


def test_recording_follows_record_hz():
    result = run_trial((3.0, 2.0), solver=rotate_base, record_hz=10.0)
    steps = np.diff(result.times)
    assert np.all(steps[:-1] >= 0.1 - 1e-9) and np.all(steps[:-1] < 0.1 + 0.011)
    assert result.qpos.shape == (len(result.times), 5)
    assert result.ik_frames == (result.ik,)


def test_track_motion_re_solves_every_control_step():
    result = run_trial((4.0, 3.0), solver="fabrik", motion="track", tol=1e-9)
    assert result.ik_solves > 50
    assert len(result.ik_frames) == len(result.times)
    assert result.reach_error <= 1e-5 and result.settled


def test_step_motion_jumps_and_still_settles():
    result = run_trial((3.0, 2.0), solver=rotate_base, motion="step")
    assert result.motion_time == 0.0 and result.settled


def test_a_solver_status_other_than_reached_still_runs():
    result = run_trial((30.0, 0.0), solver=rotate_base)  # far beyond reach
    assert result.status == "unreachable" and result.settled


def test_trial_results_pickle_and_run_across_processes(tmp_path):
    result = run_trial((3.0, 2.0), solver=rotate_base, name="one")
    back = pickle.loads(pickle.dumps(result))
    assert isinstance(back, TrialResult) and back.name == "one"
    np.testing.assert_array_equal(back.qpos, result.qpos)
    assert back.ik.status is result.ik.status
    specs = [{"target": (3.0, 2.0), "solver": "fabrik", "name": f"t{k}"} for k in range(2)]
    results = run_trials(specs, processes=2, progress=False)
    assert [r.name for r in results] == ["t0", "t1"]
    write_report(results, tmp_path)
    rows = json.loads((tmp_path / "trials.json").read_text())
    assert [r["name"] for r in rows] == ["t0", "t1"]
    header = (tmp_path / "trials.csv").read_text().splitlines()[0]
    assert "reach_error" in header and "collided" in header
    report = (tmp_path / "report.md").read_text()
    assert "0.0019" in report and "| t0 |" in report


def test_cli_writes_a_report(tmp_path, capsys):
    from sim.cli import main

    code = main(
        [
            "trials",
            "--solver",
            "fabrik",
            "--targets",
            "random:2",
            "--scene",
            "random:1",
            "--processes",
            "1",
            "--no-progress",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    assert len(json.loads((tmp_path / "trials.json").read_text())) == 3


def test_cli_without_a_renderer_prints_why_and_goes_on(tmp_path, capsys, monkeypatch):
    from sim.cli import main
    from sim.render import backend as render

    monkeypatch.setattr(render, "backend_status", lambda: "no OpenGL here (test)")
    code = main(
        [
            "trials",
            "--solver",
            "fabrik",
            "--targets",
            "random:1",
            "--clip",
            "--processes",
            "1",
            "--no-progress",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    assert "no OpenGL here (test)" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"target": (1, np.nan)}, "finite"),
        ({"target": (1, 1), "motion": "teleport"}, "interpolate, track, step"),
        ({"target": (1, 1), "solver": "nope"}, "valid solvers"),
        ({"target": (1, 1), "record_hz": 0}, "record_hz"),
        ({"target": (1, 1), "link_radius": 0}, "link_radius"),
        ({"target": (1, 1), "obstacles": ["rock"]}, "Capsule"),
        ({"target": (1, 1), "joints": [[0, 0]]}, "at least 2"),
    ],
)
def test_bad_input_raises_a_clear_value_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        run_trial(**kwargs)


def test_run_trials_rejects_a_spec_without_target():
    with pytest.raises(ValueError, match="target"):
        run_trials([{"solver": "fabrik"}], progress=False)


def test_default_start_is_the_paper_arm():
    result = run_trial((3.0, 2.0), solver=rotate_base)
    np.testing.assert_array_equal(result.start, PAPER_JOINTS)


def test_a_failing_trial_in_a_worker_process_raises_instead_of_hanging():
    from bezier_ik.errors import InvalidOptionError
    from sim.pipeline.runner import run_trials

    with pytest.raises(InvalidOptionError, match="tol"):
        run_trials([{"target": (3.0, 2.0), "tol": -1.0}], processes=2, progress=False)


def pointing(joints, target, *, obstacles=(), link_radius=0.0, calls=None, **options):
    """A stand-in solver: the straight arm pointing at the target; records what it was given."""
    problem = make_problem(joints, target, obstacles, link_radius)
    if calls is not None:
        calls.append((np.array(problem.joints), np.array(problem.target), tuple(obstacles)))
    d = problem.target - problem.base
    pose = joint_positions([math.atan2(-d[0], d[1]), 0, 0, 0, 0], problem.lengths)
    far = problem.distance > problem.total
    return finish(problem, pose, solver="pointing", iterations=1, tol=10.0, unreachable=far)


def folded(joints, target, *, obstacles=(), link_radius=0.0, **options):
    """A stand-in solver whose pose needs joint 5 beyond its range (3.1 > 170 deg)."""
    problem = make_problem(joints, target, obstacles, link_radius)
    pose = joint_positions([0, 0, 0, 0, 3.1], problem.lengths)
    return finish(problem, pose, solver="folded", iterations=1, tol=10.0)


def test_the_settle_hold_lasts_settle_hold_after_the_motion(monkeypatch):
    result = run_trial((3.0, 2.0), solver=rotate_base, motion="step")
    assert result.settled
    held = result.sim_time - result.settle_time
    assert SETTLE_HOLD - 1e-9 <= held <= SETTLE_HOLD + CONTROL_DT + 1e-9
    monkeypatch.setattr(loop, "SETTLE_HOLD", 0.3)
    longer = run_trial((3.0, 2.0), solver=rotate_base, motion="step")
    assert longer.settled and longer.settle_time >= longer.motion_time
    assert longer.sim_time - longer.settle_time == pytest.approx(0.3, abs=CONTROL_DT + 1e-9)
    still = longer.qpos[longer.times >= longer.settle_time]
    assert len(still) >= 8 and np.ptp(still, axis=0).max() < 1e-4


def test_track_motion_never_sends_a_setpoint_out_of_range_on_the_way():
    goal = joint_positions([-0.5, 0, 0, 0, 0], np.ones(5))[-1]

    def wild(joints, target, **kwargs):  # out of range on the way, fine at both ends
        if math.dist(target, goal) < 1e-9:
            return rotate_base(joints, target, angle=-0.5, **kwargs)
        if math.dist(target, PAPER_JOINTS[-1]) < 1e-9:
            return rotate_base(joints, target, angle=0.0, **kwargs)
        return folded(joints, target, **kwargs)

    result = run_trial(goal, solver=wild, motion="track")
    low, high = -JOINT_RANGE, JOINT_RANGE
    assert np.all((result.qpos[:, 1:] >= low) & (result.qpos[:, 1:] <= high))
    assert result.out_of_range == ()  # the folded pose was refused, not sent and clamped
    assert "tracking stopped at t=0.01 s" in result.plan_reason
    assert "joint 5 would jump" in result.plan_reason
    assert result.outcome == "success" and result.path_certified > 0


def test_the_reach_error_is_measured_in_mujoco_not_taken_from_the_solver():
    # The solver's pose is exact (IK error 0) but needs joint 5 beyond its range: MuJoCo clamps
    # the setpoint, and the tip ends up elsewhere.
    target = joint_positions([0, 0, 0, 0, 3.1], np.ones(5))[-1]
    result = run_trial(target, solver=folded, motion="step")
    assert result.ik.error < 1e-12 and result.out_of_range == (4,)
    tip = joint_positions(result.qpos[-1], np.ones(5))[-1]
    assert result.reach_error == pytest.approx(math.dist(tip, target), abs=1e-9)
    assert result.reach_error > 0.1


def test_recorded_frames_are_the_first_control_instants_at_each_record_period():
    result = run_trial((3.0, 2.0), solver=rotate_base, record_hz=30.0)
    expected = [0.0]
    for k in range(1, 1000):  # the first control instant at or after k / 30 s, until the end
        t = math.ceil(round(k / 30.0 / CONTROL_DT, 6)) * CONTROL_DT
        if t > result.sim_time + 1e-9:
            break
        expected.append(t)
    if expected[-1] < result.sim_time - 1e-9:
        expected.append(result.sim_time)  # and the last instant
    np.testing.assert_allclose(result.times, expected, atol=1e-9)
    assert result.qpos.shape == (len(expected), 5)


def test_track_re_solves_from_the_pose_mujoco_measures():
    calls = []
    result = run_trial((3.0, 2.0), solver=functools.partial(pointing, calls=calls), motion="track")
    assert result.ik_solves == len(calls) > 20
    np.testing.assert_allclose(calls[0][0], PAPER_JOINTS, atol=1e-12)  # from the start pose
    lags = []
    for (given, _, _), (_, previous_target, _) in zip(calls[2:], calls[1:], strict=False):
        asked = pointing(PAPER_JOINTS, previous_target)  # what the previous solve returned
        lags.append(np.abs(given - asked.joints).max())
        np.testing.assert_allclose(np.hypot(*np.diff(given, axis=0).T), 1.0, atol=1e-9)
    # The servos lag the moving setpoints: the measured pose is not the last solution.
    assert np.median(lags) > 1e-4


def test_a_short_motion_lasts_min_move_time():
    result = run_trial((0.05, 5.0), solver=functools.partial(rotate_base, angle=-0.01))
    assert result.motion_time == pytest.approx(MIN_MOVE_TIME)
    assert result.settled and result.settle_time >= MIN_MOVE_TIME


def test_the_scene_cache_keys_on_base_lengths_radius_and_slots():
    chain = np.array(PAPER_JOINTS, dtype=float)
    thin, thick = arm_for(chain, 0.05, 0), arm_for(chain, 0.1, 0)
    assert thin is arm_for(chain, 0.05, 0) and thin is not thick
    assert thin.model.geom("link1").size[0] == 0.05
    assert thick.model.geom("link1").size[0] == 0.1
    assert len(arm_for(chain, 0.05, 5).index.slots) == 8  # slots come in fours
    assert arm_for(chain + [1.0, 0.0], 0.05, 0).joint_positions()[0].tolist() == [1.0, 0.0]


def test_the_solver_sees_the_floor_unless_told_not_to():
    disc = Capsule.disc((-2.0, 2.0), 0.2)
    for avoid, expected in ((True, (disc, Floor(floor_height(0.05)))), (False, (disc,))):
        calls = []
        run_trial(
            (3.0, 2.0),
            obstacles=[disc],
            solver=functools.partial(pointing, calls=calls),
            motion="step",
            avoid_floor=avoid,
        )
        assert calls[0][2] == expected


def test_the_reported_setpoints_are_the_final_solutions_angles():
    result = run_trial((3.0, 2.0), solver=rotate_base, motion="step")
    np.testing.assert_allclose(result.setpoints, joint_angles(result.ik.joints), atol=1e-12)
    np.testing.assert_allclose(result.setpoints, [-0.8, 0, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(result.qpos[-1], result.setpoints, atol=1e-5)


@pytest.mark.parametrize("criterion", ["joints", "tip"])
def test_each_settle_criterion_alone_holds_over_the_whole_hold(monkeypatch, criterion):
    # With the other criterion switched off, the one left must still make "settled" mean at
    # rest: every joint (or the tip) slower than its bound from the settle time on.
    other = "SETTLE_TIP_SPEED" if criterion == "joints" else "SETTLE_JOINT_SPEED"
    monkeypatch.setattr(loop, other, math.inf)
    result = run_trial((3.0, 2.0), solver=rotate_base, motion="step", record_hz=100.0)
    assert result.settled
    held = result.times[:-1] >= result.settle_time - 1e-9  # frame intervals in the hold
    assert held.sum() >= 4
    dt = np.diff(result.times)[held]
    if criterion == "joints":
        speeds = np.abs(np.diff(result.qpos, axis=0))[held].max(axis=1) / dt
        assert speeds.max() < loop.SETTLE_JOINT_SPEED
    else:
        tips = np.array([joint_positions(q, np.ones(5))[-1] for q in result.qpos])
        speeds = np.hypot(*np.diff(tips, axis=0)[held].T) / dt
        assert speeds.max() < loop.SETTLE_TIP_SPEED


def test_a_trial_that_never_settles_gives_up_timeout_after_the_motion(monkeypatch):
    monkeypatch.setattr(loop, "SETTLE_JOINT_SPEED", 0.0)  # nothing is ever that slow
    result = run_trial((3.0, 2.0), solver=rotate_base, timeout=0.3)
    assert not result.settled and math.isnan(result.settle_time)
    assert result.motion_time > 0.3  # the timeout counts from the motion's end, not the start
    assert result.sim_time == pytest.approx(result.motion_time + 0.3, abs=CONTROL_DT + 1e-9)
    assert result.outcome == "not_settled"


def test_the_start_angles_and_arm_kept_from_the_last_trial_are_those_of_this_chain(monkeypatch):
    from sim.pipeline import arms

    monkeypatch.setattr(arms, "_ARMS", dict(arms._ARMS))  # the other tests keep their arms
    straight = np.array(PAPER_JOINTS, dtype=float)
    bent = joint_positions([0.3, -0.2, 0.1, 0.4, -0.5], np.ones(5))
    for chain in (straight, bent, straight, bent):
        angles = arms.start_angles_of(chain)
        np.testing.assert_array_equal(angles, joint_angles(chain))
        assert not angles.flags.writeable  # shared between trials: nobody may change it
    thin, thick = arm_for(straight, 0.05, 0), arm_for(bent, 0.1, 0)
    assert arm_for(straight, 0.05, 0) is thin and arm_for(bent, 0.1, 0) is thick
    slotted = arm_for(straight, 0.05, 3)
    assert slotted is not thin  # more obstacle slots: another scene
    arms._ARMS.clear()  # an arm evicted from the cache is not handed out again
    assert arm_for(straight, 0.05, 3) is not slotted


def test_a_trial_records_its_cpu_time_apart_from_its_wall_time(monkeypatch):
    """The CPU time is the trial process's, over the trial: a clock that other programs'
    turns do not advance (here a process clock that runs 1 s per call, against the wall)."""
    ticks = iter(range(1000))
    monkeypatch.setattr("sim.pipeline.trial.time.process_time", lambda: float(next(ticks)))
    result = run_trial(PAPER_TARGETS[0])
    assert result.cpu_time == 1.0  # read once at the start and once at the end
    assert 0.0 < result.wall_time < 1.0
