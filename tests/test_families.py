"""Curve families of the exact solver: the frame, the side rule, and each family's pose."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from strategies import chains, cross, has_free_pose, reachable

from bezier_ik import blend as blend_module
from bezier_ik import solve
from bezier_ik.blend import (
    BLEND_FULL,
    BLEND_START,
    TALL_FULL,
    TALL_START,
    blend_conic,
    blend_conic_slope,
    blend_strength,
    circle_weight,
)
from bezier_ik.bridge import arc_boundary_angles, arc_fold_distance, bridge_candidate
from bezier_ik.chain import link_lengths
from bezier_ik.conic import (
    _coefficients,
    _cubic_min,
    _step,
    conic_point,
    conic_walk,
    walk_margin,
)
from bezier_ik.curves import quadratic_bezier, rational_quadratic_bezier
from bezier_ik.families import (
    arc_candidate,
    bend_side,
    exact_candidates,
    fold_candidate,
    folded_candidate,
    frame,
    quadratic_candidate,
    straight_candidate,
)
from bezier_ik.parabola import chord_walk as _chord_walk
from bezier_ik.parabola import first_crossing_before, height_for_length
from bezier_ik.problem import make_problem
from bezier_ik.quadratic import _solve_height, _Walks
from bezier_ik.scenes import PAPER_JOINTS
from bezier_ik.self_collision import self_clearance

REL = 1e-12


def _exact(problem, joints) -> None:
    total = problem.total
    assert np.max(np.abs(link_lengths(joints) - problem.lengths)) <= REL * total
    assert float(np.hypot(*(joints[-1] - problem.target))) <= REL * total


def _params_on_quadratic(control: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Curve parameter of each point's closest curve point (roots of the cubic)."""
    p0, p1, p2 = control
    a, b = p1 - p0, p0 - 2 * p1 + p2  # C(t) = p0 + 2 t a + t^2 b
    out = []
    for q in points:
        w = p0 - q
        # d/dt |C - q|^2 / 2 = (2a + 2tb) . (w + 2ta + t^2 b)
        coeffs = [2 * b @ b, 6 * a @ b, 2 * (2 * a @ a + b @ w), 2 * a @ w]
        roots = [r.real for r in np.roots(coeffs) if abs(r.imag) < 1e-6]
        roots = [*roots, 0.0, 1.0]
        dist = [np.hypot(*(quadratic_bezier(control, t) - q)) for t in roots]
        out.append(roots[int(np.argmin(dist))])
    return np.array(out)


# --------------------------------------------------------------------------- frame and side


def test_frame_maps_local_axes_to_the_base_target_direction_and_its_normal():
    problem = make_problem([(1.0, 1.0), (1.0, 2.0), (1.0, 3.0)], (1.0 + 0.6, 1.0 + 0.8))
    left, right = frame(problem, 1), frame(problem, -1)
    assert (left.ux, left.uy) == pytest.approx((0.6, 0.8))
    assert (left.nx, left.ny) == pytest.approx((-0.8, 0.6))
    assert (right.nx, right.ny) == pytest.approx((0.8, -0.6))
    assert left.world(1.0, 0.0) == pytest.approx((1.6, 1.8))
    assert left.dist == pytest.approx(1.0)


def test_frame_on_the_base_points_toward_the_current_tip():
    problem = make_problem([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], (0.0, 0.0))
    f = frame(problem, 1)
    assert (f.ux, f.uy) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)))


@pytest.mark.parametrize(
    ("joints", "target", "side"),
    [
        (PAPER_JOINTS, (3.0, 0.0), 1),
        (PAPER_JOINTS * [1.0, -1.0], (3.0, 0.0), -1),
        (PAPER_JOINTS, (-3.0, 0.0), -1),
        ([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)], (1.5, 0.0), 1),  # on the line: left
        ([(0.0, 0.0), (-1.0, 0.0), (-2.0, 0.0)], (1.5, 0.0), 1),
    ],
)
def test_bend_side_follows_the_documented_rule(joints, target, side):
    assert bend_side(make_problem(joints, target)) == side


def test_bend_side_is_the_sign_of_the_arms_summed_distance_from_the_line():
    joints = np.array([(0.0, 0.0), (0.6, -0.8), (1.6, -0.8), (2.0, 0.1)])
    assert bend_side(make_problem(joints, (1.5, 0.0))) == -1
    assert bend_side(make_problem(joints * [1.0, -1.0], (1.5, 0.0))) == 1


# --------------------------------------------------------------------------- quadratic


@pytest.mark.parametrize("target", [(3.0, 2.0), (4.0, 0.0), (2.0, 4.0), (2.0, 0.0)])
def test_quadratic_places_every_joint_on_the_curve_at_the_first_chord_crossing(target):
    problem = make_problem(PAPER_JOINTS, target)
    cand = quadratic_candidate(problem, bend_side(problem), 0.5, 100)
    assert cand.joints is not None and cand.converged and cand.curve == "quadratic"
    _exact(problem, cand.joints)
    cp = cand.control_points
    ts = _params_on_quadratic(cp, cand.joints)
    on_curve = quadratic_bezier(cp, ts)
    np.testing.assert_allclose(on_curve, cand.joints, atol=1e-12)
    assert ts[0] == pytest.approx(0.0, abs=1e-12) and ts[-1] == pytest.approx(1.0, abs=1e-12)
    assert np.all(np.diff(ts) > 0)
    # First crossing: no curve point between joint i and joint i+1 is as far as d_i from joint i.
    for i, d in enumerate(problem.lengths):
        between = quadratic_bezier(cp, np.linspace(ts[i], ts[i + 1], 400)[1:-1])
        assert np.max(np.hypot(*(between - cand.joints[i]).T)) < d


def test_quadratic_control_point_sits_at_p1_along_on_the_bending_side():
    problem = make_problem(PAPER_JOINTS, (3.0, 2.0))
    for along in (0.3, 0.5):
        for side in (1, -1):
            cand = quadratic_candidate(problem, side, along, 100)
            f = frame(problem, side)
            local = cand.control_points[1] - problem.base
            assert local @ [f.ux, f.uy] == pytest.approx(along * f.dist)
            assert local @ [f.nx, f.ny] == pytest.approx(cand.info["p1_height"]) and (
                cand.info["p1_height"] > 0
            )


def test_quadratic_cannot_hold_the_chain_near_the_base():
    problem = make_problem(PAPER_JOINTS, (0.1, 0.0))
    assert quadratic_candidate(problem, 1, 0.5, 100).joints is None


@given(reachable())
def test_a_chain_longer_than_the_parabola_at_the_cap_is_refused_without_a_walk(case):
    _, _, problem = case
    dist, total = problem.distance, problem.total
    assume(dist > 1e-9 * total)
    cap = min(2.0 * total, 2.0 * TALL_FULL * dist)  # the continuous default's search
    _, short = height_for_length(0.5 * dist, dist, total, cap)
    assume(short)
    cand = quadratic_candidate(problem, 1, 0.5, 100, (0.0, 2.0 * TALL_FULL), robust=True)
    assert cand.joints is None and cand.evaluations == 0
    # What the refusal skips: every walk ends past the target, so the search finds no root.
    lengths, px = problem.lengths_list, 0.5 * dist
    for h in np.linspace(0.0, cap, 6)[1:]:
        assert _chord_walk(px, h, dist, lengths, [0.0] * len(lengths))[0] > 1.0
    walks = _Walks(px, dist, lengths, [0.0] * len(lengths))
    assert not _solve_height(walks, 0.0, cap, cap, 100, robust=True)[1]


def test_quadratic_respects_its_evaluation_budget():
    problem = make_problem(PAPER_JOINTS, (3.0, 2.0))
    cand = quadratic_candidate(problem, 1, 0.5, 2)
    assert cand.joints is None and not cand.converged
    assert cand.evaluations <= 3


# --------------------------------------------------------------------------- conic walk

CONIC = st.tuples(
    st.floats(0.2, 5.0),  # D
    st.floats(-0.95, 1.0),  # w: -1 < w <= 1 keeps W > 0 on the whole extended curve
    st.floats(0.05, 3.0),  # mid-height / D
)


def _local_conic(dist, w, rel_mid):
    m = rel_mid * dist
    return 0.5 * w * dist, m * (1.0 + w), w


@given(
    st.floats(0.5, 5.0),
    st.floats(0.01, 4.0),
    st.lists(st.floats(0.1, 3.0), min_size=2, max_size=8),
)
def test_conic_walk_with_unit_weight_is_the_papers_parabola_walk(dist, rel_h, lengths):
    h = rel_h * dist
    t_tip, _, valid, ts = _chord_walk(0.5 * dist, h, dist, lengths, [0.0] * len(lengths))
    walk = conic_walk(0.5 * dist, h, 1.0, dist, lengths)
    assert walk.valid == valid
    if valid:  # the paper's walk is only defined up to its first invalid crossing
        np.testing.assert_allclose(walk.ts, ts, rtol=1e-12, atol=1e-12)
        assert walk.t_tip == pytest.approx(t_tip, rel=1e-12)


@pytest.mark.parametrize("target", [(0.3, 0.1), (1.0, 0.0), (2.0, 2.0), (4.0, 1.0)])
def test_conic_walk_on_the_circle_weight_places_the_arcs_joints(target):
    problem = make_problem(PAPER_JOINTS, target)
    arc = arc_candidate(problem, 1, 100)
    dist, half = problem.distance, 0.5 * arc.info["arc_angle"]
    q = (0.5 * dist * math.cos(half), 0.5 * dist * math.sin(half))
    walk = conic_walk(*q, math.cos(half), dist, problem.lengths.tolist())
    assert walk.valid and walk.t_tip == pytest.approx(1.0, abs=1e-9)
    f = frame(problem, 1)
    joints = f.points(conic_point(*q, math.cos(half), dist, t) for t in walk.ts)
    np.testing.assert_allclose(joints, arc.joints, atol=1e-9)


@given(CONIC, st.floats(0.0, 1.0), st.floats(0.01, 1.5))
def test_validity_cubic_says_exactly_where_the_distance_along_the_conic_grows(conic, t, s):
    # P > 0 on (0, s] <=> |C(t + x) - C(t)| strictly increases for x in (0, s] (dense check).
    dist, w, rel_mid = conic
    qx, qy, w = _local_conic(dist, w, rel_mid)
    step = _step(t, _coefficients(qx, qy, w, dist))
    low = _cubic_min(step.p, s)
    xs = np.linspace(0.0, s, 4001)
    points = np.array([conic_point(qx, qy, w, dist, t + x) for x in xs])
    gaps = np.hypot(*(points - points[0]).T)
    rises = np.diff(gaps)
    scale = float(np.max(np.abs(rises))) + 1e-300
    assume(abs(low) > 1e-6 * step.p[0])  # away from a tangency, where sampling cannot tell
    if low > 0:
        assert np.all(rises > -1e-9 * scale)
    else:
        assert np.any(rises < 0)


def test_walk_margin_on_the_parabola_is_the_papers_distance_growth_quadratic():
    dist, h, lengths = 2.0, 2.6, [1.0] * 5
    walk = conic_walk(0.5 * dist, h, 1.0, dist, lengths)
    bx, by = 0.0, -2.0 * h  # B = P0 - 2 P1 + P2
    expected = 1.0
    for t, t_next in zip(walk.ts[:-1], walk.ts[1:], strict=True):
        vx, vy = 2.0 * (0.5 * dist + t * bx), 2.0 * (h + t * by)
        vv, vb, bb = vx * vx + vy * vy, vx * bx + vy * by, bx * bx + by * by
        xs = [0.0, t_next - t, -3.0 * vb / (4.0 * bb)]
        expected = min(
            expected,
            *((2 * bb * x * x + 3 * vb * x + vv) / vv for x in xs if 0 <= x <= t_next - t),
        )
    assert walk.margin == pytest.approx(expected, rel=1e-9)
    assert walk_margin(0.5 * dist, h, 1.0, dist, walk.ts) == pytest.approx(walk.margin)


def test_a_crossing_past_a_turn_of_the_distance_makes_the_walk_invalid():
    # A narrow, tall parabola: the third joint's circle meets the far branch only after the
    # distance has turned back, the paper's "safe zone" fold.
    walk = conic_walk(0.75, 5.5, 1.0, 1.5, [1.0] * 5)
    assert not walk.valid and walk.margin == 0.0
    assert not _chord_walk(0.75, 5.5, 1.5, [1.0] * 5, [0.0] * 5)[2]  # the paper walk agrees
    assert conic_walk(0.75, 1.2, 1.0, 1.5, [1.0] * 5).margin > 0.0


@given(
    st.floats(0.5, 5.0),
    st.floats(0.01, 4.0),
    st.lists(st.tuples(st.floats(0.1, 3.0), st.floats(0.2, 6.0)), min_size=2, max_size=8),
)
def test_a_parabola_walk_is_valid_where_its_cold_walk_is_whatever_newton_starts_from(
    dist, rel_h, links
):
    # A warm start (the last walk's steps) can send Newton past a turn of the distance while
    # the first crossing lies before it: the walk must still find that crossing.
    lengths, factors = [d for d, _ in links], [f for _, f in links]
    h = rel_h * dist
    steps = [0.0] * len(lengths)
    _, _, valid, ts = _chord_walk(0.5 * dist, h, dist, lengths, steps)
    guesses = [s * f for s, f in zip(steps, factors, strict=True)]
    _, _, warm_valid, warm_ts = _chord_walk(0.5 * dist, h, dist, lengths, guesses)
    assert warm_valid == valid
    if valid:
        np.testing.assert_allclose(warm_ts, ts, rtol=1e-12, atol=1e-12)


def test_first_crossing_before_a_turn_is_found_exactly_when_the_distance_reaches_d():
    # Rising pieces of random parabolas: the crossing before the turn where the distance gets
    # to d there (to rounding), the given step back where it does not (dense check).
    rng = np.random.default_rng(7)
    found = refused = 0
    for _ in range(20_000):
        if found >= 150 and refused >= 150:
            break
        px, py, tx = rng.uniform(0.1, 3.0), rng.uniform(0.5, 10.0), rng.uniform(0.1, 5.0)
        t, d = rng.uniform(0.0, 1.0), rng.uniform(0.05, 3.0)
        bx, by = tx - 2.0 * px, -2.0 * py
        vx, vy = 2.0 * (px + t * bx), 2.0 * (py + t * by)
        vv, vb, bb = vx * vx + vy * vy, vx * bx + vy * by, bx * bx + by * by
        disc = 9.0 * vb * vb - 8.0 * bb * vv
        if vb >= 0.0 or disc < 0.0:
            continue
        turn = (-3.0 * vb - math.sqrt(disc)) / (4.0 * bb)
        xs = np.linspace(0.0, turn, 2001)
        gaps = np.hypot(xs * vx + xs * xs * bx, xs * vy + xs * xs * by)
        s = first_crossing_before(2.0 * turn, turn, vv, vb, bb, d)
        if s < turn:
            found += 1
            assert np.hypot(s * vx + s * s * bx, s * vy + s * s * by) == pytest.approx(d, rel=1e-12)
            assert gaps[-1] >= d * (1.0 - 1e-9)
        else:
            refused += 1
            assert s == 2.0 * turn and gaps.max() < d * (1.0 + 1e-9)
    assert found >= 150 and refused >= 150


def test_a_warm_start_past_the_turn_still_finds_the_first_crossing():
    steps = [0.0] * 3
    t_tip, _, valid, ts = _chord_walk(0.5, 2.0, 1.0, [1.0] * 3, steps)
    assert valid
    guesses = [3.0 * s for s in steps]  # plain Newton from here ends past the turn
    warm_tip, _, warm_valid, warm_ts = _chord_walk(0.5, 2.0, 1.0, [1.0] * 3, guesses)
    assert warm_valid and warm_tip == pytest.approx(t_tip, rel=1e-13)
    np.testing.assert_allclose(warm_ts, ts, rtol=1e-13)
    np.testing.assert_allclose(guesses, steps, rtol=1e-12)  # the next walk starts right


# A chain and target whose parabola search (P1 at p1_along) had a warm walk end past a turn:
# the walk was called invalid, the search left the family and the solve returned an arc.
_OVERSHOT = (
    [
        [0.0, 0.0],
        [0.4924517084012963, 1.6445966178005444],
        [0.16302394102069517, 2.8422847776289735],
        [-0.8345583618763093, 3.4325202168022364],
    ],
    (-0.7936693974806182, 1.322516745233232),
    -0.08750888671659673,
)


def test_quadratic_holds_the_chain_where_a_warm_newton_went_past_a_turn():
    joints, target, along = _OVERSHOT
    problem = make_problem(joints, target)
    cand = quadratic_candidate(problem, bend_side(problem), along, 100)
    assert cand.converged and cand.curve == "quadratic"
    _exact(problem, cand.joints)
    cp = cand.control_points
    ts = _params_on_quadratic(cp, cand.joints)
    for i, d in enumerate(problem.lengths):  # every joint at its first crossing
        between = quadratic_bezier(cp, np.linspace(ts[i], ts[i + 1], 400)[1:-1])
        assert np.max(np.hypot(*(between - cand.joints[i]).T)) < d
    assert solve(joints, target, p1_along=along).curve == "quadratic"


@given(CONIC, st.lists(st.floats(0.1, 2.0), min_size=2, max_size=6))
def test_conic_walk_slope_is_the_derivative_of_the_tip_along_the_blend(conic, lengths):
    dist, _, rel_mid = conic
    lam = 0.6
    m, dm = rel_mid * dist, 1e-6 * dist
    walk = conic_walk(*blend_conic(m, dist, lam), dist, lengths, dq=blend_conic_slope(m, dist, lam))
    plus = conic_walk(*blend_conic(m + dm, dist, lam), dist, lengths)
    minus = conic_walk(*blend_conic(m - dm, dist, lam), dist, lengths)
    assume(walk.valid and plus.valid and minus.valid and walk.margin > 1e-3)
    assume(math.isfinite(plus.t_tip) and math.isfinite(minus.t_tip))
    numeric = (plus.t_tip - minus.t_tip) / (2 * dm)
    assert walk.slope == pytest.approx(numeric, rel=1e-4, abs=1e-6 / dist)


# --------------------------------------------------------------------------- blend


@pytest.mark.parametrize("rel_mid", [0.1, 0.3, 0.5, 0.8, 2.0])
def test_blend_is_the_parabola_at_zero_strength_and_the_circle_at_full(rel_mid):
    dist = 2.0
    m = rel_mid * dist
    assert blend_conic(m, dist, 0.0) == pytest.approx((0.5 * dist, 2.0 * m, 1.0))
    qx, qy, w = blend_conic(m, dist, 1.0)
    # The circle through (0, 0) and (D, 0) with mid-height m: centre (D/2, c), radius R.
    radius = (0.25 * dist * dist + m * m) / (2.0 * m)
    centre = (0.5 * dist, m - radius)
    points = np.array([conic_point(qx, qy, w, dist, t) for t in np.linspace(0, 1, 33)])
    np.testing.assert_allclose(np.hypot(*(points - centre).T), radius, rtol=1e-12)
    assert conic_point(qx, qy, w, dist, 0.5) == pytest.approx((0.5 * dist, m))


def test_circle_weight_is_the_cosine_of_half_the_arc_angle():
    dist = 2.0
    assert circle_weight(0.5 * dist, dist) == pytest.approx(0.0, abs=1e-15)  # the semicircle
    for theta in (0.5, 2.0, math.pi, 4.0, 6.0):
        m = 0.5 * dist * math.tan(0.25 * theta)
        assert circle_weight(m, dist) == pytest.approx(math.cos(0.5 * theta), abs=1e-12)


def test_blend_strength_is_off_with_margin_full_at_the_parabolas_end_and_monotone():
    assert blend_strength(BLEND_START, TALL_START) == 0.0
    assert blend_strength(1.0, 0.0) == 0.0
    assert blend_strength(BLEND_FULL, 0.0) == 1.0
    assert blend_strength(0.0, 0.0) == 1.0
    assert blend_strength(1.0, TALL_FULL) == 1.0
    margins = np.linspace(0.0, 1.0, 2001)
    by_margin = np.array([blend_strength(x, 0.0) for x in margins])
    assert np.all(np.diff(by_margin) <= 0.0)
    assert np.max(np.abs(np.diff(by_margin))) < 0.01  # continuous: no step in the ramp
    aspects = np.linspace(0.0, 3.0, 2001)
    by_aspect = np.array([blend_strength(1.0, x) for x in aspects])
    assert np.all(np.diff(by_aspect) >= 0.0) and np.max(np.abs(np.diff(by_aspect))) < 0.01


def test_blend_candidate_is_exact_between_the_parabolas_and_the_arcs_solutions():
    problem = make_problem(PAPER_JOINTS, (2.4, 0.0))
    quad = quadratic_candidate(problem, 1, 0.5, 100)
    arc = arc_candidate(problem, 1, 100)
    m_c = 0.5 * problem.distance * math.tan(0.25 * arc.info["arc_angle"])
    m_p = 0.5 * quad.info["p1_height"]
    for lam in (0.1, 0.5, 0.9):
        cand = blend_module.blend_candidate(problem, 1, lam, (m_c, m_p), 100)
        assert cand.curve == "blend" and cand.converged
        _exact(problem, cand.joints)
        assert min(m_c, m_p) < cand.info["mid_height"] < max(m_c, m_p)
        q, w = cand.info["conic"]["q"], cand.info["conic"]["weight"]
        np.testing.assert_allclose(q, w * cand.control_points[1], atol=1e-12)


def test_blend_refuses_a_tip_fit_on_walks_whose_crossings_are_not_valid():
    # At D = 1.9 the paper arm's near-parabola ends on the target only with a joint past a
    # turn of the distance (the safe-zone fold): a root of the residual, but not continuous.
    problem = make_problem(PAPER_JOINTS, (1.9, 0.0))
    before = conic_walk(*blend_conic(2.68, 1.9, 1e-3), 1.9, [1.0] * 5)
    after = conic_walk(*blend_conic(2.72, 1.9, 1e-3), 1.9, [1.0] * 5)
    assert not before.valid and not after.valid and before.t_tip > 1.0 > after.t_tip
    arc = arc_candidate(problem, 1, 100)
    m_c = 0.5 * problem.distance * math.tan(0.25 * arc.info["arc_angle"])
    cand = blend_module.blend_candidate(problem, 1, 1e-3, (m_c, 3.0), 100)
    assert cand.joints is None and not cand.converged


# --------------------------------------------------------------------------- arc


@pytest.mark.parametrize("target", [(0.0, 0.0), (0.3, 0.1), (1.0, 0.0), (2.0, 2.0), (4.0, 1.0)])
def test_arc_places_every_joint_on_one_circle_through_base_and_target(target):
    problem = make_problem(PAPER_JOINTS, target)
    cand = arc_candidate(problem, 1, 100)
    assert cand.joints is not None and cand.converged
    _exact(problem, cand.joints)
    arc = cand.info["arc"]
    radii = np.hypot(*(cand.joints - arc["center"]).T)
    np.testing.assert_allclose(radii, arc["radius"], rtol=1e-12)
    # The joints follow the arc in order: their angles advance monotonically along the sweep.
    angles = np.unwrap(np.arctan2(*(cand.joints - arc["center"]).T[::-1]))
    steps = np.diff(angles) * np.sign(arc["sweep"])
    assert np.all(steps > 0)
    assert angles[-1] - angles[0] == pytest.approx(arc["sweep"], abs=1e-9)


@pytest.mark.parametrize("target", [(0.3, 0.1), (2.0, 2.0)])
def test_arc_control_points_and_weight_describe_the_same_circle(target):
    problem = make_problem(PAPER_JOINTS, target)
    cand = arc_candidate(problem, 1, 100)
    assert cand.weight == pytest.approx(math.cos(0.5 * cand.info["arc_angle"]))
    points = rational_quadratic_bezier(cand.control_points, cand.weight, np.linspace(0, 1, 50))
    radii = np.hypot(*(points - cand.info["arc"]["center"]).T)
    np.testing.assert_allclose(radii, cand.info["arc"]["radius"], rtol=1e-9)


def test_arc_is_a_major_arc_with_negative_weight_close_to_the_base():
    problem = make_problem(PAPER_JOINTS, (0.3, 0.0))
    cand = arc_candidate(problem, 1, 100)
    assert cand.info["arc_angle"] > math.pi and cand.weight < 0


@pytest.mark.parametrize(
    "lengths", [(2.2636, 1.1595), (0.5, 2.5, 0.6, 0.4), (3.0, 1.0, 1.0), (1.0, 0.6, 0.6)]
)
def test_arc_holds_the_chain_exactly_down_to_the_arc_fold_distance_and_no_further(lengths):
    start = np.column_stack([np.zeros(len(lengths) + 1), np.concatenate([[0], np.cumsum(lengths)])])
    # The longest link a diameter: 2 asin(D / d_max) + pi + sum_others 2 asin(d_i / d_max) = 2 pi.
    d_max = max(lengths)
    d_af = d_max * math.cos(sum(math.asin(d / d_max) for d in lengths) - 0.5 * math.pi)
    for excess in (0.0, 1e-14, 1e-10, 1e-7, 1e-4, 1e-2):
        problem = make_problem(start, (d_af * (1 + excess), 0.0))
        cand = arc_candidate(problem, 1, 100)
        assert cand.joints is not None and cand.converged
        _exact(problem, cand.joints)
    below = make_problem(start, (d_af * (1 - 1e-9), 0.0))
    assert arc_candidate(below, 1, 100).joints is None


# --------------------------------------------------------------------------- bridge


@pytest.mark.parametrize("lengths", [(2.2636, 1.1595), (0.5, 2.5, 0.6, 0.4), (3.0, 1.0, 1.0)])
def test_arc_fold_distance_is_where_the_longest_link_becomes_a_diameter(lengths):
    start = np.column_stack([np.zeros(len(lengths) + 1), np.concatenate([[0], np.cumsum(lengths)])])
    d_af = arc_fold_distance(lengths)
    arc = arc_candidate(make_problem(start, (d_af, 0.0)), 1, 100)
    k = int(np.argmax(lengths))
    assert arc.info["arc"]["radius"] == pytest.approx(0.5 * lengths[k], rel=1e-9)
    chord = np.hypot(*(arc.joints[k + 1] - arc.joints[k]))
    assert chord == pytest.approx(2.0 * arc.info["arc"]["radius"], rel=1e-9)


def test_arc_fold_distance_is_none_when_an_arc_holds_every_distance():
    assert arc_fold_distance([1.0] * 5) is None
    assert arc_fold_distance([1.0, 1.0]) is None  # a tie for the longest: S >= pi / 2


@pytest.mark.parametrize("lengths", [(0.5, 2.5, 0.6, 0.4), (3.0, 1.0, 1.0), (1.0, 0.6, 0.6)])
def test_bridge_at_the_arc_fold_distance_is_the_arcs_last_pose(lengths):
    start = np.column_stack([np.zeros(len(lengths) + 1), np.concatenate([[0], np.cumsum(lengths)])])
    d_af = arc_fold_distance(lengths)
    arc = arc_candidate(make_problem(start, (d_af, 0.0)), 1, 100)
    bridge = bridge_candidate(make_problem(start, (d_af, 0.0)), 1, d_af)
    np.testing.assert_allclose(bridge.joints, arc.joints, atol=1e-9)
    assert len(arc_boundary_angles(list(lengths), d_af)) == len(lengths) - 2


@st.composite
def below_arc_fold(draw):
    start = draw(chains(min_links=3))
    problem = make_problem(start, (0.0, 0.0))
    d_af = arc_fold_distance(problem.lengths.tolist())
    assume(d_af is not None and d_af > problem.r_min)
    radius = draw(st.floats(problem.r_min, d_af))
    phi = draw(st.floats(-math.pi, math.pi))
    target = start[0] + radius * np.array([math.cos(phi), math.sin(phi)])
    problem = make_problem(start, target)
    assume(problem.r_min <= problem.distance <= d_af)
    return problem, d_af


@given(below_arc_fold(), st.sampled_from([1, -1]))
def test_bridge_is_exact_for_every_target_below_the_arc_fold_distance(case, side):
    problem, d_af = case
    cand = bridge_candidate(problem, side, d_af)
    np.testing.assert_array_equal(cand.joints[0], problem.base)
    _exact(problem, cand.joints)
    if problem.distance > 1e-6 * problem.total:
        u = (problem.target - problem.base) / problem.distance
        assert side * cross(u, cand.joints[1] - problem.base) >= -1e-12 * problem.total


# ------------------------------------------------------------------------- fold and boundary poses


@given(reachable())
def test_fold_is_exact_for_every_reachable_target(case):
    start, target, problem = case
    for side in (1, -1):
        cand = fold_candidate(problem, side)
        assert cand.curve == "fold" and cand.converged
        np.testing.assert_array_equal(cand.joints[0], start[0])
        _exact(problem, cand.joints)


@given(reachable())
def test_fold_puts_the_first_joint_on_the_requested_side(case):
    start, target, problem = case
    assume(problem.distance > 1e-6 * problem.total and problem.n_links > 1)
    u = (target - start[0]) / problem.distance
    left, right = fold_candidate(problem, 1), fold_candidate(problem, -1)
    assert cross(u, left.joints[1] - start[0]) >= -1e-12 * problem.total
    assert cross(u, right.joints[1] - start[0]) <= 1e-12 * problem.total


@given(reachable())
def test_fold_never_crosses_itself_strictly_inside_the_workspace(case):
    # The fold is the convex polygon of the links and the chord: its sides meet only at
    # shared joints (the old circle-circle fold crossed itself near the base).
    start, target, problem = case
    assume(has_free_pose(problem))
    for side in (1, -1):
        assert self_clearance(fold_candidate(problem, side).joints) > 0.0


@pytest.mark.parametrize(
    ("lengths", "target"),
    [
        ([3.0, 1.0, 1.0], (1.2, 0.3)),  # dominant first link: the centre lies outside
        ([1.0, 3.0, 1.0], (0.0, 1.1)),  # dominant middle link
        ([0.5, 0.5, 0.5, 2.5], (1.5, 0.2)),  # dominant last link
        ([1.0] * 5, (0.0, 0.3)),  # the paper's arm near its base (the issue-17 fold)
        ([1.0] * 5, (4.0, 0.1)),  # a minor arc, the chord the longest side
    ],
)
def test_fold_joints_lie_on_one_circle_in_order(lengths, target):
    start = np.column_stack([np.zeros(len(lengths) + 1), np.concatenate([[0], np.cumsum(lengths)])])
    problem = make_problem(start, target)
    joints = fold_candidate(problem, 1).joints
    _exact(problem, joints)
    # Circumcentre of three joints; every joint is on that circle.
    a, b, c = joints[0], joints[1], joints[-1]
    d = 2 * (a[0] * (b[1] - c[1]) + b[0] * (c[1] - a[1]) + c[0] * (a[1] - b[1]))
    ux = ((a @ a) * (b[1] - c[1]) + (b @ b) * (c[1] - a[1]) + (c @ c) * (a[1] - b[1])) / d
    uy = ((a @ a) * (c[0] - b[0]) + (b @ b) * (a[0] - c[0]) + (c @ c) * (b[0] - a[0])) / d
    radii = np.hypot(joints[:, 0] - ux, joints[:, 1] - uy)
    np.testing.assert_allclose(radii, radii[0], rtol=1e-9)
    assert self_clearance(joints) > 0.0


def test_straight_candidate_is_the_chain_stretched_toward_the_target():
    problem = make_problem(PAPER_JOINTS, (6.0, 8.0))
    joints = straight_candidate(problem).joints
    np.testing.assert_allclose(joints, np.arange(6)[:, None] * [0.6, 0.8], atol=1e-15)


def test_folded_candidate_reaches_the_inner_radius_toward_the_target():
    problem = make_problem([(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 5.0)], (0.0, -0.5))
    joints = folded_candidate(problem).joints
    np.testing.assert_allclose(link_lengths(joints), [3.0, 1.0, 1.0])
    np.testing.assert_allclose(joints[-1], (0.0, -1.0))


# --------------------------------------------------------------------------- selection


def test_exact_candidates_prefer_the_quadratic_then_the_blend_the_arc_and_the_bridge():
    far = make_problem(PAPER_JOINTS, (3.0, 2.0))
    cand, tried = exact_candidates(far, side=1, along=0.5, curve="auto", max_iter=100)
    assert cand.curve == "quadratic" and tried == []
    edge = make_problem(PAPER_JOINTS, (2.4, 0.0))  # the parabola holds, with a thin margin
    cand, tried = exact_candidates(edge, side=1, along=0.5, curve="auto", max_iter=100)
    assert cand.curve == "blend" and [c.curve for c in tried] == ["quadratic", "arc"]
    near = make_problem(PAPER_JOINTS, (0.1, 0.0))
    cand, tried = exact_candidates(near, side=1, along=0.5, curve="auto", max_iter=100)
    assert cand.curve == "arc" and [c.curve for c in tried] == ["quadratic"]
    dominant = make_problem([(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 5.0)], (1.05, 0.3))
    cand, tried = exact_candidates(dominant, side=1, along=0.5, curve="auto", max_iter=100)
    # Closer than D_af no arc holds the chain: the bridge fold, without trying the arc.
    assert cand.curve == "bridge" and [c.curve for c in tried] == ["quadratic"]


def test_exact_candidates_off_centre_keep_the_papers_order_and_the_fold():
    dominant = make_problem([(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 5.0)], (1.05, 0.3))
    cand, tried = exact_candidates(dominant, side=1, along=0.3, curve="auto", max_iter=100)
    assert cand.curve == "fold" and [c.curve for c in tried] == ["quadratic", "arc"]


def test_exact_candidates_with_a_forced_family_try_only_that_family():
    near = make_problem(PAPER_JOINTS, (0.1, 0.0))
    cand, tried = exact_candidates(near, side=1, along=0.5, curve="quadratic", max_iter=100)
    assert cand.joints is None and [c.curve for c in tried] == ["quadratic"]


def test_solutions_move_continuously_as_the_target_moves_along_a_ray_across_every_family():
    # A small move of the target moves the joints by a comparable amount, within a family
    # and where families meet: no joint jumps across the curve (the paper's fold in its safe
    # zone), and no seam (the old quadratic -> arc hand-over moved them by ~1.9 here).
    previous = None
    step = 0.01
    seen = set()
    for distance in np.arange(0.05, 4.99, step):
        problem = make_problem(PAPER_JOINTS, (distance * 0.8, distance * 0.6))
        cand, _ = exact_candidates(problem, side=1, along=0.5, curve="auto", max_iter=100)
        seen.add(cand.curve)
        if previous is not None:
            assert np.max(np.abs(cand.joints - previous.joints)) < 10 * step, distance
        previous = cand
    assert seen == {"quadratic", "blend", "arc"}
