"""The numpy batch FABRIK: row by row the answer of bezier_ik.fabrik, converged rows left alone."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_batch import DOMINANT, FIG10B, TOTAL, _mixed_targets, mixed_batches

from bezier_ik import (
    Capsule,
    Floor,
    InvalidChainError,
    InvalidOptionError,
    Status,
    fabrik,
    fabrik_batch,
)
from bezier_ik.batch_measure import clearances
from bezier_ik.obstacles import clearance
from bezier_ik.scenes import PAPER_JOINTS


def assert_agrees_with_fabrik(result, joints, targets, *, exact=True, **kwargs):
    """Row by row: fabrik's status, the tip within tolerance when reached; with ``exact``, also
    fabrik's iterations and pose (to rounding), which ill-conditioned rows need not give."""
    assert len(result) == len(targets)
    for i, target in enumerate(targets):
        start = joints if np.ndim(joints) == 2 else joints[i]
        ref = fabrik(start, target, **kwargs)
        row = result[i]
        total = float(np.linalg.norm(np.diff(start, axis=0), axis=1).sum())
        tol = kwargs.get("tol") or 2e-7 * total
        assert row.status is ref.status, (i, target)
        if row.reached:
            assert row.error <= tol and row.link_error <= tol
        assert row.curve is None and row.control_points is None and row.solver == "fabrik"
        if not exact:
            continue
        assert row.iterations == ref.iterations, (i, target)
        assert np.abs(row.joints - ref.joints).max() <= 1e-9 * total, (i, target)
        assert row.error == pytest.approx(ref.error, abs=1e-12 * total)
        if math.isinf(ref.clearance):
            assert row.clearance == ref.clearance
        else:
            assert row.clearance == pytest.approx(ref.clearance, abs=1e-12 * total)


@given(mixed_batches())
def test_random_chains_agree_with_fabrik_row_by_row(batch):
    # Not `exact`: a target on the base of a straight chain is ill-conditioned for FABRIK (the
    # last bits of a square root decide the pose it folds into), so only the status and the
    # tolerance are promised on random rows; the paper's arm below is checked exactly.
    joints, targets, _ = batch
    assert_agrees_with_fabrik(fabrik_batch(joints, targets), joints, targets, exact=False)


def test_the_paper_arm_over_every_kind_of_target_agrees_with_fabrik():
    targets = _mixed_targets(np.random.default_rng(20), n=80)
    result = fabrik_batch(PAPER_JOINTS, targets)
    assert_agrees_with_fabrik(result, PAPER_JOINTS, targets)
    assert result.iterations.max() > 10 * max(1, np.median(result.iterations))  # a long tail


def test_rows_that_converge_early_stop_while_slow_rows_go_on():
    # Near full reach FABRIK needs hundreds of iterations; the near-base row needs a few.
    targets = np.array([(2.0, 2.0), (4.9, 0.9), (1.0, 1.0), (3.5, 3.5)])
    result = fabrik_batch(PAPER_JOINTS, targets)
    ref = [fabrik(PAPER_JOINTS, t) for t in targets]
    assert result.iterations.tolist() == [r.iterations for r in ref]
    assert result.iterations[0] < 20 < 500 < result.iterations[1]
    assert result.seconds[1] > 10 * result.seconds[0] > 0.0  # the slow row carries its time


def test_dominant_link_chains_are_unreachable_inside_the_inner_disc_as_in_fabrik():
    targets = np.array([(0.3, 0.2), (1.0, 0.5), (2.0, 2.0), (0.0, 4.5), (0.0, 9.0)])
    result = fabrik_batch(DOMINANT, targets)
    assert_agrees_with_fabrik(result, DOMINANT, targets)
    assert result[0].status is Status.UNREACHABLE and result[4].status is Status.UNREACHABLE


def test_a_target_on_a_joint_takes_fabriks_coincident_joint_step():
    # Target (0, 4) is joint 4 of the straight arm: the first forward step has zero length.
    targets = np.array([(0.0, 4.0), (0.0, 3.0), (1.0, 1.0)])
    assert_agrees_with_fabrik(fabrik_batch(PAPER_JOINTS, targets), PAPER_JOINTS, targets)


@pytest.mark.parametrize(
    "options", [{"tol": 1e-10}, {"max_iter": 3}, {"tol": 1e-3, "max_iter": 50}]
)
def test_fabriks_options_give_fabriks_answers(options):
    targets = _mixed_targets(np.random.default_rng(21), n=24)
    result = fabrik_batch(PAPER_JOINTS, targets, **options)
    assert_agrees_with_fabrik(result, PAPER_JOINTS, targets, **options)
    if options.get("max_iter") == 3:
        assert (result.status == 3).any() and result.iterations.max() == 3


def test_obstacles_are_measured_not_avoided_like_fabrik():
    obstacles = (*FIG10B.obstacles, Capsule((2.0, 0.5), (3.0, 1.0), 0.2), Floor(0.0))
    targets = np.vstack([FIG10B.target, _mixed_targets(np.random.default_rng(22), n=24)])
    kwargs = {"obstacles": obstacles, "link_radius": 0.05}
    result = fabrik_batch(PAPER_JOINTS, targets, **kwargs)
    assert_agrees_with_fabrik(result, PAPER_JOINTS, targets, **kwargs)
    assert (result.status == 2).any()  # some reached poses collide: BLOCKED, as fabrik says


def test_batch_clearance_is_the_clearance_of_each_pose():
    rng = np.random.default_rng(23)
    poses = PAPER_JOINTS + rng.normal(0.0, 0.6, (50, 6, 2))
    poses[:, 0] = PAPER_JOINTS[0]
    obstacles = (Capsule.disc((1.0, 2.0), 0.3), Capsule((-1, 1), (-2, 3), 0.1), Floor(-0.2))
    got = clearances(poses, obstacles, 0.05)
    want = [clearance(p, obstacles, 0.05) for p in poses]
    np.testing.assert_allclose(got, want, atol=1e-12)
    assert (got < 0).any() and (got > 0).any()


def test_answers_do_not_depend_on_the_chunk_size():
    targets = _mixed_targets(np.random.default_rng(24), n=30)
    whole = fabrik_batch(PAPER_JOINTS, targets)
    for size in (1, 11):
        part = fabrik_batch(PAPER_JOINTS, targets, chunk_size=size)
        np.testing.assert_array_equal(part.joints, whole.joints)
        np.testing.assert_array_equal(part.iterations, whole.iterations)
        np.testing.assert_array_equal(part.status, whole.status)


def test_every_row_goes_through_the_vectorised_backend(monkeypatch):
    calls = []
    monkeypatch.setattr(
        "bezier_ik.batch._reference", lambda solver, chunk, rows, *a: calls.append(len(rows))
    )
    fabrik_batch(PAPER_JOINTS, _mixed_targets(np.random.default_rng(25), n=16), chunk_size=8)
    assert calls and set(calls) == {0}  # nothing left for the row-by-row path


@given(st.integers(1, 4))
def test_bad_rows_and_options_raise_fabriks_errors(row):
    joints = np.repeat(PAPER_JOINTS[None], 5, axis=0)
    joints[row, 2] = joints[row, 1]
    with pytest.raises(InvalidChainError, match=f"^row {row}: joints: expected links of positive"):
        fabrik_batch(joints, np.ones((5, 2)))
    with pytest.raises(InvalidOptionError, match="fabrik: tol expected a number > 0"):
        fabrik_batch(PAPER_JOINTS, np.ones((5, 2)), tol=0.0)
    with pytest.raises(InvalidOptionError, match="unknown option 'curve'"):
        fabrik_batch(PAPER_JOINTS, np.ones((5, 2)), curve="arc")


def test_rows_exactly_at_full_reach_are_stretched_as_in_fabrik():
    # A chain whose link lengths sum one ulp higher in numpy than in fabrik's exact sum, and
    # a target at exactly fabrik's length: fabrik stretches the arm (no iteration).
    chain = np.array([
        (0.0, 0.0), (0.5618127686646354, 1.1671258372665556),
        (0.060510059304397346, 2.95995224113134), (0.1555530094938824, 2.028069837059194),
        (0.8050932822693092, 3.82818902480004), (1.3856865718633997, 4.702829389680262),
    ])  # fmt: skip
    total = 7.057139716733315
    assert np.linalg.norm(np.diff(chain, axis=0), axis=1).sum() > total
    targets = np.array([(total, 0.0), (0.0, total), (3.0, 4.0)])
    joints = np.repeat(chain[None], 3, axis=0)
    result = fabrik_batch(joints, targets)
    assert_agrees_with_fabrik(result, joints, targets)
    assert result.iterations[:2].tolist() == [0, 0]
    shared = fabrik_batch(PAPER_JOINTS, [(0.0, TOTAL), (3.0, 4.0)])
    assert shared.iterations.tolist() == [0, 0] and shared.reached.all()
