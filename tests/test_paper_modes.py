"""The paper's own algorithm (``bezier-paper-linear`` / ``bezier-paper-binary``), reproduced.

Faithful includes where the paper falls short: its critical-zone target (2, 2) misses unless P1
is shifted by -0.2, as the paper itself does. Linear-mode solves cost ~50 ms each, so each
target is solved once per mode (module fixtures) and the other tests use the binary mode.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import SOLVERS, Status
from bezier_ik.chain import link_lengths
from bezier_ik.curves import quadratic_bezier
from bezier_ik.errors import BezierIKError, InvalidOptionError
from bezier_ik.paper import PAPER_BINARY, PAPER_LINEAR, solve_paper_binary, solve_paper_linear
from bezier_ik.scenes import PAPER_JOINTS, PAPER_TARGETS

MODES = ("bezier-paper-linear", "bezier-paper-binary")
CRITICAL = (2.0, 2.0)
SAFE = [tuple(t) for t in PAPER_TARGETS.tolist() if tuple(t) != CRITICAL]


@pytest.fixture(scope="module")
def paper_results():
    """Every mode on every paper target, with the paper's n and k (the defaults)."""
    return {
        (mode, tuple(t)): SOLVERS[mode](PAPER_JOINTS, t)
        for mode in MODES
        for t in PAPER_TARGETS.tolist()
    }


def test_the_papers_settings_are_the_defaults():
    assert PAPER_LINEAR == {"n": 4101, "k": 800}
    assert PAPER_BINARY == {"n": 5001, "k": 900}
    assert SOLVERS["bezier-paper-linear"] is solve_paper_linear
    assert SOLVERS["bezier-paper-binary"] is solve_paper_binary
    result = solve_paper_binary(PAPER_JOINTS, (3.0, 2.0))
    assert (result.info["n"], result.info["k"], result.info["search"]) == (5001, 900, "binary")


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("target", SAFE, ids=str)
def test_safe_zone_targets_reach_within_the_papers_accuracy(paper_results, mode, target):
    result = paper_results[mode, target]
    assert result.status is Status.REACHED
    assert result.error < 5e-3
    assert result.solver == mode
    np.testing.assert_array_equal(result.joints[0], PAPER_JOINTS[0])


@pytest.mark.parametrize("mode", MODES)
def test_the_critical_zone_target_falls_short_as_in_the_paper(paper_results, mode):
    result = paper_results[mode, CRITICAL]
    assert result.error > 1e-2
    assert result.status is not Status.REACHED


@pytest.mark.parametrize("mode", MODES)
def test_the_papers_shift_of_p1_repairs_the_critical_zone_target(mode):
    result = SOLVERS[mode](PAPER_JOINTS, CRITICAL, p1_shift=-0.2)
    assert result.error < 5e-3
    assert result.status is Status.REACHED
    assert result.info["p1"][0] == pytest.approx(PAPER_JOINTS[-1, 0] - 0.2)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("target", SAFE, ids=str)
def test_error_is_the_last_link_mismatch_and_the_last_link_is_exact(paper_results, mode, target):
    result = paper_results[mode, target]
    if result.curve == "straight":
        pytest.skip("on the outer boundary the pose is the straight arm")
    assert result.error == pytest.approx(abs(result.info["last_link_mismatch"]), abs=1e-12)
    last = float(np.hypot(*(result.joints[-1] - result.joints[-2])))
    assert last == pytest.approx(1.0, abs=1e-12)
    tip_to_target = float(np.hypot(*(result.joints[-1] - np.asarray(target))))
    assert tip_to_target == pytest.approx(result.error, abs=1e-12)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("target", [(4.0, 0.0), (3.0, 2.0), (2.0, 4.0)], ids=str)
def test_interior_joints_are_curve_samples_off_by_less_than_one_sample_spacing(
    paper_results, mode, target
):
    result = paper_results[mode, target]
    n = result.info["n"]
    samples = quadratic_bezier(result.control_points, np.linspace(0.0, 1.0, n))
    spacing = float(np.max(np.hypot(*np.diff(samples, axis=0).T)))
    # Every interior joint is one of the curve's samples (snapped, not exact).
    for joint in result.joints[1:-1]:
        assert float(np.min(np.hypot(*(samples - joint).T))) <= 1e-12
    drift = np.abs(link_lengths(result.joints) - 1.0)
    assert result.link_error == pytest.approx(float(drift.max()), abs=1e-15)
    assert 0.0 < result.link_error < spacing


def test_iterations_are_counted_and_binary_needs_far_fewer(paper_results):
    for target in SAFE:
        linear = paper_results["bezier-paper-linear", target]
        binary = paper_results["bezier-paper-binary", target]
        if linear.curve == "straight":
            continue
        assert linear.iterations > 0 and binary.iterations > 0
        assert 20 * binary.iterations < linear.iterations, target
        assert binary.info["p1_levels"] < linear.info["p1_levels"] or (
            linear.info["p1_levels"] < 30
        )


def test_p1_starts_at_the_end_effector_and_is_lowered():
    result = solve_paper_binary(PAPER_JOINTS, (3.0, 2.0))
    x1, y1 = result.info["p1"]
    assert x1 == pytest.approx(0.0)
    assert 0.0 <= y1 < 5.0


@pytest.mark.parametrize("option", [{"n": 1001}, {"k": 100}, {"n": 801, "k": 50}])
def test_options_n_and_k_change_the_result(option):
    default = solve_paper_binary(PAPER_JOINTS, (3.0, 2.0))
    changed = solve_paper_binary(PAPER_JOINTS, (3.0, 2.0), **option)
    assert not np.array_equal(default.joints, changed.joints)
    for key, value in option.items():
        assert changed.info[key] == value


def test_coarser_sampling_gives_a_larger_link_error():
    fine = solve_paper_binary(PAPER_JOINTS, (3.0, 2.0))
    coarse = solve_paper_binary(PAPER_JOINTS, (3.0, 2.0), n=201)
    assert coarse.link_error > fine.link_error


def test_linear_mode_can_run_binary_search_through_the_search_option():
    a = solve_paper_linear(PAPER_JOINTS, (3.0, 2.0), search="binary", n=5001, k=900)
    b = solve_paper_binary(PAPER_JOINTS, (3.0, 2.0))
    np.testing.assert_array_equal(a.joints, b.joints)


@pytest.mark.parametrize("mode", MODES)
def test_unreachable_targets_are_unreachable_with_the_arm_stretched(mode):
    result = SOLVERS[mode](PAPER_JOINTS, (6.0, 8.0))
    assert result.status is Status.UNREACHABLE
    np.testing.assert_allclose(result.joints, np.arange(6)[:, None] * [0.6, 0.8], atol=1e-12)
    assert result.error == pytest.approx(5.0)


def test_paper_mode_is_deterministic():
    a = solve_paper_binary(PAPER_JOINTS, (3.0, 2.0))
    b = solve_paper_binary(PAPER_JOINTS.copy(), (3.0, 2.0))
    np.testing.assert_array_equal(a.joints, b.joints)
    assert a.iterations == b.iterations


def test_a_small_level_budget_is_honoured_and_never_falsely_reached():
    result = solve_paper_binary(PAPER_JOINTS, (3.0, 2.0), max_levels=1)
    assert result.info["p1_levels"] <= 1
    if result.status is Status.REACHED:
        assert result.error <= 1e-2


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(
    ("options", "name"),
    [
        ({"n": 2}, "n"),
        ({"n": 100.5}, "n"),
        ({"n": "many"}, "n"),
        ({"n": True}, "n"),
        ({"k": 1}, "k"),
        ({"k": -5}, "k"),
        ({"k": None}, "k"),
        ({"search": "ternary"}, "search"),
        ({"tol": 0.0}, "tol"),
        ({"tol": math.nan}, "tol"),
        ({"max_levels": 0}, "max_levels"),
        ({"p1_shift": "left"}, "p1_shift"),
        ({"p1_shift": math.inf}, "p1_shift"),
        ({"min_clearance": "x"}, "min_clearance"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_options_raise_an_invalid_option_error_naming_the_option(mode, options, name):
    with pytest.raises(InvalidOptionError) as info:
        SOLVERS[mode](PAPER_JOINTS, (3.0, 2.0), **options)
    assert isinstance(info.value, BezierIKError) and isinstance(info.value, ValueError)
    assert info.value.name == name
    assert name in str(info.value) and mode in str(info.value)
    assert "expected" in str(info.value) or "valid options" in str(info.value)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize(
    "joints, target",
    [
        ([(0.0, 0.0)], (1.0, 1.0)),
        ([(0.0, 0.0), (0.0, 0.0)], (1.0, 1.0)),
        (PAPER_JOINTS, (1.0, math.nan)),
        (PAPER_JOINTS, (1.0, 2.0, 3.0)),
    ],
)
def test_bad_chains_and_targets_raise(mode, joints, target):
    with pytest.raises(BezierIKError, match="expected"):
        SOLVERS[mode](joints, target)


@pytest.mark.parametrize("target", SAFE, ids=str)
def test_linear_level_search_keeps_the_better_of_the_two_levels_around_the_fit(target):
    # Step 10a stops where the last-link mismatch changes sign; of the two levels there the
    # one with the smaller mismatch is returned.
    from bezier_ik.paper import _evaluate
    from bezier_ik.problem import make_problem

    n, k = 801, 40
    result = solve_paper_linear(PAPER_JOINTS, target, n=n, k=k)
    if result.curve == "straight":
        pytest.skip("on the outer boundary the pose is the straight arm")
    problem = make_problem(PAPER_JOINTS, target)
    x1, y = result.info["p1"]
    levels = np.linspace(0.0, float(PAPER_JOINTS[-1, 1]), k)
    i = int(np.argmin(np.abs(levels - y)))
    assert levels[i] == y
    chosen = abs(result.info["last_link_mismatch"])
    for j in (i - 1, i + 1):
        if 0 <= j < k:
            other = _evaluate(problem, x1, float(levels[j]), n, "linear", [0, 0])
            if other.indices is not None:
                assert chosen <= abs(other.mismatch), (j, other.mismatch, chosen)


@pytest.mark.parametrize("name", ["bezier-paper-linear", "bezier-paper-binary"])
def test_paper_mode_tolerance_scales_with_the_chain(name):
    # An absolute 1e-2 passed any pose of a micro-scale chain; the default is relative.
    small = SOLVERS[name](PAPER_JOINTS * 1e-6, (1e-8, 0.0))
    assert not small.reached or (small.error <= 2e-3 * 5e-6 and small.link_error <= 1e-8)


@pytest.mark.parametrize(("option_name", "value"), [("n", 10**12), ("k", 10**12)])
def test_paper_mode_sample_counts_are_bounded(option_name, value):
    with pytest.raises(InvalidOptionError, match=option_name):
        SOLVERS["bezier-paper-binary"](PAPER_JOINTS, (3.0, 2.0), **{option_name: value})
