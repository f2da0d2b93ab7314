"""The bench's in-limit section and self-crossing shares: measured from the poses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import SOLVERS, relative_angles
from bezier_ik.chain import forward_kinematics
from bezier_ik.problem import finish, make_problem
from bezier_ik.scenes import PAPER_JOINTS
from sim.pipeline.params import BASE_RANGE, JOINT_RANGE
from sim.problems import limit_targets, stream
from sim.reports.bench_moving import limits_section
from sim.studies import bench
from sim.studies.bench_limits import limit_sets, run_limits_bench

ARM5 = limit_sets()["arm5"]


def test_in_limit_targets_are_tips_of_in_limit_angles_and_prefix_stable():
    limits = limit_sets()["sixty"]
    targets, angles = limit_targets(stream(0, "t"), 50, limits)
    assert np.all(np.abs(angles) <= math.radians(60.0))
    for target, row in zip(targets, angles, strict=True):
        np.testing.assert_allclose(forward_kinematics((0, 0), np.ones(5), row)[-1], target)
    first, _ = limit_targets(stream(0, "t"), 7, limits)
    np.testing.assert_array_equal(first, targets[:7])
    with pytest.raises(ValueError, match="5 \\(low, high\\) pairs"):
        limit_targets(stream(0, "t"), 3, limits[:4])


def test_the_arm5_set_uses_the_arm_models_ranges():
    np.testing.assert_allclose(ARM5[0], [-BASE_RANGE, BASE_RANGE])
    np.testing.assert_allclose(ARM5[1:], [[-JOINT_RANGE, JOINT_RANGE]] * 4)
    np.testing.assert_allclose(np.degrees(limit_sets()["sixty"]), [[-60, 60]] * 5)


def test_bezier_reaches_nearly_every_in_limit_target_within_the_limits():
    data = run_limits_bench({"bezier": SOLVERS["bezier"]}, 100, tol=bench.BENCH_TOL)
    rows = {r["set"]: r for r in data["rows"]}
    assert rows["arm5"]["success"] >= 0.99 and rows["sixty"]["success"] >= 0.98
    assert rows["arm5"]["false_reached"] == rows["sixty"]["false_reached"] == 0.0


def test_a_solver_that_ignores_the_limits_is_counted_false_reached_not_success():
    def ignores(joints, target, *, joint_limits=None, **options):
        return SOLVERS["fabrik"](joints, target, **options)  # limits dropped

    data = run_limits_bench({"ignores": ignores}, 60, tol=bench.BENCH_TOL)
    sixty = next(r for r in data["rows"] if r["set"] == "sixty")
    assert sixty["reached"] == 1.0  # it says REACHED every time ...
    assert sixty["false_reached"] > 0.1 and sixty["success"] < 0.9  # ... but leaves the limits
    assert sixty["success"] + sixty["false_reached"] == pytest.approx(1.0)
    assert sixty["excess_max_deg"] > 1.0


def test_limits_are_given_to_the_solver_as_one_pair_per_link():
    seen = []

    def records(joints, target, **options):
        seen.append(options["joint_limits"])
        return SOLVERS["bezier"](joints, target, **options)

    run_limits_bench({"records": records}, 2, tol=bench.BENCH_TOL)
    np.testing.assert_allclose(seen[0], ARM5)
    np.testing.assert_allclose(seen[-1], np.radians([[-60, 60]] * 5))


def test_a_solver_that_raises_on_limits_is_a_failure_with_the_error_kept():
    def refuses(joints, target, **options):
        raise ValueError("planted: no joint_limits here")

    errors: dict[str, str] = {}
    data = run_limits_bench({"refuses": refuses}, 3, tol=bench.BENCH_TOL, errors=errors)
    assert all(r["success"] == 0.0 and r["raised"] == 3 for r in data["rows"])
    assert "planted" in errors["refuses / limits arm5"]
    text = "\n".join(limits_section(data, []))
    assert "| refuses | arm5 | 3 | 0 % |" in text and "| raised 3 |" in text


def _crossing(joints, target, *, obstacles=(), link_radius=0.0, **options):
    """REACHED with an exact pose that crosses itself (links 1 and 4 meet), whatever the target:
    only the tip is placed on it, every link keeps its length."""
    problem = make_problem(joints, target, obstacles, link_radius)
    exact = SOLVERS["bezier"](joints, target)
    pose = np.array(exact.joints)
    folded = forward_kinematics(problem.base, problem.lengths, [0.2, 2.6, 2.6, 2.6, 0.0])
    crossed = relative_angles(folded)[:4].tolist()
    candidate = forward_kinematics(problem.base, problem.lengths, [*crossed, 0.0])
    if math.dist(candidate[-1], target) < 1e-12:  # never: keep the exact pose otherwise
        pose = candidate
    return finish(problem, pose, solver="crossing", iterations=1, tol=1e-9)


def test_self_crossing_and_touching_are_shares_of_the_successful_poses(monkeypatch):
    from bezier_ik.solvers import _REGISTRY  # noqa: PLC0415

    crossed = forward_kinematics((0, 0), np.ones(5), [0.0, 2.7, 2.7, 2.7, 0.5])

    def crosses(joints, target, *, obstacles=(), link_radius=0.0, **options):
        problem = make_problem(joints, crossed[-1], obstacles, link_radius)
        return finish(problem, crossed, solver="crosses", iterations=1, tol=1e-9)

    monkeypatch.setitem(_REGISTRY, "crosses", crosses)
    monkeypatch.setattr(bench, "bench_sets", lambda seed, n: {
        "random": [bench.Case("random", PAPER_JOINTS, crossed[-1]) for _ in range(n)]})  # fmt: skip
    report = bench.run_bench(["crosses", "bezier"], n=4, moving=False, limits=False,
                             batch=False, progress=False)  # fmt: skip
    rows = {r["solver"]: r for r in report["rows"]}
    assert rows["crosses"]["success"] == 1.0
    assert rows["crosses"]["self_crossing"] == 1.0 and rows["crosses"]["self_touching"] == 1.0
    assert rows["bezier"]["success"] == 1.0 and rows["bezier"]["self_crossing"] == 0.0
