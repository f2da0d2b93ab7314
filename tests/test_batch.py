"""solve_batch and BatchResult: row i is solve's result for row i, chunked, bad rows named."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import batch_rows

import bezier_ik
from bezier_ik import (
    STATUS_CODES,
    BatchResult,
    Capsule,
    Floor,
    InvalidChainError,
    InvalidObstacleError,
    InvalidOptionError,
    InvalidTargetError,
    Status,
    solve,
    solve_batch,
    solve_batch_chunks,
)
from bezier_ik import batch as batch_module
from bezier_ik.batch import result_bytes, run_batch, solve_rows
from bezier_ik.batch_result import KNOWN_CURVES, STATUSES
from bezier_ik.chain import forward_kinematics
from bezier_ik.scenes import PAPER_JOINTS, PAPER_OBSTACLE_SCENES

TOTAL = 5.0
FIG10B = PAPER_OBSTACLE_SCENES[1]
DOMINANT = np.array([(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 4.5)])  # r_min = 3.0 - 1.5 = 1.5


def _mixed_targets(rng, n=40, total=TOTAL):
    """Every kind of row: reachable, near the base, near and on the boundary, beyond reach."""
    radius = np.concatenate(
        [
            rng.uniform(0.0, total, n),  # anywhere reachable
            rng.uniform(0.0, 0.2 * total, n // 4),  # near the base
            rng.uniform(0.97, 1.0, n // 4) * total,  # near the boundary
            [total, 0.0],  # on the boundary, on the base
            rng.uniform(1.05, 2.0, n // 4) * total,  # beyond reach
        ]
    )
    angle = rng.uniform(-math.pi, math.pi, len(radius))
    return np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])


def assert_row_is_solve(row, ref, total):
    """The contract of `result[i]`: solve's status and curve, joints within 1e-9 of L."""
    assert row.status is ref.status
    assert row.curve == ref.curve
    assert row.solver == ref.solver
    assert np.abs(row.joints - ref.joints).max() <= 1e-9 * total
    assert row.error == pytest.approx(ref.error, abs=1e-9 * total)
    assert row.link_error == pytest.approx(ref.link_error, abs=1e-9 * total)
    assert row.iterations == ref.iterations
    if math.isinf(ref.clearance):
        assert row.clearance == ref.clearance
    else:
        assert row.clearance == pytest.approx(ref.clearance, abs=1e-9 * total)
    if ref.control_points is None:
        assert row.control_points is None
    else:
        assert np.abs(row.control_points - ref.control_points).max() <= 1e-9 * total


def _check_rows(result, joints, targets, total, **kwargs):
    assert len(result) == len(targets)
    for i, target in enumerate(targets):
        start = joints if np.ndim(joints) == 2 else joints[i]
        assert_row_is_solve(result[i], solve(start, target, **kwargs), total)


# ---------------------------------------------------------------------------- same as solve


def test_every_row_of_a_mixed_batch_is_solves_result():
    targets = _mixed_targets(np.random.default_rng(3))
    result = solve_batch(PAPER_JOINTS, targets)
    _check_rows(result, PAPER_JOINTS, targets, TOTAL)
    counts = result.counts()
    assert counts[Status.REACHED] > 0 and counts[Status.UNREACHABLE] > 0
    assert {"quadratic", "arc", "straight"} <= set(result.curve.tolist())


def test_rows_with_obstacles_take_solves_search_and_get_its_status():
    rng = np.random.default_rng(4)
    targets = np.vstack([FIG10B.target, FIG10B.target + rng.normal(0, 0.3, (12, 2))])
    kwargs = {"obstacles": FIG10B.obstacles + (Floor(),), "link_radius": FIG10B.link_radius}
    result = solve_batch(PAPER_JOINTS, targets, **kwargs)
    _check_rows(result, PAPER_JOINTS, targets, TOTAL, **kwargs)
    assert np.isfinite(result.clearance).all()
    assert result[0].reached and result[0].clearance >= 0.0  # the paper's Fig. 10 b) scene


def test_dominant_link_rows_inside_the_inner_disc_are_unreachable_as_in_solve():
    total = 4.5
    targets = _mixed_targets(np.random.default_rng(5), n=24, total=total)
    targets = np.vstack([targets, [(0.5, 0.0), (1.4, 0.3), (1.5, 0.0)]])  # in and on the disc
    result = solve_batch(DOMINANT, targets)
    _check_rows(result, DOMINANT, targets, total)
    assert result[len(targets) - 3].status is Status.UNREACHABLE


@st.composite
def mixed_batches(draw):
    """One m, then rows each with its own random chain and a target of a random kind."""
    m = draw(st.integers(2, 7))
    rows, targets, totals = zip(
        *(draw(batch_rows(m)) for _ in range(draw(st.integers(1, 5)))), strict=True
    )
    return np.array(rows), np.array(targets), max(totals)


@given(mixed_batches(), st.booleans())
def test_random_chains_in_mixed_batches_match_solve_row_by_row(batch, with_obstacle):
    joints, targets, total = batch
    kwargs = {}
    if with_obstacle:  # one disc halfway to the first target: some rows search, some do not
        centre = 0.5 * (joints[0, 0] + targets[0])
        kwargs = {"obstacles": [Capsule.disc(centre, 0.05 * total)], "link_radius": 0.01}
    result = solve_batch(joints, targets, **kwargs)
    _check_rows(result, joints, targets, total, **kwargs)


@pytest.mark.parametrize(
    ("options", "obstacles"),
    [
        ({"tol": 1e-9, "max_iter": 30}, ()),
        ({"side": "right", "p1_along": 0.35}, ()),
        ({"curve": "arc"}, ()),
        ({"curve": "quadratic"}, ()),
        ({"min_clearance": 0.02, "search": True}, FIG10B.obstacles),
        ({"search": False}, FIG10B.obstacles),
    ],
)
def test_every_option_solve_takes_gives_solves_answer(options, obstacles):
    targets = np.vstack([_mixed_targets(np.random.default_rng(6), n=12), FIG10B.target])
    kwargs = {"obstacles": obstacles, "link_radius": 0.05, **options}
    _check_rows(
        solve_batch(PAPER_JOINTS, targets, **kwargs), PAPER_JOINTS, targets, TOTAL, **kwargs
    )


def test_options_reach_every_row_unchanged():
    seen = []

    def spy(joints, target, **kwargs):
        seen.append(kwargs)
        return solve(joints, target, obstacles=kwargs["obstacles"], tol=kwargs["tol"])

    options = {"tol": 1e-9, "future_option": ((-1.0, 1.0),) * 5}
    run = run_batch(spy, "spy", PAPER_JOINTS, [(1, 1), (2, 2)], options=options)
    list(run[1])
    assert len(seen) == 3  # the options check, then one call per row
    assert all(kw["future_option"] == options["future_option"] and kw["tol"] == 1e-9 for kw in seen)


# ---------------------------------------------------------------------------- the container


def test_indexing_iteration_and_slices_follow_rotation():
    targets = np.array([(1.0, 1.0), (9.0, 0.0), (2.0, 4.0), (0.0, 0.5)])
    result = solve_batch(PAPER_JOINTS, targets)
    assert len(result) == 4
    rows = list(result)
    assert [r.status for r in rows] == result.statuses()
    assert result[-1].status is rows[3].status and np.array_equal(result[-1].joints, rows[3].joints)
    part = result[1:3]
    assert isinstance(part, BatchResult) and len(part) == 2
    assert part[0].status is Status.UNREACHABLE and np.array_equal(part.joints, result.joints[1:3])
    masked = result[result.reached]
    assert len(masked) == int(result.reached.sum()) and all(r.reached for r in masked)
    picked = result[[3, 0]]
    assert np.array_equal(picked.error, result.error[[3, 0]])
    with pytest.raises(IndexError, match="expected -4 <= i < 4, got 4"):
        result[4]


def test_arrays_are_read_only_and_rows_are_copies():
    result = solve_batch(PAPER_JOINTS, [(1.0, 2.0), (3.0, 1.0)])
    for name, array in result.arrays().items():
        assert not array.flags.writeable, name
    row = result[0]
    assert not np.shares_memory(row.joints, result.joints)
    assert not np.shares_memory(result[0:1].joints, result.joints)


def test_status_codes_are_the_documented_integers():
    assert [STATUS_CODES[s] for s in (Status.REACHED, Status.UNREACHABLE, Status.BLOCKED,
                                      Status.NOT_CONVERGED)] == [0, 1, 2, 3]  # fmt: skip
    assert set(STATUSES) == set(Status) and all(STATUSES[c] is s for s, c in STATUS_CODES.items())
    result = solve_batch(PAPER_JOINTS, [(1.0, 1.0), (7.0, 0.0)])
    assert result.status.tolist() == [0, 1]
    assert result.status.dtype == np.int8
    assert result.reached.tolist() == [True, False]


def test_curve_codes_decode_to_each_rows_family():
    targets = _mixed_targets(np.random.default_rng(7), n=20)
    result = solve_batch(PAPER_JOINTS, targets)
    assert result.curve_names[: len(KNOWN_CURVES) + 1] == (None, *KNOWN_CURVES)
    assert result.curve.tolist() == [solve(PAPER_JOINTS, t).curve for t in targets]
    assert result.curve_names[result.curve_code[0]] == result[0].curve
    counts = result.curve_counts()
    assert sum(counts.values()) == len(targets)
    assert all(counts[name] == result.curve.tolist().count(name) for name in counts)


def test_fabrik_rows_have_no_curve_and_no_control_points():
    result = solve_rows("fabrik", PAPER_JOINTS, [(1.0, 1.0), (2.0, 2.0)])
    assert result.control_points is not None  # the generic path keeps room for them
    assert result[0].control_points is None and result[0].curve is None
    assert result.curve.tolist() == [None, None] and result.solver == "fabrik"


def test_an_empty_batch_is_an_empty_result():
    result = solve_batch(PAPER_JOINTS, np.zeros((0, 2)))
    assert len(result) == 0 and result.joints.shape == (0, 6, 2) and list(result) == []
    assert "empty" in repr(result)


def test_one_row_per_chain_solves_each_rows_own_chain():
    lengths = np.array([(1.0, 1.0, 1.0), (0.5, 2.0, 0.5), (3.0, 0.2, 0.2)])
    joints = np.array([forward_kinematics((i, -i), ls, (0.3, -0.2, 0.1)) for i, ls in
                       enumerate(lengths)])  # fmt: skip
    targets = joints[:, 0] + np.array([(1.5, 1.5), (0.0, 2.0), (-2.0, 1.5)])
    result = solve_batch(joints, targets)
    _check_rows(result, joints, targets, 3.4)
    drift = np.abs(np.linalg.norm(np.diff(result.joints, axis=1), axis=2) - lengths)
    assert drift.max() <= 1e-12


# ---------------------------------------------------------------------------- chunks, memory


def test_answers_do_not_depend_on_the_chunk_size():
    targets = _mixed_targets(np.random.default_rng(8), n=24)
    whole = solve_batch(PAPER_JOINTS, targets)
    for size in (1, 7, len(targets) - 1):
        part = solve_batch(PAPER_JOINTS, targets, chunk_size=size)
        for name, array in whole.arrays().items():
            if name != "seconds":
                np.testing.assert_array_equal(getattr(part, name), array, err_msg=name)
        assert part.curve.tolist() == whole.curve.tolist()


def test_no_chunk_holds_more_rows_than_chunk_size(monkeypatch):
    sizes = []
    reference = batch_module._reference

    def recording(solver, chunk, rows, out, options):
        sizes.append((len(chunk), len(out), len(rows)))
        reference(solver, chunk, rows, out, options)

    monkeypatch.setattr(batch_module, "_reference", recording)
    targets = _mixed_targets(np.random.default_rng(9), n=40)
    solve_batch(PAPER_JOINTS, targets, chunk_size=16)
    assert [s[0] for s in sizes] == [16] * (len(targets) // 16) + [len(targets) % 16]
    # Each buffer is one chunk's, not the batch's; the vectorised backend took some rows first.
    assert all(c == o >= r for c, o, r in sizes)


def test_backends_see_at_most_chunk_size_rows_and_leave_the_rest_to_the_reference():
    seen = []

    def half(chunk, rows, out, options):  # solves the even rows, leaves the odd ones
        seen.append(len(rows))
        even = rows[rows % 2 == 0]
        for i in even.tolist():
            out.put(i, solve(chunk.joints[i], chunk.targets[i]), 0.0)
        return even

    targets = _mixed_targets(np.random.default_rng(10), n=20)
    run = run_batch(solve, "bezier", PAPER_JOINTS, targets, chunk_size=8, backends=(half,))
    result = batch_module.assemble(run, "bezier")
    assert max(seen) <= 8 and sum(seen) == len(targets)
    _check_rows(result, PAPER_JOINTS, targets, TOTAL)


def test_chunks_stream_in_order_after_the_whole_batch_is_checked(monkeypatch):
    calls = []
    monkeypatch.setattr(batch_module, "solve", lambda *a, **k: calls.append(a) or solve(*a, **k))
    targets = np.vstack([_mixed_targets(np.random.default_rng(11), n=12), [(np.inf, 0.0)]])
    with pytest.raises(InvalidTargetError, match=f"row {len(targets) - 1}:"):
        solve_batch_chunks(PAPER_JOINTS, targets, chunk_size=4)
    assert calls == []  # no row solved before the bad last row was found
    chunks = list(solve_batch_chunks(PAPER_JOINTS, targets[:-1], chunk_size=4))
    n = len(targets) - 1
    assert [len(c) for c in chunks] == [4] * (n // 4) + ([n % 4] if n % 4 else [])
    joined = np.concatenate([c.joints for c in chunks])
    np.testing.assert_array_equal(joined, solve_batch(PAPER_JOINTS, targets[:-1]).joints)


def test_result_bytes_counts_the_results_arrays():
    result = solve_batch(PAPER_JOINTS, _mixed_targets(np.random.default_rng(12), n=8))
    used = sum(a.nbytes for a in result.arrays().values())
    assert used == result_bytes(len(result), 6)
    # The paper's arm: 96 B of joints, 48 of control points, 42 of per-row values.
    assert result_bytes(1, 6) == 194 and result_bytes(1, 6, control_points=False) == 146


# ---------------------------------------------------------------------------- bad input


def _row_message(exc):
    return str(exc).split(": ", 1)[1]


@pytest.mark.parametrize("bad", [(np.nan, 1.0), (1.0, np.inf)])
def test_a_bad_target_row_raises_solves_error_naming_the_row(bad):
    targets = np.array([(1.0, 1.0)] * 5 + [bad] + [(2.0, 2.0)] * 3)
    with pytest.raises(InvalidTargetError) as info:
        solve_batch(PAPER_JOINTS, targets, chunk_size=4)
    assert str(info.value).startswith("row 5: ") and info.value.row == 5
    with pytest.raises(InvalidTargetError) as single:
        solve(PAPER_JOINTS, bad)
    assert _row_message(info.value) == str(single.value)


@pytest.mark.parametrize(
    "fault",
    [
        lambda chain: chain.__setitem__(3, chain[2]),  # a zero-length link
        lambda chain: chain.__setitem__((1, 0), np.nan),
        lambda chain: chain.__setitem__((4, 1), -np.inf),
    ],
)
def test_a_bad_chain_row_raises_solves_error_naming_the_row(fault):
    joints = np.repeat(PAPER_JOINTS[None], 9, axis=0)
    fault(joints[6])
    with pytest.raises(InvalidChainError) as info:
        solve_batch(joints, np.full((9, 2), 2.0), chunk_size=4)
    assert info.value.row == 6 and str(info.value).startswith("row 6: ")
    with pytest.raises(InvalidChainError) as single:
        solve(joints[6], (2.0, 2.0))
    assert _row_message(info.value) == str(single.value)


@pytest.mark.parametrize(
    ("joints", "targets", "error", "match"),
    [
        (PAPER_JOINTS, (1.0, 2.0), InvalidTargetError, r"shape \(N, 2\).*wrap it"),
        (PAPER_JOINTS, np.zeros((3, 3)), InvalidTargetError, r"got shape \(3, 3\)"),
        (PAPER_JOINTS, "targets", InvalidTargetError, "expected"),
        (np.zeros((4, 6, 2)), np.zeros((3, 2)), InvalidChainError, r"\(3, m, 2\).*\(4, 6, 2\)"),
        (np.zeros((3, 1, 2)), np.zeros((3, 2)), InvalidChainError, "m >= 2"),
        ([(0, 0)], np.zeros((3, 2)), InvalidChainError, "at least 2 joints"),
        ([[0, 0], [0, 0]], np.zeros((1, 2)), InvalidChainError, "positive length"),
    ],
)
def test_bad_shapes_raise_clear_errors(joints, targets, error, match):
    with pytest.raises(error, match=match):
        solve_batch(joints, targets)


def test_bad_obstacles_options_and_chunk_sizes_raise_as_solve_does():
    targets = [(1.0, 1.0)]
    with pytest.raises(InvalidObstacleError, match="link_radius"):
        solve_batch(PAPER_JOINTS, targets, link_radius=-0.1)
    with pytest.raises(InvalidObstacleError, match="Capsule or Floor"):
        solve_batch(PAPER_JOINTS, targets, obstacles=[(1, 2)])
    with pytest.raises(InvalidOptionError, match="unknown option 'bogus'"):
        solve_batch(PAPER_JOINTS, targets, bogus=1)
    with pytest.raises(InvalidOptionError, match="curve expected one of"):
        solve_batch(PAPER_JOINTS, np.zeros((0, 2)), curve="spline")  # checked without rows too
    for size in (0, 1.5, True):
        with pytest.raises(InvalidOptionError, match="chunk_size expected an integer >= 1"):
            solve_batch(PAPER_JOINTS, targets, chunk_size=size)
    assert issubclass(InvalidOptionError, bezier_ik.BezierIKError)
