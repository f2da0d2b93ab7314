"""Reach trials: the paper's targets in MuJoCo, collisions, motions, reports, the CLI."""

import json
import pickle

import numpy as np
import pytest

from bezier_ik import SOLVERS, Capsule
from bezier_ik.problem import finish, make_problem
from bezier_ik.scenes import PAPER_JOINTS, PAPER_TARGETS
from sim.pipeline.result import TrialResult
from sim.pipeline.runner import run_trials
from sim.pipeline.setpoints import joint_positions
from sim.pipeline.trial import run_trial
from sim.reports.trials import write as write_report

# The Bezier solver when it is registered, else FABRIK at a tight tolerance.
SOLVER_OPTIONS = {"bezier": {}, "fabrik": {"tol": 1e-9}}
AVAILABLE = [name for name in SOLVER_OPTIONS if name in SOLVERS]
FALLBACK = AVAILABLE[0] if AVAILABLE else None
needs_solver = pytest.mark.skipif(not AVAILABLE, reason="no bezier or fabrik solver registered")


def rotate_base(joints, target, *, obstacles=(), link_radius=0.0, angle=-0.8):
    """A stand-in solver that ignores obstacles: the straight arm turned at its base."""
    problem = make_problem(joints, target, obstacles, link_radius)
    pose = joint_positions([angle, 0, 0, 0, 0], problem.lengths, base=problem.base)
    far = problem.distance > problem.total
    return finish(problem, pose, solver="rotate-base", iterations=1, tol=10.0, unreachable=far)


@needs_solver
@pytest.mark.parametrize("solver", AVAILABLE)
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


@needs_solver
def test_track_motion_re_solves_every_control_step():
    result = run_trial((4.0, 3.0), solver=FALLBACK, motion="track", **SOLVER_OPTIONS[FALLBACK])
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
