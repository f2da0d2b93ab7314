"""The vectorised Bezier backend: its rows are solve's to the last bit, the rest go to solve."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import batch_rows

from bezier_ik import Capsule, Status, batch_conic, batch_parabola, solve, solve_batch
from bezier_ik.batch import BEZIER_BACKENDS
from bezier_ik.batch_bezier import TALLY, bezier_backend
from bezier_ik.batch_input import validate_batch
from bezier_ik.batch_result import BatchArrays
from bezier_ik.chain import forward_kinematics
from bezier_ik.parabola import chord_walk as scalar_chord_walk
from bezier_ik.scenes import PAPER_JOINTS, PAPER_OBSTACLE_SCENES

TOTAL = 5.0
VECTORISED = ("straight", "folded", "quadratic", "blend", "arc")
DOMINANT = np.array([(0.0, 0.0), (0.0, 3.0), (0.0, 4.0), (0.0, 4.5)])  # r_min = 1.5


def _disc_targets(rng, n, total=TOTAL, beyond=1.1):
    radius = total * np.sqrt(rng.uniform(0.0, beyond**2, n))
    angle = rng.uniform(-math.pi, math.pi, n)
    return np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])


def _backend_rows(joints, targets, **kwargs):
    """Run the backend alone on one chunk: the rows it solved and its arrays."""
    options = {k: v for k, v in kwargs.items() if k not in ("obstacles", "link_radius")}
    batch = validate_batch(
        joints, targets, kwargs.get("obstacles", ()), kwargs.get("link_radius", 0.0),
        chunk_size=len(targets),
    )  # fmt: skip
    chunk = next(batch.chunks(len(targets)))
    out = BatchArrays(len(chunk), batch.n_joints, solver="bezier")
    solved = bezier_backend(chunk, np.arange(len(chunk)), out, options)
    return solved, out.result() if len(solved) == len(chunk) else out


def _assert_bit_for_bit(out, i, ref):
    """Row i of the backend's arrays is ``ref`` exactly (clearances to rounding)."""
    assert out.status[i] == {Status.REACHED: 0, Status.UNREACHABLE: 1}[ref.status]
    assert out.curves.names[out.curve_code[i]] == ref.curve
    np.testing.assert_array_equal(out.joints[i], ref.joints)
    assert out.iterations[i] == ref.iterations
    assert out.error[i] == ref.error and out.link_error[i] == ref.link_error
    if ref.control_points is None:
        assert np.isnan(out.control_points[i]).all()
    else:
        np.testing.assert_array_equal(out.control_points[i], ref.control_points)
    for mine, theirs in ((out.clearance[i], ref.clearance), (out.self_clearance[i],
                                                             ref.self_clearance)):  # fmt: skip
        assert mine == theirs or abs(mine - theirs) <= 1e-12 * TOTAL


def _check_solved(joints, targets, **kwargs):
    solved, out = _backend_rows(joints, targets, **kwargs)
    out = out if isinstance(out, BatchArrays) else _arrays_of(out)
    for i in solved.tolist():
        start = joints if np.ndim(joints) == 2 else joints[i]
        _assert_bit_for_bit(out, i, solve(start, targets[i], **kwargs))
    return solved


class _arrays_of:  # noqa: N801 - a view of a BatchResult with BatchArrays' names
    def __init__(self, result):
        self.__dict__.update(result.arrays())
        self.curves = type("C", (), {"names": result.curve_names})()


def test_the_backend_is_wired_in_first():
    assert BEZIER_BACKENDS[0] is bezier_backend


def test_every_family_on_the_paper_arm_is_solved_here_bit_for_bit():
    targets = _disc_targets(np.random.default_rng(1), 3000)
    TALLY.clear()
    solved = _check_solved(PAPER_JOINTS, targets)
    assert len(solved) == len(targets)  # the paper's arm: every row vectorised
    assert {k for k in TALLY if TALLY[k]} == {"straight", "quadratic", "blend", "arc"}


def test_dominant_links_fold_inside_the_inner_disc_here_and_are_unreachable():
    rng = np.random.default_rng(2)
    targets = np.vstack([_disc_targets(rng, 300, total=4.5), [(0.3, 0.2), (1.0, -0.5)]])
    TALLY.clear()
    solved = _check_solved(DOMINANT, targets)
    assert TALLY["folded"] >= 2 and {len(targets) - 2, len(targets) - 1} <= set(solved.tolist())
    result = solve_batch(DOMINANT, targets)
    assert result[len(targets) - 1].status is Status.UNREACHABLE
    assert result[len(targets) - 1].curve == "folded"


def _no_tails(patch: pytest.MonkeyPatch) -> None:
    """Every walk and Newton loop vectorised, however few its rows (no scalar tails)."""
    patch.setattr(batch_parabola, "_WALK_TAIL", 0)
    patch.setattr(batch_parabola, "_TAIL", 0)
    patch.setattr(batch_conic, "WALK_TAIL", 0)


def _walk_both_ways(px, py, tx, lengths, guesses):
    """The vectorised chord walk and the scalar one row by row: (batch, scalar) results."""
    k = len(px)
    batch_guesses = list(guesses)
    batch = batch_parabola.chord_walk(px, py, tx, lengths, batch_guesses)
    rows = []
    for r in range(k):
        row_guesses = [g if np.ndim(g) == 0 else float(g[r]) for g in guesses]
        per_link = [d if np.ndim(d) == 0 else float(d[r]) for d in lengths]
        t_tip, tau, valid, ts = scalar_chord_walk(px[r], py[r], tx[r], per_link, row_guesses)
        rows.append((t_tip, tau, valid, ts, row_guesses))
    return (batch, batch_guesses), rows


def _assert_same_walks(batch, guesses_out, rows) -> None:
    """The vectorised walk's rows are the scalar walks' bit for bit (see _walk_both_ways)."""
    t_tip, tau, valid, ts = batch
    for r, (r_tip, r_tau, r_valid, r_ts, r_guesses) in enumerate(rows):
        assert (t_tip[r], tau[r], valid[r]) == (r_tip, r_tau, r_valid) or (
            np.isnan(tau[r]) and math.isnan(r_tau) and t_tip[r] == r_tip
        )
        assert [t[r] for t in ts] == r_ts
        assert [g[r] for g in guesses_out] == r_guesses


@pytest.mark.parametrize("tail", [True, False])
def test_vectorised_chord_walks_are_the_scalar_walks_bit_for_bit(tail, monkeypatch):
    # Cold and warm walks over many rows (past the scalar walk's size), heights from flat to
    # tall, per-row and shared link lengths; with and without the Newton loop's scalar tail.
    if not tail:
        monkeypatch.setattr(batch_parabola, "_TAIL", 0)
    rng = np.random.default_rng(11)
    k = 400
    tx = rng.uniform(0.2, 6.0, k)
    px, py = 0.5 * tx, tx * rng.choice([1e-9, 0.05, 0.4, 1.0, 3.0], k) * rng.uniform(0.5, 1.5, k)
    lengths = [rng.uniform(0.05, 1.5, k), 0.7, rng.uniform(0.05, 1.5, k), 1.0]
    guesses = [0.0] * len(lengths)
    for walk in range(3):
        (batch, guesses_out), rows = _walk_both_ways(px, py, tx, lengths, guesses)
        _assert_same_walks(batch, guesses_out, rows)
        guesses = guesses_out
        py = py * (1.0 + rng.uniform(-1e-3, 1e-3, k) / (walk + 1))  # the next, warm walk


def test_vectorised_walks_redo_a_newton_past_a_turn_as_the_scalar_walk_does(monkeypatch):
    # Tall parabolas (the distance along them turns) walked from steps up to 5x the cold
    # ones: Newton lands past a turn on many rows, and those rows are redone before the turn.
    redone = []
    before_turns = batch_parabola._before_turns

    def spy(s, turn, vv, vb, bb, d, turned):
        past = int(np.count_nonzero(turned))
        before_turns(s, turn, vv, vb, bb, d, turned)
        redone.append(past - int(np.count_nonzero(turned)))  # rows now before their turn

    monkeypatch.setattr(batch_parabola, "_before_turns", spy)
    rng = np.random.default_rng(5)
    k = 300
    tx = rng.uniform(0.5, 3.0, k)
    px, py = 0.5 * tx, tx * rng.uniform(1.0, 4.0, k)
    lengths = [1.0, rng.uniform(0.3, 1.5, k), 1.0]
    cold = [0.0] * len(lengths)
    _, steps = _walk_both_ways(px, py, tx, lengths, cold)[0]
    guesses = [g * rng.uniform(1.0, 5.0, k) for g in steps]
    (batch, guesses_out), rows = _walk_both_ways(px, py, tx, lengths, guesses)
    assert sum(redone) >= 20
    _assert_same_walks(batch, guesses_out, rows)


@st.composite
def chains_and_targets(draw):
    """Rows each with a random chain and a target of a random kind (as test_batch's)."""
    m = draw(st.integers(2, 8))
    rows, targets, _ = zip(
        *(draw(batch_rows(m)) for _ in range(draw(st.integers(1, 6)))), strict=True
    )
    return np.array(rows), np.array(targets)


@settings(max_examples=60, deadline=None)
@given(chains_and_targets(), st.booleans(), st.sampled_from(["auto", "left", "right"]))
def test_rows_the_backend_solves_are_solves_bit_for_bit(batch, with_obstacle, side):
    joints, targets = batch
    kwargs = {"side": side}
    if with_obstacle:  # a disc by the first row: its clear rows stay here, the others search
        total = float(np.hypot(*np.diff(joints[0], axis=0).T).sum())
        centre = 0.5 * (joints[0, 0] + targets[0])
        kwargs |= {"obstacles": [Capsule.disc(centre, 0.05 * total)], "link_radius": 0.01}
    _check_solved(joints, targets, **kwargs)
    with pytest.MonkeyPatch.context() as patch:  # the vectorised walks, not the scalar tails
        _no_tails(patch)
        _check_solved(joints, targets, **kwargs)
    result = solve_batch(joints, targets, **kwargs)
    for i, target in enumerate(targets):
        ref = solve(joints[i], target, **kwargs)
        assert result[i].status is ref.status and result[i].curve == ref.curve
        length = float(np.hypot(*np.diff(joints[i], axis=0).T).sum())
        assert np.abs(result[i].joints - ref.joints).max() <= 1e-9 * length


def test_few_rows_take_the_scalar_walks_and_end_where_the_vectorised_walks_do(monkeypatch):
    # Per-row chains (length arrays) and the shared paper arm, below the tail size.
    rng = np.random.default_rng(4)
    cases = [(PAPER_JOINTS, _disc_targets(rng, 40))]
    chains = np.array(
        [forward_kinematics((0.0, 0.0), rng.uniform(0.3, 2.0, 4), rng.uniform(-1.0, 1.0, 4))
         for _ in range(30)]
    )  # fmt: skip
    totals = np.hypot(*np.diff(chains, axis=1).transpose(2, 0, 1)).sum(axis=1)
    cases.append((chains, _disc_targets(rng, 30, total=1.0) * totals[:, None]))
    for joints, targets in cases:
        assert len(targets) <= batch_parabola._WALK_TAIL
        tail_rows, tail = _backend_rows(joints, targets)
        _no_tails(monkeypatch)
        rows, vectorised = _backend_rows(joints, targets)
        monkeypatch.undo()
        # The scalar walks take exact first-crossing steps the vectorised ones hand back.
        assert set(rows.tolist()) <= set(tail_rows.tolist()) and len(rows) >= 0.9 * len(targets)
        names = tail.curve_names if hasattr(tail, "curve_names") else tail.curves.names
        assert {"blend", "arc", "quadratic"} <= {names[c] for c in tail.curve_code[rows]}
        for name in ("joints", "iterations", "error", "link_error", "status", "curve_code"):
            mine, theirs = getattr(tail, name), getattr(vectorised, name)
            np.testing.assert_array_equal(mine[rows], theirs[rows])
        _check_solved(joints, targets)  # and every row the tails solve is solve's


def test_a_row_on_the_clearance_threshold_goes_to_solve():
    scene = PAPER_OBSTACLE_SCENES[1]
    kwargs = {"obstacles": scene.obstacles, "link_radius": scene.link_radius}
    target = np.array([3.0, 2.5])
    free = solve(PAPER_JOINTS, target, **kwargs)
    assert free.reached and free.info.get("default_free")
    TALLY.clear()
    at_threshold = {**kwargs, "min_clearance": free.clearance}
    solved, _ = _backend_rows(PAPER_JOINTS, target[None], **at_threshold)
    assert len(solved) == 0 and TALLY["margin"] == 1
    row = solve_batch(PAPER_JOINTS, target[None], **at_threshold)[0]
    ref = solve(PAPER_JOINTS, target, **at_threshold)
    assert row.status is ref.status and row.iterations == ref.iterations


def test_colliding_rows_go_to_solves_search():
    scene = PAPER_OBSTACLE_SCENES[1]
    kwargs = {"obstacles": scene.obstacles, "link_radius": scene.link_radius}
    TALLY.clear()
    solved, _ = _backend_rows(PAPER_JOINTS, np.array([scene.target]), **kwargs)
    assert len(solved) == 0 and TALLY["margin"] == 1  # its default pose collides
    assert solve_batch(PAPER_JOINTS, [scene.target], **kwargs)[0].reached


@pytest.mark.parametrize("options", [{"curve": "arc"}, {"p1_along": 0.3},
                                     {"joint_limits": [(-3.0, 3.0)] * 5}])  # fmt: skip
def test_options_the_backend_does_not_take_leave_every_row_to_solve(options):
    solved, _ = _backend_rows(PAPER_JOINTS, _disc_targets(np.random.default_rng(3), 20), **options)
    assert len(solved) == 0


def test_a_small_budget_gives_solves_answers_and_statuses():
    targets = _disc_targets(np.random.default_rng(4), 200)
    result = solve_batch(PAPER_JOINTS, targets, max_iter=3, tol=1e-9)
    for i, target in enumerate(targets):
        ref = solve(PAPER_JOINTS, target, max_iter=3, tol=1e-9)
        assert result[i].status is ref.status and result[i].curve == ref.curve
        assert result[i].iterations == ref.iterations
        np.testing.assert_array_equal(result[i].joints, ref.joints)


def test_result_rows_carry_solves_self_clearance():
    targets = _disc_targets(np.random.default_rng(5), 50)
    result = solve_batch(PAPER_JOINTS, targets)
    for i, target in enumerate(targets):
        ref = solve(PAPER_JOINTS, target)
        assert result[i].self_clearance == pytest.approx(ref.self_clearance, abs=1e-12)


def test_self_colliding_default_poses_go_to_solves_search():
    # Links of radius 0.52 > 1/2: links 0 and 2 overlap in every bent pose of the paper's arm
    # (an arc, a blend and a parabola here), though each target is more than two radii away.
    targets = np.array([(1.5, 0.3), (2.5, 0.5), (3.0, 3.0)])
    TALLY.clear()
    solved, _ = _backend_rows(PAPER_JOINTS, targets, link_radius=0.52)
    assert len(solved) == 0 and TALLY["margin"] == 3
    result = solve_batch(PAPER_JOINTS, targets, link_radius=0.52)
    assert [r.status for r in result] == [Status.BLOCKED] * 3
    for i, target in enumerate(targets):
        assert result[i].iterations == solve(PAPER_JOINTS, target, link_radius=0.52).iterations


def test_bridge_folds_near_a_dominant_links_inner_disc_are_solved_here_bit_for_bit():
    # r_min = 1.5 < D < D_af = 2.62: no arc holds this chain, the pose is the bridge fold.
    radius = np.linspace(1.52, 2.6, 40)
    angle = np.linspace(-3.0, 3.0, 40)
    targets = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
    TALLY.clear()
    solved = _check_solved(DOMINANT, targets)
    assert len(solved) == len(targets) and TALLY["bridge"] == len(targets)
    assert set(solve_batch(DOMINANT, targets).curve.tolist()) == {"bridge"}
