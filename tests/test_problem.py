"""The shared solver boundary: validation, options, and the honest status rule of ``finish``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import Capsule, Floor, InvalidObstacleError, InvalidOptionError, Status, solve
from bezier_ik.chain import stretched_pose
from bezier_ik.obstacles import clearance
from bezier_ik.problem import finish, make_problem, option, unknown_options
from bezier_ik.scenes import PAPER_JOINTS
from bezier_ik.self_collision import self_clearance


def test_make_problem_measures_the_chain():
    problem = make_problem([(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 5.0)], (3.0, 4.0))
    np.testing.assert_array_equal(problem.lengths, [3.0, 1.0, 1.0])
    assert problem.total == 5.0 and problem.r_min == 1.0
    assert problem.distance == 5.0 and problem.n_links == 3
    np.testing.assert_array_equal(problem.base, (0.0, 0.0))


def test_make_problem_keeps_read_only_copies():
    joints, target = np.array(PAPER_JOINTS), np.array([3.0, 2.0])
    problem = make_problem(joints, target)
    joints[1, 0] = 7.0
    target[0] = 7.0
    assert problem.joints[1, 0] == 0.0 and problem.target[0] == 3.0
    for array in (problem.joints, problem.target, problem.lengths):
        assert not array.flags.writeable


def test_make_problem_validates_obstacles_and_link_radius():
    problem = make_problem(PAPER_JOINTS, (3.0, 2.0), [Capsule.disc((1, 1), 0.1), Floor()], 0.05)
    assert len(problem.obstacles) == 2 and problem.link_radius == 0.05
    assert make_problem(PAPER_JOINTS, (3.0, 2.0), None).obstacles == ()


@pytest.mark.parametrize("bad", [True, -0.1, math.nan, math.inf, "thick", None])
def test_every_entry_point_refuses_the_same_bad_link_radius_the_same_way(bad):
    pose = np.array(PAPER_JOINTS, dtype=float)
    calls = (
        lambda: make_problem(PAPER_JOINTS, (3.0, 2.0), (), bad),
        lambda: clearance(pose, [Floor()], bad),
        lambda: self_clearance(pose, bad),
    )
    for call in calls:
        with pytest.raises(InvalidObstacleError, match="link_radius: expected a finite number"):
            call()


def test_unknown_options_name_the_option_and_list_the_valid_ones():
    with pytest.raises(InvalidOptionError) as info:
        unknown_options("demo", {"tolerance": 1.0}, ("tol", "max_iter"))
    assert info.value.name == "tolerance" and info.value.value == 1.0
    message = str(info.value)
    assert "demo" in message and "'tolerance'" in message and "max_iter, tol" in message
    unknown_options("demo", {"tol": 1.0}, ("tol",))  # known: no error


@pytest.mark.parametrize(
    ("value", "kind", "bounds"),
    [
        (True, int, {}),
        (False, float, {}),
        (1.5, int, {}),
        ("3", int, {}),
        ("x", float, {}),
        (None, float, {}),
        (math.nan, float, {}),
        (math.inf, float, {}),
        (0, int, {"low": 1}),
        (0.0, float, {"low": 0.0, "low_open": True}),
        (11.0, float, {"high": 10.0}),
    ],
)
def test_option_rejects_wrong_types_nan_and_out_of_range(value, kind, bounds):
    with pytest.raises(InvalidOptionError) as info:
        option("demo", "opt", value, kind, **bounds)
    assert info.value.name == "opt"
    assert "demo: opt expected" in str(info.value) and repr(value) in str(info.value)


def test_option_accepts_and_converts_good_values():
    assert option("demo", "n", np.int64(5), int, low=1) == 5
    assert option("demo", "x", 2, float) == 2.0 and isinstance(option("demo", "x", 2, float), float)
    assert option("demo", "x", 0.0, float, low=0.0) == 0.0


def _finish(target, joints=None, **kwargs):
    problem = make_problem(PAPER_JOINTS, target, kwargs.pop("obstacles", ()), 0.0)
    if joints is None:
        joints = np.array(PAPER_JOINTS)
    kwargs.setdefault("tol", 1e-9)
    return finish(problem, joints, solver="demo", iterations=3, **kwargs)


def test_finish_reaches_only_an_exact_converged_pose():
    assert _finish((0.0, 5.0)).status is Status.REACHED
    assert _finish((0.0, 5.0), converged=False).status is Status.NOT_CONVERGED
    assert _finish((0.0, 5.0 + 1e-6)).status is Status.NOT_CONVERGED
    stretched = np.array(PAPER_JOINTS) * [1.0, 1.0 + 1e-6]  # links drift, tip moves
    assert _finish(tuple(stretched[-1]), stretched).status is Status.NOT_CONVERGED


def test_finish_measures_error_and_link_drift_itself():
    result = _finish((0.3, 5.4))
    assert result.error == pytest.approx(0.5)
    assert result.link_error == 0.0 and result.iterations == 3 and result.solver == "demo"
    bent = np.array(PAPER_JOINTS)
    bent[-1] = (0.0, 4.5)
    assert _finish((0.0, 4.5), bent).link_error == pytest.approx(0.5)


def test_finish_blocks_colliding_poses_and_keeps_unreachable_first():
    disc = [Capsule.disc((0.0, 2.5), 0.2)]
    assert _finish((0.0, 5.0), obstacles=disc).status is Status.BLOCKED
    assert _finish((0.0, 5.0), obstacles=disc, unreachable=True).status is Status.UNREACHABLE
    assert _finish((0.0, 5.0), blocked=True).status is Status.BLOCKED
    far = [Capsule.disc((3.0, 2.5), 0.2)]
    assert _finish((0.0, 5.0), obstacles=far).status is Status.REACHED
    assert _finish((0.0, 5.0), obstacles=far, min_clearance=5.0).status is Status.BLOCKED


CROSSED = np.array([(0.0, 0.0), (2.0, 0.0), (1.5, 1.0), (1.0, -1.0)])  # links 0 and 2 cross
U_TURN = np.array([(0.0, 0.0), (2.0, 0.0), (2.0, 0.3), (0.0, 0.3)])  # links 0 and 2 apart by 0.3


def _finish_pose(pose: np.ndarray, link_radius: float = 0.0, **kwargs):
    problem = make_problem(pose, pose[-1], link_radius=link_radius, **kwargs)
    return finish(problem, pose.copy(), solver="demo", iterations=1, tol=1e-9)


def test_finish_blocks_a_reaching_pose_that_crosses_itself_and_says_why():
    result = _finish_pose(CROSSED)
    assert result.status is Status.BLOCKED
    assert result.self_clearance == 0.0 and math.isinf(result.clearance)
    assert "self-collision: links 0 and 2" in result.info["reason"]


def test_finish_blocks_overlapping_link_capsules_but_not_separated_ones():
    assert _finish_pose(U_TURN, 0.1).status is Status.REACHED
    assert _finish_pose(U_TURN, 0.1).self_clearance == pytest.approx(0.1)
    overlapping = _finish_pose(U_TURN, 0.16)
    assert overlapping.status is Status.BLOCKED
    assert overlapping.self_clearance == pytest.approx(-0.02)


def test_finish_keeps_unreachable_and_not_converged_before_self_collision():
    problem = make_problem(CROSSED, CROSSED[-1])
    unreachable = finish(problem, CROSSED, solver="x", iterations=0, tol=1e-9, unreachable=True)
    assert unreachable.status is Status.UNREACHABLE
    short = finish(problem, CROSSED, solver="x", iterations=0, tol=1e-9, converged=False)
    assert short.status is Status.NOT_CONVERGED


def test_the_measured_reason_replaces_a_stale_one_and_a_declared_block_keeps_its_own():
    problem = make_problem(CROSSED, CROSSED[-1])
    info = {"reason": "mine"}
    measured = finish(problem, CROSSED, solver="x", iterations=0, tol=1e-9, info=info)
    assert measured.status is Status.BLOCKED and "self-collision" in measured.info["reason"]
    declared = finish(problem, CROSSED, solver="x", iterations=0, tol=1e-9, info=info, blocked=True)
    assert declared.info["reason"] == "mine"


def test_finish_reports_infinite_clearance_without_obstacles():
    assert math.isinf(_finish((0.0, 5.0)).clearance)


def test_a_target_within_tolerance_beyond_reach_is_reached_by_the_stretched_arm():
    problem = make_problem(PAPER_JOINTS, (0.0, 5.0 + 1e-13))
    assert problem.distance > problem.total
    result = solve(PAPER_JOINTS, (0.0, 5.0 + 1e-13))
    assert result.status is Status.REACHED and result.error <= 1e-12 * 5.0
    np.testing.assert_allclose(
        result.joints, stretched_pose(np.zeros(2), np.ones(5), np.array([0.0, 1.0]))
    )


@pytest.mark.parametrize("name", ["tolerance", "maxiter", "obstacle", "radius"])
def test_solve_rejects_unknown_options_listing_the_valid_ones(name):
    with pytest.raises(InvalidOptionError, match=f"bezier: unknown option '{name}'; valid options"):
        solve(PAPER_JOINTS, (3.0, 2.0), **{name: 1})


@pytest.mark.parametrize(
    ("options", "name"),
    [
        ({"tol": 0.0}, "tol"),
        ({"tol": -1e-9}, "tol"),
        ({"tol": "tight"}, "tol"),
        ({"tol": math.nan}, "tol"),
        ({"max_iter": 0}, "max_iter"),
        ({"max_iter": 2.5}, "max_iter"),
        ({"max_iter": True}, "max_iter"),
        ({"max_iter": "100"}, "max_iter"),
        ({"side": "up"}, "side"),
        ({"side": 0}, "side"),
        ({"side": ["left"]}, "side"),
        ({"side": True}, "side"),
        ({"p1_along": math.nan}, "p1_along"),
        ({"p1_along": 1e6}, "p1_along"),
        ({"p1_along": "half"}, "p1_along"),
        ({"min_clearance": "x"}, "min_clearance"),
        ({"min_clearance": math.inf}, "min_clearance"),
        ({"curve": "cubic"}, "curve"),
        ({"curve": None}, "curve"),
        ({"curve": ["arc"]}, "curve"),
        ({"search": "no"}, "search"),
        ({"search": 2}, "search"),
    ],
)
def test_solve_rejects_bad_option_values_naming_expected_and_given(options, name):
    with pytest.raises(InvalidOptionError) as info:
        solve(PAPER_JOINTS, (3.0, 2.0), **options)
    assert isinstance(info.value, ValueError)
    assert info.value.name == name
    message = str(info.value)
    assert name in message and "expected" in message and "got" in message


def test_a_nan_clearance_is_never_reached(monkeypatch):
    # `gap < min_clearance` is False for NaN: the rule must ask for proof of a free pose.
    import bezier_ik.admissible as module

    problem = make_problem(PAPER_JOINTS, (0.0, 5.0), [Capsule.disc((3.0, 3.0), 0.1)])
    monkeypatch.setattr(module, "ClearanceFunction", lambda *args: lambda joints: math.nan)
    result = finish(problem, PAPER_JOINTS.copy(), solver="x", iterations=0, tol=1e-9)
    assert result.status is Status.BLOCKED


def test_negative_min_clearance_is_refused():
    with pytest.raises(InvalidOptionError, match="min_clearance"):
        solve(
            PAPER_JOINTS, (3.0, 2.0), obstacles=[Capsule.disc((3.0, 3.0), 0.1)], min_clearance=-1.0
        )
