"""The external baselines (mink, ikpy): the solver contract, the arm's joint ranges, the harness.

Few targets and small budgets keep this file fast; the bench measures the rest.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys

import mujoco
import numpy as np
import pytest

import sim
from bezier_ik import BezierIKError, Capsule, Status
from bezier_ik.chain import link_lengths, relative_angles
from bezier_ik.problem import make_problem
from bezier_ik.scenes import PAPER_JOINTS
from sim import external
from sim.cli import main
from sim.commands import bench as bench_command
from sim.commands import compare as compare_command
from sim.external.common import as_limits, verdict
from sim.pipeline.params import to_world
from sim.pipeline.scene import load_arm5
from sim.studies import bench
from sim.studies.compare import SCENARIOS, run_comparison

TOL = 1e-6
ARM5_RANGES = load_arm5().jnt_range.copy()
EASY = [(2.0, 2.0), (3.0, 1.0), (-2.5, 3.0), (4.0, -1.0)]
BEYOND_BASE_RANGE = (2.45, -4.24)
"""0.98 chain lengths away, 150 deg clockwise from straight up: an almost straight arm needs
the base at about -150 deg; from the base's limit (-100 deg) the other four links cannot reach."""

installed = {name: importlib.util.find_spec(name) is not None for name in external.EXTERNAL}
BASELINES = [
    pytest.param(name, marks=pytest.mark.skipif(not ok, reason=f"{name} is not installed"))
    for name, ok in installed.items()
]
# Budgets that reach the easy targets with room to spare (mink: ~10 steps; ikpy: ~150 calls).
FAST = {"mink": {"max_iter": 100}, "ikpy": {}}


def solve(name, target, joints=PAPER_JOINTS, **options):
    return external.get_solver(name)(joints, target, **{**FAST[name], **options})


def mujoco_tip(angles):
    """Where MuJoCo's shipped arm puts its tip site for these joint angles (world x, z)."""
    model = load_arm5()
    data = mujoco.MjData(model)
    data.qpos[:] = angles
    mujoco.mj_kinematics(model, data)
    x, _, z = data.site("tip").xpos
    return np.array([x, z])


def within(angles, ranges):
    return bool(np.all(angles >= ranges[:, 0] - 1e-9) and np.all(angles <= ranges[:, 1] + 1e-9))


@pytest.mark.parametrize("name", BASELINES)
def test_each_baseline_reaches_easy_targets_where_mujoco_puts_the_tip(name):
    for target in EASY:
        result = solve(name, target)
        assert result.status is Status.REACHED, (target, result.status, result.error)
        assert result.reached and result.solver == name
        assert result.error <= TOL and result.link_error <= 1e-12
        np.testing.assert_array_equal(result.joints[0], PAPER_JOINTS[0])
        angles = sim.joint_angles(result.joints)
        # The pose means the same thing in MuJoCo: the shipped arm at these angles is on target.
        np.testing.assert_allclose(mujoco_tip(angles), target, atol=10 * TOL)
        assert within(angles, ARM5_RANGES)
        assert result.iterations >= 1 and result.info["within_limits"]


@pytest.mark.parametrize("name", BASELINES)
def test_a_target_that_needs_the_base_beyond_its_range_is_not_reached_out_of_range(name):
    limited = solve(name, BEYOND_BASE_RANGE)
    assert limited.status is Status.NOT_CONVERGED
    angles = sim.joint_angles(limited.joints)
    assert within(angles, ARM5_RANGES)
    assert math.isclose(abs(angles[0]), ARM5_RANGES[0, 1], abs_tol=1e-3)  # pressed to its limit
    # The target is reachable without the limits: the ranges, not the solver, stop it.
    free = solve(name, BEYOND_BASE_RANGE, joint_limits=None)
    assert free.status is Status.REACHED
    assert abs(sim.joint_angles(free.joints)[0]) > ARM5_RANGES[0, 1] + 0.1
    # Solving without limits left the cached model of the arm as it was.
    assert solve(name, BEYOND_BASE_RANGE).status is Status.NOT_CONVERGED


@pytest.mark.parametrize("name", BASELINES)
def test_explicit_joint_limits_bound_every_angle(name):
    sixty = [(-math.pi / 3, math.pi / 3)] * 5
    result = solve(name, (2.0, 2.0), joint_limits=sixty)
    assert result.status is Status.REACHED
    assert within(sim.joint_angles(result.joints), np.array(sixty))


def test_a_pose_outside_the_limits_is_not_reached_even_on_target():
    problem = make_problem(PAPER_JOINTS, (0.0, 5.0))
    straight = np.zeros(5)
    limits = ((0.1, 1.0),) + ((-1.0, 1.0),) * 4  # the straight pose breaks joint 1's range
    result = verdict(problem, straight, limits, solver="test", iterations=1, tol=TOL, info={})
    assert result.error <= TOL and result.status is Status.NOT_CONVERGED
    assert result.info["within_limits"] is False
    assert verdict(problem, straight, None, solver="t", iterations=1, tol=TOL, info={}).reached


@pytest.mark.skipif(not installed["mink"], reason="mink is not installed")
def test_mink_keeps_joints_inside_their_ranges_beyond_the_qp_tolerance():
    # Unclipped, daqp's 1e-6 primal tolerance left this pose 1.9e-7 rad past a range.
    result = solve("mink", (0.3432478057084485, -1.976051340378242), lm_damping=0.0)
    assert result.error <= 1e-6 and result.info["within_limits"]
    assert within(sim.joint_angles(result.joints), ARM5_RANGES)
    # The pose reaches; it also folds a link across another, which REACHED does not allow.
    assert result.status is Status.BLOCKED and "self-collision" in result.info["reason"]


@pytest.mark.skipif(not installed["mink"], reason="mink is not installed")
@pytest.mark.parametrize("failure", ["no solution", "non-finite step"])
def test_a_failed_qp_ends_the_mink_solve_as_not_converged(monkeypatch, failure):
    import mink

    def broken(*args, **kwargs):
        if failure == "no solution":
            raise mink.NoSolutionFound("daqp")
        return np.full(5, np.nan)

    monkeypatch.setattr(mink, "solve_ik", broken)
    result = solve("mink", (2.0, 2.0))
    assert result.status is Status.NOT_CONVERGED and result.info["qp_failed"]
    np.testing.assert_allclose(result.joints, PAPER_JOINTS, atol=1e-12)  # the start, not NaN


@pytest.mark.skipif(not installed["mink"], reason="mink is not installed")
def test_mink_holds_a_joint_whose_range_is_a_single_angle():
    ranges = [tuple(r) for r in ARM5_RANGES[:4]] + [(0.0, 0.0)]
    result = solve("mink", (2.0, 2.0), joint_limits=ranges)
    assert result.status is Status.REACHED and "qp_failed" not in result.info
    assert abs(sim.joint_angles(result.joints)[4]) <= 1e-9


def test_default_limits_are_the_models_joint_ranges():
    problem = make_problem(PAPER_JOINTS, (1.0, 1.0))
    np.testing.assert_array_equal(as_limits("mink", "model", problem), ARM5_RANGES)
    assert ARM5_RANGES[0, 1] == pytest.approx(math.radians(100), abs=1e-6)
    other = make_problem([(0, 0), (0, 2), (0, 3)], (1.0, 1.0))
    assert len(as_limits("ikpy", "model", other)) == 2


@pytest.mark.parametrize("name", BASELINES)
def test_unreachable_targets_are_reported_unreachable_near_full_stretch(name):
    far = (3.0, 5.0)  # 5.83 from the base: 0.83 beyond the chain, within the base's range
    result = solve(name, far)
    assert result.status is Status.UNREACHABLE and not result.reached
    assert result.error == pytest.approx(math.dist((0, 0), far) - 5.0, abs=0.02)
    # Inside the inner disc of a dominant-link chain (3 + 1: no point closer than 2).
    inner = solve(name, (0.5, 0.5), joints=[(0, 0), (0, 3), (0, 4)])
    assert inner.status is Status.UNREACHABLE


@pytest.mark.parametrize("name", BASELINES)
def test_a_budget_that_runs_out_is_not_converged(name):
    result = solve(name, (2.0, 2.0), max_iter=1)
    assert result.status is Status.NOT_CONVERGED and result.error > TOL


@pytest.mark.parametrize("name", BASELINES)
def test_a_reaching_pose_that_collides_is_blocked(name):
    free = solve(name, (2.0, 2.0))
    middle = (free.joints[2] + free.joints[3]) / 2.0
    blocked = solve(name, (2.0, 2.0), obstacles=[Capsule(middle, middle, 0.1)], link_radius=0.05)
    assert blocked.status is Status.BLOCKED and blocked.clearance < 0
    np.testing.assert_allclose(blocked.joints, free.joints)  # obstacles are not seen


@pytest.mark.parametrize("name", BASELINES)
def test_a_chain_other_than_the_shipped_arm_is_solved_on_its_own_model(name):
    joints = [(1.0, 0.5), (1.0, 2.5), (1.0, 3.5), (1.0, 4.0)]
    result = solve(name, (2.5, 2.0), joints=joints)
    assert result.status is Status.REACHED
    np.testing.assert_allclose(link_lengths(result.joints), [2.0, 1.0, 0.5], atol=1e-12)
    np.testing.assert_array_equal(result.joints[0], joints[0])


@pytest.mark.parametrize("name", BASELINES)
def test_a_start_pose_outside_the_limits_is_clipped_and_said_so(name):
    bent = sim.joint_positions([math.radians(150), 0.0, 0.0, 0.0, 0.0], [1.0] * 5)
    result = solve(name, (2.0, 2.0), joints=bent)
    assert result.info["start_clipped"] is True
    assert within(relative_angles(result.joints), ARM5_RANGES)
    assert solve(name, (2.0, 2.0)).info["start_clipped"] is False


BAD = [
    ({"target": (math.nan, 1.0)}, "target"),
    ({"joints": [(0.0, 0.0)]}, "joints"),
    ({"link_radius": -1.0}, "link_radius"),
    ({"no_such_option": 1}, "no_such_option"),
    ({"max_iter": 0}, "max_iter"),
    ({"tol": -1.0}, "tol"),
    ({"joint_limits": [(-1.0, 1.0)] * 4}, "5 .low, high. pairs"),
    ({"joint_limits": [(1.0, -1.0)] * 5}, r"joint_limits\[0\]"),
    ({"joint_limits": [(-1.0, 1.0)] * 4 + [(math.nan, 1.0)]}, r"joint_limits\[4\]"),
    ({"joint_limits": [(-4.0, 1.0)] * 5}, "-pi <= low"),
    ({"joint_limits": "urdf"}, "'model', None"),
]


@pytest.mark.parametrize("name", BASELINES)
@pytest.mark.parametrize(("bad", "message"), BAD)
def test_bad_input_raises_a_bezier_ik_error_that_says_what(name, bad, message):
    args = {"joints": PAPER_JOINTS, "target": (2.0, 2.0), **bad}
    with pytest.raises(BezierIKError, match=message):
        external.get_solver(name)(args.pop("joints"), args.pop("target"), **args)


@pytest.mark.skipif(not installed["mink"], reason="mink is not installed")
def test_mink_rejects_a_qp_backend_that_is_not_installed_listing_those_that_are():
    with pytest.raises(BezierIKError, match="daqp"):
        solve("mink", (2.0, 2.0), qp_solver="no-such-backend")


def test_an_unknown_name_lists_every_solver():
    with pytest.raises(BezierIKError, match="mink") as info:
        external.get_solver("no-such-solver")
    assert "fabrik" in str(info.value)


def test_the_plane_maps_to_the_world_x_z_plane():
    # The mapping mink's target goes through: paper (x, y) is world (x, 0, y).
    np.testing.assert_array_equal(to_world((2.0, -3.0)), [2.0, 0.0, -3.0])


@pytest.mark.skipif(not all(installed.values()), reason="mink or ikpy is not installed")
def test_bench_lists_both_baselines_by_default_on_every_set(tiny_sweeps):
    report = bench.run_bench(n=1, quick=True, progress=False)
    rows = {(r["solver"], r["set"]) for r in report["rows"]}
    for name in external.EXTERNAL:
        assert {(name, s) for s in bench.BENCH_SETS} <= rows
        assert any(r["solver"] == name for r in report["moving"]["rows"])
        assert any(r["solver"] == name for r in report["limits"]["rows"])
    assert not report["skipped"] and not report["errors"]
    assert "joint ranges" in report["settings"]["solver_options"]


@pytest.mark.parametrize("command", [bench_command, compare_command])
def test_the_bench_and_compare_commands_take_the_baselines_by_name(command):
    parser = argparse.ArgumentParser()
    command.add_arguments(parser)
    assert parser.parse_args(["--solvers", "bezier,mink,ikpy"]).solvers == [
        "bezier",
        "mink",
        "ikpy",
    ]


@pytest.mark.skipif(not all(installed.values()), reason="mink or ikpy is not installed")
def test_compare_runs_both_baselines_as_policies_on_the_same_episodes():
    comparison = run_comparison(
        ["mink", "ikpy", "no-such-solver"], episodes=1, max_steps=30, progress=False
    )
    assert set(comparison.skipped) == {"no-such-solver"}
    assert {(s.solver, s.scenario) for s in comparison.summaries} == {
        (n, s) for n in external.EXTERNAL for s in SCENARIOS
    }
    for r in comparison.results:
        assert r.solves >= 1 and r.status in {s.value for s in Status}
        assert r.out_of_range == 0  # the solvers kept the arm's ranges: no setpoint was clamped


@pytest.fixture
def without_mink(monkeypatch):
    """mink as if it were not installed: importing it fails."""
    monkeypatch.setitem(sys.modules, "mink", None)
    monkeypatch.delitem(sys.modules, "sim.external.mink_ik", raising=False)


def test_bench_with_only_missing_baselines_is_a_usage_error(monkeypatch, tmp_path, capsys):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda n, *a: None if n == "mink" else real(n))
    assert main(["bench", "--solvers", "mink", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert "--solvers" in err and "'baselines'" in err and "\n" not in err
    assert not (tmp_path / "out").exists()


def test_a_missing_baseline_is_skipped_with_a_one_line_reason(without_mink, tiny_sweeps):
    solver, why = external.find("mink")
    assert solver is None and "bezier-ik[baselines]" in why and "\n" not in why
    report = bench.run_bench(["fabrik", "mink"], n=1, quick=True, progress=False)
    assert report["skipped"] == {"mink": why}
    assert {r["solver"] for r in report["rows"]} == {"fabrik"}
    comparison = run_comparison(["fabrik", "mink"], episodes=1, max_steps=5, progress=False)
    assert comparison.skipped == {"mink": why}
    with pytest.raises(ImportError, match=r"bezier-ik\[baselines\]"):
        sim.SolverPolicy("mink")
