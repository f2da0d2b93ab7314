"""A curve family's search ended on Newton's last step (:mod:`bezier_ik.carry`).

The parabola's and the blend's searches carry their last walk's joints to Newton's last height
instead of walking again, and start each walk from the last walk's steps moved along their
slopes. What users get must not change: every joint where a fresh walk at the final height puts
it, to rounding.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import batch_blend, solve, solve_batch
from bezier_ik import blend as blend_module
from bezier_ik import quadratic as quadratic_module
from bezier_ik.arc import arc_candidate
from bezier_ik.batch_conic import conic_walk as batch_conic_walk
from bezier_ik.blend import blend_conic
from bezier_ik.carry import (
    LAST_GAP,
    LAST_MOVE,
    LAST_STEP,
    PREDICT_STEP,
    carried,
    last_step,
    last_step_rows,
    predicted,
)
from bezier_ik.conic import conic_point, conic_walk
from bezier_ik.frame import EPS, frame
from bezier_ik.parabola import chord_walk
from bezier_ik.problem import make_problem
from bezier_ik.quadratic import _Walks, quadratic_candidate
from bezier_ik.scenes import PAPER_JOINTS

ROUNDING = 4e-15
"""A few units in the last place of the paper arm's coordinates (up to 5 link units)."""


def _targets(seed: int, n: int) -> np.ndarray:
    """``n`` seeded targets uniform by area over the paper arm's reachable disc."""
    rng = np.random.default_rng(seed)
    radius = 5.0 * np.sqrt(rng.uniform(0.0, 1.0, n))
    angle = rng.uniform(-math.pi, math.pi, n)
    return PAPER_JOINTS[0] + np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])


def _walked_again(result, target) -> np.ndarray:
    """The joints a fresh walk puts on the result's final curve (cold steps, no shortcut)."""
    problem = make_problem(PAPER_JOINTS, target)
    info = result.info
    fr = frame(problem, info["side"])
    lengths = problem.lengths.tolist()
    if result.curve == "quadratic":
        px, h = info["p1_along"] * fr.dist, info["p1_height"]
        *_, ts = chord_walk(px, h, fr.dist, lengths, [0.0] * len(lengths))
        local = ((2 * t * (1 - t) * px + t * t * fr.dist, 2 * t * (1 - t) * h) for t in ts)
    else:
        qx, qy, w = blend_conic(info["mid_height"], fr.dist, info["blend"])
        ts = conic_walk(qx, qy, w, fr.dist, lengths).ts
        local = (conic_point(qx, qy, w, fr.dist, t) for t in ts)
    return fr.points(local)


def test_every_parabola_and_blend_pose_is_where_a_fresh_walk_at_its_final_height_puts_it():
    seen = {"quadratic": 0, "blend": 0}
    for target in _targets(0, 3000):
        result = solve(PAPER_JOINTS, target)
        if result.curve not in seen:
            continue
        seen[result.curve] += 1
        again = _walked_again(result, target)
        assert np.max(np.abs(result.joints - again)) <= ROUNDING, (target, result.curve)
    assert seen["quadratic"] > 1500 and seen["blend"] > 150  # both families are exercised


def test_most_paper_arm_parabola_searches_end_on_newtons_last_step_without_a_confirming_walk(
    monkeypatch,
):
    carries = []
    carry = _Walks.carry

    def counted(self, h):
        carries.append(h)
        carry(self, h)

    monkeypatch.setattr(_Walks, "carry", counted)
    iterations = [
        r.iterations for r in (solve(PAPER_JOINTS, t) for t in _targets(1, 600))
        if r.curve == "quadratic"
    ]  # fmt: skip
    assert len(carries) >= 0.8 * len(iterations)
    # Three walks: the start, Newton's first step, and the walk its last step is carried from
    # (four walks where each search ended on a confirming walk).
    assert np.mean(np.array(iterations) <= 3) >= 0.8, np.bincount(iterations)


def test_last_step_takes_the_shortcut_only_where_the_measured_curvature_leaves_rounding():
    previous, step, h = 1e-4, 1e-9, 1.0
    bound = EPS * previous / step**2  # |slopes - before| up to this: t'' step^2 <= EPS
    assert last_step(step, h, previous, [0.0, 1.0], [0.0, 1.0 + 0.9 * bound])
    assert not last_step(step, h, previous, [0.0, 1.0], [0.0, 1.0 + 1.1 * bound])
    # Every joint counts, not only the tip.
    assert not last_step(step, h, previous, [0.0, 1.0 + 1.1 * bound, 1.0], [0.0, 1.0, 1.0])
    # No Newton step before to measure it: no shortcut, however flat the joints.
    assert not last_step(step, h, 0.0, [0.0, 1.0], [0.0, 1.0])
    # A step too large for the measure to hold: no shortcut.
    assert last_step(0.9 * LAST_STEP * h, h, 1e-3, [0.0, 1.0], [0.0, 1.0])
    assert not last_step(1.1 * LAST_STEP * h, h, 1e-3, [0.0, 1.0], [0.0, 1.0])
    # Slopes measured over too long a step (a secant, not t''): no shortcut.
    assert last_step(step, h, 0.9 * LAST_GAP * h, [0.0, 1.0], [0.0, 1.0])
    assert not last_step(step, h, 1.1 * LAST_GAP * h, [0.0, 1.0], [0.0, 1.0])


def test_last_step_rows_is_last_step_row_by_row():
    rng = np.random.default_rng(2)
    k = 400
    step = 10.0 ** rng.uniform(-12, -5, k)
    h = rng.uniform(0.1, 3.0, k)
    previous = np.where(rng.uniform(size=k) < 0.2, 0.0, 10.0 ** rng.uniform(-6, -1, k))
    before = [rng.normal(size=k) for _ in range(3)]
    slopes = [b + rng.normal(size=k) * 10.0 ** rng.uniform(-8, 2, k) for b in before]
    got = last_step_rows(step, h, previous, slopes, before)
    want = [
        last_step(step[i], h[i], previous[i], [s[i] for s in slopes], [b[i] for b in before])
        for i in range(k)
    ]
    assert got.tolist() == want
    assert 0 < sum(want) < k  # both answers occur


def _walk(px, h, dist, lengths, guesses):
    taus: list[float] = []
    *_, ts = chord_walk(px, h, dist, lengths, guesses, taus=taus)
    return ts, taus


def test_carried_joints_and_predicted_steps_are_off_by_the_square_of_the_height_change():
    px, dist, lengths = 2.0, 4.0, [1.0] * 5
    h = 1.3
    steps = [0.0] * 5
    ts, taus = _walk(px, h, dist, lengths, steps)
    for dh in (1e-3, 1e-4):
        steps_there = [0.0] * 5
        ts_there, _ = _walk(px, h + dh, dist, lengths, steps_there)
        carried_off = np.max(np.abs(np.subtract(carried(ts, taus, dh), ts_there)))
        predicted_off = np.max(np.abs(np.subtract(predicted(steps, taus, dh), steps_there)))
        plain_off = np.max(np.abs(np.subtract(steps, steps_there)))
        assert carried_off <= 10 * dh**2 and predicted_off <= 10 * dh**2
        assert predicted_off <= 0.05 * plain_off  # the slopes' first-order term is gone


def test_each_walk_after_a_valid_one_starts_from_its_steps_moved_along_their_slopes(monkeypatch):
    starts = []

    def recording(px, py, tx, lengths, guesses, **kwargs):
        starts.append(list(guesses))
        return chord_walk(px, py, tx, lengths, guesses, **kwargs)

    monkeypatch.setattr(quadratic_module, "chord_walk", recording)
    walks = _Walks(2.0, 4.0, [1.0] * 5, [0.0] * 5)
    walks(1.3)
    steps, taus = list(walks.guesses), list(walks.taus)
    walks(1.31)
    assert starts[1] == pytest.approx(predicted(steps, taus, 1.31 - 1.3), abs=0.0)
    assert starts[1] != steps
    # A large change of height (a doubling or a bisection): the steps start as they were.
    steps = list(walks.guesses)
    far = 1.31 * (1.0 + 1.5 * PREDICT_STEP)
    walks(far)
    assert starts[2] == steps


def test_the_curvature_is_measured_only_between_two_consecutive_valid_walks():
    px, dist, lengths = 0.5, 1.0, [1.0] * 5
    assert not chord_walk(px, 1.58, dist, lengths, [0.0] * 5)[2]  # an invalid walk there
    walks = _Walks(px, dist, lengths, [0.0] * 5)
    walks(1.2)
    assert walks.gap == 0.0  # nothing before it
    walks(1.25)
    assert walks.gap == pytest.approx(0.05) and len(walks.before) == 6
    walks(1.58)  # invalid: the valid walks around it are not consecutive
    walks(1.3)
    assert walks.gap == 0.0
    walks(1.31)
    assert walks.gap == pytest.approx(0.01)


def test_the_blend_measures_curvature_only_between_two_consecutive_valid_walks(monkeypatch):

    problem = make_problem(PAPER_JOINTS, (2.4, 0.0))
    m_c = 0.5 * problem.distance * math.tan(0.25 * arc_candidate(problem, 1, 100).info["arc_angle"])
    m_p = 0.5 * quadratic_candidate(problem, 1, 0.5, 100).info["p1_height"]
    calls, gaps = [], []

    def second_walk_invalid(*args, **kwargs):
        walk = conic_walk(*args, **kwargs)
        calls.append(walk)
        return walk._replace(valid=False) if len(calls) == 2 else walk

    def recording(step, h, gap, slopes, before):
        gaps.append((len(calls), gap))
        return last_step(step, h, gap, slopes, before)

    monkeypatch.setattr(blend_module, "conic_walk", second_walk_invalid)
    monkeypatch.setattr(blend_module, "last_step", recording)
    cand = blend_module.blend_candidate(problem, 1, 0.5, (m_c, m_p), 100)
    assert cand.converged and len(calls) >= 4
    seen = dict(gaps)
    assert seen[1] == 0.0 and seen[3] == 0.0  # nothing before; only an invalid walk before
    assert seen[4] > 0.0  # two valid walks in a row


def test_the_batch_blend_measures_curvature_only_between_two_consecutive_valid_walks(
    monkeypatch,
):

    calls, gaps = [], []

    def second_walk_invalid(*args, **kwargs):
        walk = batch_conic_walk(*args, **kwargs)
        calls.append(walk)
        return walk._replace(valid=np.zeros_like(walk.valid)) if len(calls) == 2 else walk

    def recording(step, h, gap, slopes, before):
        gaps.append((len(calls), gap.copy()))
        return last_step_rows(step, h, gap, slopes, before)

    monkeypatch.setattr(batch_blend, "conic_walk", second_walk_invalid)
    monkeypatch.setattr(batch_blend, "last_step_rows", recording)
    targets = PAPER_JOINTS[0] + np.column_stack([np.linspace(2.3, 2.5, 60), np.zeros(60)])
    assert all(solve(PAPER_JOINTS, t).curve == "blend" for t in targets[::10])
    solve_batch(PAPER_JOINTS, targets)
    seen = dict(gaps)
    assert not np.any(seen[1]) and not np.any(seen[3])  # nothing, or an invalid walk, before
    assert np.all(seen[4] > 0.0)  # two valid walks in a row


def test_a_carry_moves_no_joint_further_than_last_move_however_flat_its_slopes():
    step, h, gap = 1e-9, 1.0, 1e-4
    big = 2.0 * LAST_MOVE / step  # equal slopes (no curvature), but a move of 2 LAST_MOVE
    assert not last_step(step, h, gap, [0.0, big], [0.0, big])
    assert last_step(step, h, gap, [0.0, 0.5 * big], [0.0, 0.5 * big])
    rows = last_step_rows(
        np.full(2, step), np.full(2, h), np.full(2, gap),
        [np.zeros(2), np.array([big, 0.5 * big])], [np.zeros(2), np.array([big, 0.5 * big])],
    )  # fmt: skip
    assert rows.tolist() == [False, True]


def test_a_predicted_start_that_is_not_positive_and_finite_is_a_cold_start():
    steps = [0.3, 0.3, 0.3]
    slopes = [0.0, 1e308, -1e308, math.nan]  # overflow, a negative step, NaN
    assert predicted(steps, slopes, 10.0) == [0.0, 0.0, 0.0]
    assert predicted(steps, [0.0, 0.1, 0.2, 0.3], 0.01) == pytest.approx([0.301, 0.301, 0.301])
