"""Exact mode of the Bezier solver (``bezier_ik.solve``): exact, whole-workspace, honest.

Every claim is checked against the measured pose (tip error and link lengths recomputed here,
not read from the result), so that a solver that reports a wrong figure fails too.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from strategies import at_distance, chains, cross, has_free_pose, reachable, rotation

import bezier_ik
from bezier_ik import SOLVERS, Capsule, Status, solve
from bezier_ik.blend import blend_strength
from bezier_ik.chain import forward_kinematics, link_lengths, reach_limits, relative_angles
from bezier_ik.families import bend_side, quadratic_candidate
from bezier_ik.problem import make_problem
from bezier_ik.scenes import PAPER_JOINTS, PAPER_TARGETS

REL = 1e-12  # exactness, relative to the chain's length
INVARIANCE = 1e-9  # frame invariance / mirror symmetry, relative to the chain's length


def measured(start: np.ndarray, target: np.ndarray, result) -> tuple[float, float]:
    """(tip error, worst link-length error) of a result, recomputed from its joints."""
    tip = float(np.hypot(*(result.joints[-1] - np.asarray(target, dtype=float))))
    drift = float(np.max(np.abs(link_lengths(result.joints) - link_lengths(start))))
    return tip, drift


def assert_exact(start, target, result) -> None:
    total = float(link_lengths(start).sum())
    tip, drift = measured(start, target, result)
    assert result.status is Status.REACHED, (result.status, result.info)
    assert tip <= REL * total and drift <= REL * total, (tip, drift)
    assert result.error == pytest.approx(tip, abs=REL * total)
    assert result.link_error == pytest.approx(drift, abs=REL * total)
    np.testing.assert_array_equal(result.joints[0], np.asarray(start, dtype=float)[0])


# --------------------------------------------------------------------------- the paper's targets


@pytest.mark.parametrize("target", PAPER_TARGETS.tolist(), ids=str)
def test_paper_targets_are_reached_exactly_with_the_base_unchanged(target):
    result = solve(PAPER_JOINTS, target)
    assert_exact(PAPER_JOINTS, target, result)
    assert result.joints.shape == PAPER_JOINTS.shape
    assert result.curve is not None
    assert result.solver == "bezier"


# (2, 0) is where the paper's parabola is about to lose its walk (margin 0.02): the continuous
# solver has handed over to the arc there (see bezier.py, "Continuity").
HELD = [t for t in PAPER_TARGETS.tolist() if t != [2.0, 0.0]]


@pytest.mark.parametrize("target", HELD, ids=str)
def test_paper_targets_that_the_parabola_holds_with_margin_use_the_papers_quadratic(target):
    problem = make_problem(PAPER_JOINTS, target)
    if problem.distance >= problem.total:
        pytest.skip("on the outer boundary the pose is the straight arm")
    result = solve(PAPER_JOINTS, target)
    assert result.curve == "quadratic"
    assert result.info["weights"] == (1.0, 1.0, 1.0)
    cp = result.control_points
    assert cp.shape == (3, 2)
    np.testing.assert_array_equal(cp[0], PAPER_JOINTS[0])
    np.testing.assert_array_equal(cp[2], target)


def test_the_papers_target_at_the_edge_of_its_parabola_is_reached_on_the_arc():
    # The paper's own curve still holds (2, 0), but its walk is about to turn invalid.
    result = solve(PAPER_JOINTS, (2.0, 0.0))
    assert_exact(PAPER_JOINTS, (2.0, 0.0), result)
    assert result.curve == "arc"
    assert result.info["families_tried"] == ("quadratic",)


def test_solve_is_the_registered_bezier_solver():
    assert SOLVERS["bezier"] is solve
    assert bezier_ik.solve is solve


def test_solve_does_not_modify_its_inputs():
    start = np.array(PAPER_JOINTS)
    target = np.array([3.0, 2.0])
    solve(start, target)
    np.testing.assert_array_equal(start, PAPER_JOINTS)
    np.testing.assert_array_equal(target, [3.0, 2.0])


# ------------------------------------------------------------------------- random reachable targets


@given(reachable())
@example(
    # A fold pose whose first joint lands on a tangent circle-circle intersection.
    (
        np.array([[0.0, 0.0], [0.0, 3.0], [0.0, 4.0], [0.0, 5.0]]),
        np.array([1.26, 0.0]),
        make_problem([[0.0, 0.0], [0.0, 3.0], [0.0, 4.0], [0.0, 5.0]], (1.26, 0.0)),
    )
)
def test_every_reachable_target_is_reached_exactly_with_links_kept_and_base_fixed(case):
    start, target, problem = case
    result = solve(start, target)
    if has_free_pose(problem):
        assert_exact(start, target, result)
    elif result.status is not Status.REACHED:  # on the inner boundary: flat, maybe touching
        assert result.status is Status.BLOCKED and "self-collision" in result.info["reason"]
        assert result.self_clearance <= REL * problem.total


@given(reachable(), st.floats(-math.pi, math.pi), st.tuples(st.floats(-5, 5), st.floats(-5, 5)))
@example(
    (
        np.array([[0.0, 0.0], [0.0, 3.0], [0.0, 4.0], [0.0, 5.0]]),
        np.array([1.26, 0.0]),
        make_problem([[0.0, 0.0], [0.0, 3.0], [0.0, 4.0], [0.0, 5.0]], (1.26, 0.0)),
    ),
    0.3,
    (0.0, 0.0),
)
def test_rotating_and_translating_the_problem_rotates_and_translates_the_answer(case, angle, shift):
    start, target, problem = case
    total = problem.total
    # Keep away from the decisions that rounding may flip: the workspace's edges and the side.
    assume(problem.r_min * (1 + 1e-9) + 1e-9 * total < problem.distance < total * (1 - 1e-9))
    assume(abs(arm_side(start, target)) > 1e-6 * total)
    rot, move = rotation(angle), np.array(shift)
    a = solve(start, target)
    b = solve(start @ rot.T + move, rot @ target + move)
    assert a.status is b.status is Status.REACHED
    assert a.curve == b.curve
    assert np.max(np.abs(a.joints @ rot.T + move - b.joints)) <= INVARIANCE * total


@given(reachable())
def test_reflecting_the_problem_about_the_base_target_line_reflects_the_answer(case):
    start, target, problem = case
    total = problem.total
    assume(problem.r_min * (1 + 1e-9) + 1e-9 * total < problem.distance < total * (1 - 1e-9))
    base = start[0]
    u = (target - base) / problem.distance
    assume(abs(arm_side(start, target)) > 1e-6 * total)
    mirror = 2.0 * np.outer(u, u) - np.eye(2)
    a = solve(start, target)
    b = solve((start - base) @ mirror.T + base, target)
    assert a.info["side"] == -b.info["side"]
    assert a.curve == b.curve
    assert np.max(np.abs((a.joints - base) @ mirror.T + base - b.joints)) <= INVARIANCE * total


@given(reachable())
def test_the_same_input_gives_identical_results(case):
    start, target, _ = case
    a, b = solve(start, target), solve(start.copy(), target.copy())
    np.testing.assert_array_equal(a.joints, b.joints)
    assert (a.status, a.error, a.iterations, a.curve) == (b.status, b.error, b.iterations, b.curve)
    if a.control_points is not None:
        np.testing.assert_array_equal(a.control_points, b.control_points)


@given(reachable())
def test_results_own_their_arrays_and_are_read_only(case):
    start, target, _ = case
    start, target = start.copy(), target.copy()
    result = solve(start, target)
    joints = result.joints.copy()
    control = None if result.control_points is None else result.control_points.copy()
    start += 1.0
    target -= 1.0
    np.testing.assert_array_equal(result.joints, joints)
    assert not result.joints.flags.writeable
    with pytest.raises(ValueError):
        result.joints[0, 0] = 99.0
    if control is not None:
        np.testing.assert_array_equal(result.control_points, control)
        assert not result.control_points.flags.writeable
    tip = result.tip
    tip += 5.0
    np.testing.assert_array_equal(result.joints, joints)
    with pytest.raises(TypeError):
        result.info["side"] = 0  # type: ignore[index]


def _arrays_in(value):
    if isinstance(value, np.ndarray):
        yield value
    elif isinstance(value, Mapping):
        for item in value.values():
            yield from _arrays_in(item)
    elif isinstance(value, list | tuple):
        for item in value:
            yield from _arrays_in(item)


@pytest.mark.parametrize(
    ("target", "options"),
    [
        ((0.1, 0.0), {}),
        ((3.0, 2.0), {}),
        ((2.0, 4.0), {"obstacles": [Capsule.disc((1.5, 3.9), 0.1)], "link_radius": 0.05}),
    ],
    ids=["arc", "quadratic", "attempts"],
)
def test_arrays_inside_result_info_are_read_only(target, options):
    # info is a read-only mapping; the arrays it holds (arc centre, attempts) must be too.
    result = solve(PAPER_JOINTS, target, **options)
    arrays = list(_arrays_in(result.info))
    if not arrays:
        pytest.skip("no arrays in info for this result")
    assert all(not a.flags.writeable for a in arrays), [a.flags.writeable for a in arrays]


# --------------------------------------------------------------------------- the workspace's edges


@st.composite
def near_base(draw):
    start = draw(chains(min_links=3))
    problem = make_problem(start, (0.0, 0.0))
    assume(problem.r_min < 0.04 * problem.total)
    if problem.r_min == 0.0 and draw(st.booleans()):
        target = start[0].copy()
    else:
        radius = draw(st.floats(problem.r_min, 0.05 * problem.total, exclude_max=True))
        target = at_distance(start, radius, draw(st.floats(-math.pi, math.pi)))
    problem = make_problem(start, target)
    assume(problem.r_min <= problem.distance < 0.05 * problem.total)
    return start, target, problem


@given(near_base())
def test_near_base_targets_are_reached_exactly_on_an_arc_or_a_fold(case):
    start, target, problem = case
    assume(has_free_pose(problem))
    result = solve(start, target)
    assert_exact(start, target, result)
    assert result.curve in ("arc", "bridge")


@pytest.mark.parametrize("target", [(1e-12, 0.0), (0.01, 0.0), (0.0, -0.2), (0.2, 0.1)])
def test_paper_arm_reaches_targets_near_its_base(target):
    result = solve(PAPER_JOINTS, target)
    assert_exact(PAPER_JOINTS, target, result)
    assert result.curve in ("arc", "bridge")


@given(chains(), st.floats(0.999, 1.0), st.floats(-math.pi, math.pi))
def test_near_boundary_targets_are_reached_exactly(start, fraction, phi):
    total = float(link_lengths(start).sum())
    target = at_distance(start, fraction * total, phi)
    problem = make_problem(start, target)
    assume(problem.distance <= problem.total)
    assert_exact(start, target, solve(start, target))


@pytest.mark.parametrize(
    ("start", "target"),
    [
        (PAPER_JOINTS, (4.0, 3.0)),
        (PAPER_JOINTS, (0.0, -5.0)),
        ([(1.0, 1.0), (1.0, 1.5), (1.0, 1.75), (1.0, 2.75)], (2.75, 1.0)),
        ([(0.0, 0.0), (3.0, 0.0), (3.0, 4.0)], (-7.0, 0.0)),
    ],
)
def test_targets_exactly_at_the_chain_length_give_the_straight_pose(start, target):
    start = np.asarray(start, dtype=float)
    result = solve(start, target)
    assert_exact(start, target, result)
    u = (np.asarray(target) - start[0]) / link_lengths(start).sum()
    offsets = np.concatenate([[0.0], np.cumsum(link_lengths(start))])
    total = offsets[-1]
    np.testing.assert_allclose(result.joints, start[0] + offsets[:, None] * u, atol=REL * total)


@given(chains(), st.floats(1.0 + 1e-9, 3.0), st.floats(-math.pi, math.pi))
def test_targets_beyond_the_chain_length_are_unreachable_with_the_arm_stretched_toward_them(
    start, factor, phi
):
    lengths = link_lengths(start)
    total = float(lengths.sum())
    target = at_distance(start, factor * total, phi)
    distance = float(np.hypot(*(target - start[0])))
    assume(distance > total)
    result = solve(start, target)
    assert result.status is Status.UNREACHABLE
    assert not result.reached
    np.testing.assert_array_equal(result.joints[0], start[0])
    np.testing.assert_allclose(link_lengths(result.joints), lengths, atol=REL * total, rtol=0)
    u = (target - start[0]) / distance
    offsets = np.concatenate([[0.0], np.cumsum(lengths)])
    np.testing.assert_allclose(
        result.joints, start[0] + offsets[:, None] * u, atol=1e-12 * distance
    )
    assert result.error == pytest.approx(distance - total, abs=1e-12 * distance)


@st.composite
def dominant(draw):
    big = draw(st.floats(2.0, 3.0))
    rest = draw(st.lists(st.floats(0.1, 0.6), min_size=1, max_size=4))
    position = draw(st.integers(0, len(rest)))
    lengths = [*rest[:position], big, *rest[position:]]
    assume(2 * big - sum(lengths) > 0.1)
    base = [draw(st.floats(-5, 5)), draw(st.floats(-5, 5))]
    angles = [draw(st.floats(-math.pi, math.pi)) for _ in lengths]
    return forward_kinematics(base, lengths, angles)


@given(dominant(), st.floats(0.0, 1.0 - 1e-9), st.floats(-math.pi, math.pi))
def test_targets_inside_the_inner_disc_are_unreachable_and_folded_toward_them(start, frac, phi):
    lengths = link_lengths(start)
    r_min, total = reach_limits(lengths)
    target = at_distance(start, frac * r_min, phi)
    problem = make_problem(start, target)
    assume(problem.distance < problem.r_min)
    result = solve(start, target)
    assert result.status is Status.UNREACHABLE
    np.testing.assert_array_equal(result.joints[0], start[0])
    np.testing.assert_allclose(link_lengths(result.joints), lengths, atol=REL * total, rtol=0)
    assert result.error == pytest.approx(problem.r_min - problem.distance, abs=REL * total)
    if problem.distance > 1e-6 * total:
        # Folded flat toward the target: the tip is on the ray at the inner radius.
        u = (target - start[0]) / problem.distance
        np.testing.assert_allclose(
            result.joints[-1], start[0] + problem.r_min * u, atol=REL * total
        )


def test_dominant_link_chain_inside_its_inner_disc_is_unreachable_by_the_gap():
    start = [(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 5.0)]  # lengths 3, 1, 1: r_min = 1
    result = solve(start, (0.5, 0.0))
    assert result.status is Status.UNREACHABLE
    assert result.error == pytest.approx(0.5, abs=1e-12)
    np.testing.assert_allclose(link_lengths(result.joints), [3.0, 1.0, 1.0], atol=1e-12)


@given(dominant(), st.floats(1e-9, 0.05), st.floats(-math.pi, math.pi))
def test_dominant_link_chains_just_outside_their_inner_disc_are_reached(start, excess, phi):
    r_min, total = reach_limits(link_lengths(start))
    target = at_distance(start, r_min + excess * total, phi)
    problem = make_problem(start, target)
    assume(problem.r_min <= problem.distance <= problem.total)
    assert_exact(start, target, solve(start, target))


@pytest.mark.parametrize("target", [(1.0 + 1e-12, 0.0), (0.0, 1.01), (1.05, 0.3)])
def test_dominant_link_chain_just_outside_its_inner_disc_is_reached(target):
    start = [(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 5.0)]
    assert_exact(np.asarray(start, dtype=float), target, solve(start, target))


# --------------------------------------------------------------------------- continuity


def _angles(joints) -> np.ndarray:
    return relative_angles(joints)


def _turn(a: np.ndarray, b: np.ndarray) -> float:
    """Largest change of a relative joint angle between two poses, modulo a full turn [rad]."""
    delta = (_angles(b) - _angles(a) + math.pi) % (2.0 * math.pi) - math.pi
    return float(np.max(np.abs(delta)))


def _sweep(start, phi, radii):
    u = np.array([math.cos(phi), math.sin(phi)])
    return [solve(start, start[0] + r * u, side="left") for r in radii]


LIPSCHITZ = 100.0
"""Bound on a joint's turn per relative step of the target, ``dangle <= K dD / L`` [rad]: the
old family seams turned joints by 0.8-1.3 rad over 0.001 L (800-1300)."""


@settings(max_examples=25)
@given(chains(max_links=8), st.floats(-math.pi, math.pi))
def test_the_pose_moves_continuously_with_the_target_across_every_family_change(start, phi):
    # A coarse radial sweep finds where the family changes; a fine sweep across each change
    # bounds every joint's turn by a Lipschitz-like constant times the step, and every frame
    # is exact. The workspace's edges (square-root singularities, see bezier.py) are left out.
    total = float(link_lengths(start).sum())
    r_min = reach_limits(link_lengths(start))[0]
    span = total - r_min
    coarse = np.linspace(r_min + 0.03 * span, total - 0.03 * span, 31)
    results = _sweep(start, phi, coarse)
    step = 0.002 * total
    for i in range(len(coarse) - 1):
        if results[i].curve == results[i + 1].curve:
            continue
        radii = np.arange(coarse[i] - 2 * step, coarse[i + 1] + 2 * step, step)
        fine = _sweep(start, phi, radii)
        for a, b, r in zip(fine[:-1], fine[1:], radii[1:], strict=True):
            assert b.status is Status.REACHED, (r, b.status)
            assert max(b.error, b.link_error) <= REL * total
            assert _turn(a.joints, b.joints) <= LIPSCHITZ * step / total, (r, a.curve, b.curve)


@pytest.mark.parametrize(
    "lengths",
    [(1.0,) * 5, (0.5, 2.5, 0.6, 0.4), (1.2, 1.0, 0.8)],
    ids=["paper", "dominant", "3-links"],
)
def test_a_radial_sweep_turns_no_joint_more_than_5_degrees_per_0005_step(lengths):
    # The target, on the benchmark's chains, from one step outside the inner disc to one
    # step short of full reach (the last step into the straight pose is the edge singularity).
    start = np.column_stack([np.zeros(len(lengths) + 1), np.concatenate([[0], np.cumsum(lengths)])])
    r_min, total = reach_limits(lengths)
    radii = np.arange(r_min + 0.005, total - 0.004, 0.005)
    results = _sweep(start, 0.3, radii)
    turns = [_turn(a.joints, b.joints) for a, b in zip(results[:-1], results[1:], strict=True)]
    assert math.degrees(max(turns)) <= 5.0
    assert all(r.status is Status.REACHED for r in results)


@given(reachable())
def test_the_pose_is_the_papers_quadratic_pose_where_the_blend_is_off(case):
    start, target, problem = case
    assume(problem.distance < problem.total * (1 - 1e-9))
    paper = quadratic_candidate(problem, bend_side(problem), 0.5, 100)  # the paper's search
    result = solve(start, target)
    total = problem.total
    if result.curve == "quadratic":
        assert paper.converged and paper.joints is not None
        np.testing.assert_allclose(result.joints, paper.joints, atol=REL * total, rtol=0)
    if paper.joints is not None and paper.converged:
        aspect = 0.5 * paper.info["p1_height"] / problem.distance
        if blend_strength(paper.info["margin"], aspect) == 0.0:
            assert result.curve == "quadratic"


def test_a_target_on_the_base_of_a_three_link_chain_is_blocked_by_self_collision():
    # The tip would sit on the first link: every pose touches itself.
    result = solve(PAPER_JOINTS, (0.0, 0.0))
    assert result.status is Status.BLOCKED
    assert result.self_clearance <= 1e-12  # the tip rests on the base, to rounding
    assert "self-collision" in result.info["reason"]


def test_the_flat_pose_on_a_dominant_chains_inner_boundary_touches_itself_and_is_blocked():
    start = [(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 5.0)]  # 3, 1, 1: r_min = 1
    result = solve(start, (1.0, 0.0))
    assert result.status is Status.BLOCKED and result.self_clearance == 0.0
    assert result.error <= 1e-12 and "self-collision" in result.info["reason"]


# --------------------------------------------------------------------------- the side rule


def _interior_sides(result, start, target):
    base = np.asarray(start, dtype=float)[0]
    u = np.asarray(target, dtype=float) - base
    return np.sign(cross(u, result.joints[1:-1] - base))


def arm_side(start, target) -> float:
    """The documented side rule's measure: the sum of the joints' signed distances."""
    start = np.asarray(start, dtype=float)
    u = np.asarray(target, dtype=float) - start[0]
    u = u / np.hypot(*u)
    return float(np.sum(cross(u, start[1:] - start[0])))


@given(reachable())
def test_the_curve_bends_toward_the_side_on_which_the_current_arm_lies(case):
    start, target, problem = case
    total = problem.total
    assume(problem.distance > 1e-6 * total and problem.distance < total * (1 - 1e-9))
    # On the inner boundary the default (flat) pose may touch itself; the search then
    # reflects it, honestly, and the side rule no longer decides.
    assume(has_free_pose(problem))
    measure = arm_side(start, target)
    assume(abs(measure) > 1e-9 * total * problem.n_links)
    result = solve(start, target)
    expected = 1 if measure > 0 else -1
    assert result.info["side"] == expected
    if result.curve in ("quadratic", "arc"):
        # Both curves lie entirely on the bulge side of the base-target line.
        assert np.all(_interior_sides(result, start, target) == expected)
    if result.curve == "quadratic":
        u = (target - start[0]) / problem.distance
        assert np.sign(cross(u, result.control_points[1] - start[0])) == expected


@pytest.mark.parametrize("flip", [1.0, -1.0])
def test_paper_arm_bends_toward_its_tip(flip):
    start = PAPER_JOINTS * [1.0, flip]  # standing up (tip left of base->(3, 0)) or hanging down
    result = solve(start, (3.0, 0.0))
    assert result.info["side"] == (1 if flip > 0 else -1)
    assert np.all(np.sign(result.joints[1:-1, 1]) == flip)


def test_the_side_of_the_arm_bulge_decides_over_the_side_of_the_tip():
    # Target on the x axis; the tip is just above it, the rest of the arm well below.
    start = np.array([(0.0, 0.0), (0.6, -0.8), (1.6, -0.8), (2.0, 0.1)])
    target = (1.5, 0.0)
    assert arm_side(start, target) < 0 < start[-1, 1]
    result = solve(start, target)
    assert_exact(start, target, result)
    assert result.info["side"] == -1
    assert solve(start * [1.0, -1.0], target).info["side"] == 1


@pytest.mark.parametrize(
    "start",
    [
        [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0)],
        [(0.0, 0.0), (-1.0, 0.0), (-2.0, 0.0)],
        [(0.0, 0.0), (1.0, 0.0), (0.5, 0.0)],
    ],
)
def test_a_chain_entirely_on_the_line_bends_left_of_base_to_target(start):
    start = np.asarray(start, dtype=float)
    target = (0.8, 0.0)
    result = solve(start, target)
    assert_exact(start, target, result)
    assert result.info["side"] == 1
    if result.curve in ("quadratic", "arc"):
        assert np.all(result.joints[1:-1, 1] > 0)


@pytest.mark.parametrize("side, sign", [("left", 1), ("right", -1)])
@pytest.mark.parametrize("target", [(3.0, 2.0), (0.3, 0.1), (2.0, 0.0)])
def test_side_option_forces_the_bend(side, sign, target):
    for start in (PAPER_JOINTS, PAPER_JOINTS * [1.0, -1.0], PAPER_JOINTS * [-1.0, 1.0]):
        result = solve(start, target, side=side)
        assert_exact(start, target, result)
        assert result.info["side"] == sign
        if result.curve in ("quadratic", "arc"):
            assert np.all(_interior_sides(result, start, target) == sign)


# --------------------------------------------------------------------------- which curve


@pytest.mark.parametrize("target", [(0.0, 0.0), (0.01, 0.0), (0.1, 0.05)])
def test_forcing_the_quadratic_near_the_base_is_not_converged_not_a_false_reached(target):
    result = solve(PAPER_JOINTS, target, curve="quadratic")
    assert result.status is Status.NOT_CONVERGED
    assert not result.reached
    assert "reason" in result.info
    # The pose returned is still a chain with exact links.
    np.testing.assert_allclose(link_lengths(result.joints), 1.0, atol=1e-12)


@given(near_base())
def test_forcing_the_quadratic_on_near_base_targets_is_never_reached(case):
    start, target, _ = case
    assert solve(start, target, curve="quadratic").status is Status.NOT_CONVERGED


@given(reachable(), st.sampled_from(["quadratic", "arc", "fold"]))
def test_a_forced_curve_either_reaches_exactly_on_that_curve_or_says_not_converged(case, curve):
    start, target, problem = case
    assume(problem.distance < problem.total * (1 - 1e-9) and has_free_pose(problem))
    result = solve(start, target, curve=curve)
    if result.status is Status.REACHED:
        assert_exact(start, target, result)
        assert result.curve == curve
    else:
        assert result.status is Status.NOT_CONVERGED


@given(reachable())
def test_forcing_the_fold_always_reaches(case):
    start, target, problem = case
    assume(problem.distance < problem.total * (1 - 1e-9) and has_free_pose(problem))
    result = solve(start, target, curve="fold")
    assert_exact(start, target, result)
    assert result.curve == "fold"


# --------------------------------------------------------------------------- bounded work


@pytest.mark.parametrize("target", PAPER_TARGETS.tolist(), ids=str)
@pytest.mark.parametrize("curve", ["auto", "quadratic", "arc"])
def test_a_budget_of_one_evaluation_never_yields_a_false_reached(target, curve):
    result = solve(PAPER_JOINTS, target, max_iter=1, curve=curve)
    if result.status is Status.REACHED:
        assert_exact(PAPER_JOINTS, target, result)
    else:
        assert result.status is Status.NOT_CONVERGED


def test_a_budget_of_one_evaluation_cannot_converge_the_quadratic():
    result = solve(PAPER_JOINTS, (3.0, 2.0), max_iter=1, curve="quadratic")
    assert result.status is Status.NOT_CONVERGED


@given(
    st.one_of(reachable(), near_base()),
    st.integers(1, 6),
    st.sampled_from(["auto", "quadratic", "arc"]),
)
def test_small_budgets_end_promptly_and_never_yield_a_false_reached(case, max_iter, curve):
    start, target, problem = case
    assume(has_free_pose(problem))
    result = solve(start, target, max_iter=max_iter, curve=curve)
    # Three root finds at most (parabola, arc, blend), each bounded by max_iter plus its
    # bracket ends.
    assert result.iterations <= 3 * (max_iter + 2)
    if result.status is Status.REACHED:
        assert_exact(start, target, result)
    else:
        assert result.status is Status.NOT_CONVERGED


# --------------------------------------------------------------------------- options


def test_p1_along_moves_the_control_point_and_keeps_the_pose_exact():
    a = solve(PAPER_JOINTS, (3.0, 2.0), p1_along=0.5)
    b = solve(PAPER_JOINTS, (3.0, 2.0), p1_along=0.3)
    assert_exact(PAPER_JOINTS, (3.0, 2.0), b)
    assert not np.allclose(a.joints, b.joints)
    assert b.info["p1_along"] == 0.3
    # P1's projection on the base-target line is at p1_along * D.
    u = np.array([3.0, 2.0]) / math.hypot(3.0, 2.0)
    assert float(b.control_points[1] @ u) == pytest.approx(0.3 * math.hypot(3.0, 2.0))


def test_a_looser_tolerance_is_accepted_and_still_exact():
    result = solve(PAPER_JOINTS, (3.0, 2.0), tol=1e-6)
    assert result.reached and result.error <= 1e-6


@given(reachable())
def test_a_one_evaluation_budget_still_reaches_every_reachable_target_through_the_fold(case):
    # The fold needs no root finder: when the curve families run out of budget they must give
    # way to it instead of returning their unconverged pose.
    start, target, problem = case
    assume(has_free_pose(problem))
    result = solve(start, target, max_iter=1)
    assert_exact(start, target, result)
