"""``track`` motion among obstacles: certified steps, an honest stop, a certified detour.

Every accepted step of a track is a small joint change whose swept segment is certified clear;
the first step that is not stops tracking with its time and reason, and the arm finishes on a
certified path to the goal's pose (or holds, reported ``no_free_path``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import Capsule
from bezier_ik.problem import finish, make_problem
from bezier_ik.scenes import PAPER_OBSTACLE_SCENES
from sim.pipeline import track
from sim.pipeline.plan import JointPath
from sim.pipeline.setpoints import joint_positions
from sim.pipeline.trial import run_trial


def pointing(joints, target, *, obstacles=(), link_radius=0.0, **options):
    """A stand-in solver blind to obstacles: the straight arm pointing at the target."""
    problem = make_problem(joints, target, obstacles, link_radius)
    d = problem.target - problem.base
    pose = joint_positions([math.atan2(-d[0], d[1]), 0, 0, 0, 0], problem.lengths)
    return finish(problem, pose, solver="pointing", iterations=1, tol=10.0)


# The straight arm turning right from straight up sweeps its links through this disc.
SWEPT = Capsule.disc((2.5 * math.sin(0.3), 2.5 * math.cos(0.3)), 0.15)
GOAL = joint_positions([-0.6, 0, 0, 0, 0], np.ones(5))[-1]


@pytest.mark.parametrize("scene", PAPER_OBSTACLE_SCENES, ids=["fig10a", "fig10b"])
def test_track_among_the_paper_obstacles_reaches_without_touching_them(scene):
    result = run_trial(scene.target, obstacles=scene.obstacles, motion="track")
    assert not result.collided and result.contacts == ()
    assert result.outcome == "success", (result.outcome, result.plan_reason)
    assert result.reach_error <= 1e-5
    # The tip's straight line would drag the last links across the discs: tracking stopped.
    assert result.plan_reason.startswith("tracking stopped at t=")
    assert "finished along a certified path" in result.plan_reason
    assert result.path_certified > 0 and result.planned in (True, False)


def test_a_free_track_follows_the_line_to_the_goal_without_stopping():
    result = run_trial((3.0, 2.0), motion="track")
    assert result.plan_reason == "" and math.isnan(result.path_certified)
    assert result.ik_solves > 50 and result.outcome == "success"


def test_a_step_into_an_obstacle_is_refused_and_the_arm_finishes_around_it():
    result = run_trial(GOAL, obstacles=[SWEPT], solver=pointing, motion="track")
    assert "is not certified to keep" in result.plan_reason
    assert not result.collided and result.contacts == ()
    assert result.path_certified > 0 and result.planned  # the detour bends around the disc
    assert result.outcome == "success", (result.outcome, result.plan_reason)


def test_without_the_certificate_the_same_track_drags_a_link_through_the_disc(monkeypatch):
    # The check the test above relies on: tracking the blind solver's poses collides.
    monkeypatch.setattr(track.Track, "_refusal", lambda self, ik, angles: "")
    result = run_trial(GOAL, obstacles=[SWEPT], solver=pointing, motion="track")
    assert result.collided and result.outcome == "collided"


def test_with_no_certified_detour_the_arm_holds_and_the_trial_says_no_free_path(monkeypatch):
    def no_path(start, goal, checker, *, margin):
        return JointPath(np.array([start, goal]), -1.0, False, -1.0, reason="planted: no path")

    monkeypatch.setattr(track, "plan_path", no_path)
    result = run_trial(GOAL, obstacles=[SWEPT], solver=pointing, motion="track")
    assert "planted: no path" in result.plan_reason and result.plan_reason.endswith("held")
    assert result.outcome == "no_free_path"
    assert not result.collided and result.settled


def test_the_stop_time_and_target_are_recorded_where_tracking_stopped():
    result = run_trial(GOAL, obstacles=[SWEPT], solver=pointing, motion="track")
    t = float(result.plan_reason.split("t=")[1].split(" s")[0])
    assert 0.0 < t < result.motion_time
    # Up to the stop, the arm followed the line: the recorded angles move continuously.
    before = result.qpos[result.times < t]
    assert len(before) > 2 and np.abs(np.diff(before, axis=0)).max() < track.MAX_TRACK_STEP


# A random scene (``--scene random:60``, scene 26) where the target line passes the first disc
# by 0.12: tracking with a floor taken from each step's own ends crept up to it and touched.
CREEP_TARGET = (-4.178049815777933, 0.702485899864749)
CREEP_DISCS = (
    Capsule.disc((-2.285970149381045, 2.515140334513459), 0.1),
    Capsule.disc((-3.057921417357741, 2.333253742048543), 0.1),
)


def test_track_steps_keep_the_plan_margin_so_the_arm_cannot_creep_onto_a_disc():
    result = run_trial(CREEP_TARGET, obstacles=CREEP_DISCS, motion="track")
    assert not result.collided and result.outcome == "success", result.plan_reason
    assert "not certified to keep 0.01 " in result.plan_reason
