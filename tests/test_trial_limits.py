"""The harness reads joint limits from the MuJoCo model and gives them to the solver.

Trials (``sim.run_trial``), policies (``SolverPolicy``) and the commands' option check: a
named solver gets the model's ranges, the measured start pose is clipped into them, and a
target with no in-limit pose is reported with the solver's reason, never clamped by MuJoCo.
"""

from __future__ import annotations

import math

import gymnasium
import mujoco
import numpy as np
import pytest

import sim  # noqa: F401 (registers the env)
from bezier_ik import SOLVERS
from bezier_ik.scenes import PAPER_JOINTS
from bezier_ik.solvers import _REGISTRY
from sim.commands import UsageError, check_solver_options, solver_option
from sim.gym.policy import SolverPolicy
from sim.pipeline.limits import clip_pose, model_limits
from sim.pipeline.params import BASE_RANGE, JOINT_RANGE, LINK_RADIUS, joint_ranges
from sim.pipeline.setpoints import joint_angles, joint_positions
from sim.pipeline.trial import arm_for, run_trial
from sim.sweeps.rows import trial_row

ARM5 = np.array([[-BASE_RANGE, BASE_RANGE]] + [[-JOINT_RANGE, JOINT_RANGE]] * 4)


class Recorder:
    """A stand-in solver: the exact solver, recording the ``joint_limits`` it was given."""

    def __init__(self) -> None:
        self.limits: list = []

    def __call__(self, joints, target, **options):
        self.limits.append(options.get("joint_limits", "absent"))
        return SOLVERS["bezier"](joints, target, **options)


@pytest.fixture
def recorder(monkeypatch):
    solver = Recorder()
    monkeypatch.setitem(_REGISTRY, "test-recorder", solver)
    return solver


def test_model_limits_are_the_arm_models_ranges_base_100_others_170_deg():
    model = arm_for(np.array(PAPER_JOINTS, float), LINK_RADIUS, 0).model
    np.testing.assert_allclose(model_limits(model), ARM5)


TWO_HINGES = """
<mujoco><compiler angle="radian"/><worldbody>
  <body><joint name="a" type="hinge" axis="0 1 0" range="-1 2" limited="true"/>
    <geom size="0.1"/>
    <body><joint name="b" type="hinge" axis="0 1 0" limited="false"/><geom size="0.1"/></body>
  </body></worldbody>
  <actuator><position joint="a" ctrlrange="-1.5 1.5" ctrllimited="true"/>
            <position joint="b" ctrllimited="false"/></actuator>
</mujoco>
"""


def test_model_limits_intersect_each_joint_range_with_its_actuators_ctrlrange():
    limits = model_limits(mujoco.MjModel.from_xml_string(TWO_HINGES))
    np.testing.assert_allclose(limits, [[-1.0, 1.5], [-math.pi, math.pi]])
    disjoint = TWO_HINGES.replace('ctrlrange="-1.5 1.5"', 'ctrlrange="2.5 3"')
    with pytest.raises(ValueError, match="overlap, got joint 1 "):
        model_limits(mujoco.MjModel.from_xml_string(disjoint))


def test_clip_pose_clips_only_the_angles_outside_and_keeps_base_and_lengths():
    limits = np.array([[-1.0, 1.0], [-0.5, 0.5], [-2.0, 2.0]])
    inside = joint_positions([0.3, -0.2, 1.0], [1.0, 2.0, 0.5], base=(1.0, 2.0))
    np.testing.assert_array_equal(clip_pose(inside, limits), inside)
    outside = joint_positions([1.2, -0.7, 1.0], [1.0, 2.0, 0.5], base=(1.0, 2.0))
    clipped = clip_pose(outside, limits)
    np.testing.assert_allclose(joint_angles(clipped), [1.0, -0.5, 1.0], atol=1e-12)
    np.testing.assert_allclose(np.hypot(*np.diff(clipped, axis=0).T), [1.0, 2.0, 0.5])
    np.testing.assert_array_equal(clipped[0], [1.0, 2.0])
    np.testing.assert_array_equal(clip_pose(outside, None), outside)


def test_run_trial_gives_a_named_solver_the_models_limits_at_every_solve(recorder):
    result = run_trial((3.0, 2.0), solver="test-recorder", motion="track")
    assert result.ik_solves == len(recorder.limits) > 50
    for given in recorder.limits:
        np.testing.assert_allclose(given, ARM5)


def test_run_trial_limits_none_a_callable_and_pairs_of_your_own(recorder):
    run_trial((3.0, 2.0), solver="test-recorder", joint_limits=None, motion="step")
    assert recorder.limits[-1] == "absent"
    run_trial((3.0, 2.0), solver=recorder, motion="step")  # a callable: none by default
    assert recorder.limits[-1] == "absent"
    run_trial((3.0, 2.0), solver=recorder, joint_limits="model", motion="step")
    np.testing.assert_allclose(recorder.limits[-1], ARM5)
    own = [(-1.0, 1.0)] * 5
    run_trial((3.0, 2.0), solver="test-recorder", joint_limits=own, motion="step")
    np.testing.assert_allclose(recorder.limits[-1], own)


def test_a_target_with_no_in_limit_pose_is_no_valid_pose_with_the_solvers_reason():
    # Within +-1 rad on every joint the arm cannot fold back to (0.3, 0.1).
    result = run_trial((0.3, 0.1), joint_limits=[(-1.0, 1.0)] * 5)
    assert result.ik.status.value == "blocked"
    assert result.outcome == "no_valid_pose"
    assert "joint limits" in result.ik.info["reason"]
    row = trial_row(result)
    assert row["outcome"] == "no_valid_pose" and "joint limits" in row["ik_reason"]
    assert result.out_of_range == ()  # nothing was sent for MuJoCo to clamp


def test_a_trial_given_the_models_limits_sends_no_setpoint_mujoco_would_clamp():
    # CCD's pose for this target bends joint 5 to -172.6 deg (range +-170) without limits.
    target = (1.5375, 1.9589)
    unlimited = run_trial(target, solver="ccd", joint_limits=None)  # what the harness did
    assert unlimited.out_of_range == (4,) and unlimited.outcome == "out_of_range"
    limited = run_trial(target, solver="ccd")
    assert limited.out_of_range == () and limited.outcome == "success"
    assert np.all(np.abs(limited.setpoints) <= ARM5[:, 1] + 1e-9)
    assert np.all(np.abs(limited.qpos) <= ARM5[:, 1] + 1e-3)


def test_bad_joint_limits_of_a_trial_get_a_clear_error():
    with pytest.raises(ValueError, match="'auto', 'model', None or one"):
        run_trial((3.0, 2.0), joint_limits="modle")
    with pytest.raises(ValueError, match="one \\(low, high\\) pair per link"):
        run_trial((3.0, 2.0), joint_limits=[-1.0, 1.0] * 5)
    with pytest.raises(ValueError, match="5 \\(low, high\\) pairs"):
        run_trial((3.0, 2.0), joint_limits=[(-1.0, 1.0)] * 4)
    bent = joint_positions([0.0, 0.0, 1.5, 0.0, 0.0], np.ones(5))
    with pytest.raises(ValueError, match="start pose within its limits"):
        run_trial((3.0, 2.0), joints=bent, joint_limits=[(-1.0, 1.0)] * 5)


def info_for(chain, target):
    return {
        "chain": np.asarray(chain, float), "target": np.asarray(target, float),
        "obstacles": (), "link_radius": LINK_RADIUS, "floor_height": -0.1,
    }  # fmt: skip


def test_solver_policy_passes_the_env_models_limits_and_clips_the_measured_pose(recorder):
    env = gymnasium.make("sim:BezierIK/PlanarArmReach-v0")
    policy = SolverPolicy("test-recorder", "track", env=env)
    # Joint 2 measured a hair past its 170 deg end, as a servo holding it there reads.
    chain = joint_positions([0.0, JOINT_RANGE + 1e-3, 0.0, 0.0, 0.0], np.ones(5))
    action = policy(None, info_for(chain, (1.0, 2.0)))
    np.testing.assert_allclose(recorder.limits[-1], model_limits(env.unwrapped.model))
    assert policy.result.reached
    assert np.all(np.abs(action[1:]) <= JOINT_RANGE + 1e-6)
    env.close()


def test_solver_policy_without_env_uses_the_harness_ranges_and_none_turns_them_off(recorder):
    SolverPolicy("test-recorder")(None, info_for(PAPER_JOINTS, (3.0, 2.0)))
    np.testing.assert_allclose(recorder.limits[-1], joint_ranges(5))
    SolverPolicy("test-recorder", joint_limits=None)(None, info_for(PAPER_JOINTS, (3.0, 2.0)))
    assert recorder.limits[-1] == "absent"
    with pytest.raises(ValueError, match="'model', None or"):
        SolverPolicy("test-recorder", joint_limits="everything")


def test_option_check_uses_the_commands_chain_so_per_link_limits_pass():
    five = [[-1.0, 1.0]] * 5
    assert check_solver_options("bezier", [("joint_limits", five)])["joint_limits"] == five
    with pytest.raises(UsageError, match="5 \\(low, high\\) pairs"):
        check_solver_options("bezier", [("joint_limits", [[-1.0, 1.0]] * 2)])
    assert check_solver_options("bezier", [("joint_limits", "model")], trial=True)
    with pytest.raises(UsageError):
        check_solver_options("bezier", [("joint_limits", "model")])  # not a trial: no model
    three = [(0.0, 0.0), (0.0, 1.0), (0.0, 2.0), (0.0, 3.0)]
    assert check_solver_options("fabrik", [("joint_limits", five[:3])], joints=three)


def test_option_values_in_brackets_are_read_as_json_lists():
    assert solver_option("joint_limits=[[-1, 1], [-2, 2.5]]") == (
        "joint_limits", [[-1, 1], [-2, 2.5]]
    )
    with pytest.raises(Exception, match="JSON list"):
        solver_option("joint_limits=[[-1, 1]")
