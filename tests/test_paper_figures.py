"""The paper's method figures: Fig. 9/10 in its own mode, the radius sweep, Figs. 5 and 7.

The written report (every figure embedded) is checked end to end in ``test_paper.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from bezier_ik import SOLVERS, Status
from bezier_ik.chain import link_lengths
from bezier_ik.paper import PAPER_LINEAR
from bezier_ik.scenes import PAPER_JOINTS, PAPER_LINK_RADIUS, PAPER_OBSTACLE_RADIUS
from sim.reports.paper_draw import attempt_colour
from sim.reports.paper_figures import (
    attempt_label,
    figure5,
    figure7,
    figure9_paper,
    figure_radius,
)
from sim.studies.paper_obstacles import (
    PAPER_REJECTED,
    READINGS,
    Attempt,
    first_free,
    radius_bands,
    run_obstacles,
)
from sim.studies.paper_reflection import run_reflection
from sim.studies.paper_smoothing import run_smoothing, smoothness

COARSE = {"n": 1001, "k": 200}
"""Settings of ``--quick``: the statuses of the paper's n, k on these scenes, 1/16 the cost."""


@pytest.fixture(scope="module")
def study():
    """The obstacle study at the paper's own settings (n = 4101, k = 800), a short sweep."""
    return run_obstacles(PAPER_LINEAR, sweep=(-1.3, 0.0, 1.3))


@pytest.fixture(scope="module")
def reflection():
    return run_reflection(COARSE)


@pytest.fixture(scope="module")
def smoothing():
    return run_smoothing(COARSE)


def _run(study, key, scene):
    return next(r for r in study.runs if r.reading.key == key and r.scene.name == scene)


def _ours(run):
    return [o.radius for o in run.scene.obstacles], run.scene.link_radius


# --- Fig. 9/10 in the paper's mode: the attempt table --------------------------------------


def test_attempt_sequences_are_the_papers_no_shift_then_1_3_then_0_7_more():
    shifts = {r.key: r.shifts for r in READINGS}
    assert shifts["+x"] == (0.0, 1.3, 2.0)
    assert shifts["-x"] == (0.0, -1.3, -2.0)
    assert all(s[0] == 0.0 and abs(s[1]) == 1.3 for s in shifts.values())


def test_scene_a_runs_two_attempts_and_scene_b_three(study):
    for run in study.runs:
        assert len(run.attempts) == PAPER_REJECTED[run.scene.name] + 1


def test_unshifted_first_attempt_collides_with_the_first_disc_in_both_scenes(study):
    for scene in PAPER_REJECTED:
        run = _run(study, "-x", scene)
        first = run.attempts[0]
        assert first.converged and first.shift == 0.0
        assert first.status(*_ours(run)) is Status.BLOCKED
        assert first.clearances(*_ours(run))[0] < 0.0


def test_plus_x_shift_never_converges_because_p1_starts_at_the_top_and_only_moves_down(study):
    run = _run(study, "+x", "paper-fig10b")
    for attempt in run.attempts[1:]:
        assert attempt.shift > 0
        assert attempt.result.status is Status.NOT_CONVERGED
        assert attempt.result.info["p1_levels"] == 1  # stopped at its first level
        assert attempt.result.info["p1"][1] == pytest.approx(5.0)  # the end effector's height
        # Longest curve over every level is shorter than the chain: no level can hold it.
        assert study.lengths[attempt.shift][1] < float(link_lengths(PAPER_JOINTS).sum())
    assert run.rejected is None and _run(study, "+x", "paper-fig10a").rejected is None


def test_minus_x_reading_reproduces_scene_a_second_attempt_reaches_with_clearance(study):
    run = _run(study, "-x", "paper-fig10a")
    second = run.attempts[1]
    assert second.shift == -1.3
    assert second.status(*_ours(run)) is Status.REACHED
    assert second.clearances(*_ours(run))[0] > 0.0
    assert run.rejected == 1 and run.matches_paper


def test_scene_b_second_attempt_clears_both_discs_at_our_radii_and_minus_2_never_converges(
    study,
):
    run = _run(study, "-x", "paper-fig10b")
    second, third = run.attempts[1], run.attempts[2]
    assert all(g > 0 for g in second.clearances(*_ours(run)))
    assert third.shift == -2.0 and third.result.status is Status.NOT_CONVERGED
    # Every level was tried (P1 went down to the base's height) and the last link stayed long.
    assert third.result.info["p1"][1] == pytest.approx(0.0)
    assert study.lengths[-2.0][0] > float(link_lengths(PAPER_JOINTS).sum())
    assert run.rejected == 1 and not run.matches_paper


def test_derived_status_is_the_solvers_own_status_when_it_sees_the_obstacles(study):
    solver = SOLVERS["bezier-paper-linear"]
    # Scene (b) has scene (a)'s disc and more; readings +x and -x hold every distinct shift
    # but -0.6 and -0.7.
    for run in (_run(study, "+x", "paper-fig10b"), _run(study, "-x", "paper-fig10b")):
        scene = run.scene
        for attempt in run.attempts:
            direct = solver(
                scene.joints,
                scene.target,
                obstacles=scene.obstacles,
                link_radius=scene.link_radius,
                p1_shift=attempt.shift,
                **PAPER_LINEAR,
            )
            assert attempt.status(*_ours(run)) is direct.status
            np.testing.assert_allclose(direct.joints, attempt.result.joints)
            assert min(attempt.clearances(*_ours(run))) == pytest.approx(direct.clearance)


def test_paper_mode_pose_does_not_depend_on_the_obstacle_radius():
    # The radius sweep judges one pose at many radii; that is sound only while the paper's
    # mode measures obstacles without avoiding them.
    from bezier_ik import Capsule

    solver = SOLVERS["bezier-paper-linear"]
    poses = [
        solver(PAPER_JOINTS, (2, 4), obstacles=[Capsule.disc((1.5, 3.9), r)], **COARSE).joints
        for r in (0.05, 0.3)
    ]
    np.testing.assert_array_equal(poses[0], poses[1])


# --- the radii the paper leaves open --------------------------------------------------------


def _as_count(rejected):
    return math.inf if rejected is None else rejected


def test_radius_bands_cover_zero_to_max_without_gaps(study):
    for bands in study.bands.values():
        assert bands[0].low == 0.0
        for a, b in zip(bands, bands[1:], strict=False):
            assert a.high == b.low and a.rejected != b.rejected


def test_rejected_attempts_never_decrease_as_the_radius_sum_grows(study):
    for bands in study.bands.values():
        for scene in range(len(PAPER_REJECTED)):
            counts = [_as_count(b.rejected[scene]) for b in bands]
            assert counts == sorted(counts)


def test_band_edges_are_where_an_attempts_gap_crosses_zero(study):
    runs = study.reading_runs("-x")
    distances = {d for run in runs for a in run.attempts for d in a.distances}
    for band in study.bands["-x"][1:]:
        assert any(band.low == pytest.approx(d) for d in distances)

        def at(radius):
            return [first_free(r.attempts, [radius] * len(r.scene.obstacles), 0.0) for r in runs]

        below, above = at(band.low - 1e-9), at(band.low + 1e-9)
        assert below != above


def test_our_radius_sum_lies_where_scene_a_holds_and_no_equal_radius_gives_scene_b(study):
    ours = PAPER_OBSTACLE_RADIUS + PAPER_LINK_RADIUS
    (band,) = [b for b in study.bands["-x"] if b.low <= ours < b.high]
    assert band.rejected[0] == PAPER_REJECTED["paper-fig10a"]
    assert not any(b.matches for bands in study.bands.values() for b in bands)


def test_unequal_discs_reproduce_both_scenes_only_when_the_second_shift_moves_back(study):
    assert study.unequal["+x"] is None and study.unequal["-x"] is None
    for key in ("-x, back", "-x, not added"):
        s1_low, s1_high, s2_low, s2_high = study.unequal[key]
        assert s1_high < s2_low  # the second disc must be the larger one


def test_radius_bands_of_a_single_attempt_flip_at_its_distance():
    result = SOLVERS["bezier-paper-linear"](PAPER_JOINTS, (4, 0), **COARSE)

    class _Run:
        attempts = (Attempt(0.0, False, result, (0.3,)),)
        scene = type("S", (), {"name": "x", "obstacles": (None,)})()

    bands = radius_bands([_Run()], 0.05, r_max=0.4)
    assert [(b.low, b.high, b.rejected) for b in bands] == [
        (0.0, pytest.approx(0.25), (0,)),
        (pytest.approx(0.25), 0.4, (None,)),
    ]


def test_attempt_status_rule_is_the_solvers_gap_below_zero_is_blocked():
    result = SOLVERS["bezier-paper-linear"](PAPER_JOINTS, (4, 0), **COARSE)
    attempt = Attempt(0.0, False, result, (0.5,))
    assert attempt.status([0.25], 0.25) is Status.REACHED  # gap exactly 0: touching is free
    assert attempt.status([0.2501], 0.25) is Status.BLOCKED


# --- Fig. 7: reflection ---------------------------------------------------------------------


def test_fig7_every_shift_without_reflection_collides(reflection):
    radii = [o.radius for o in reflection.scene.obstacles]
    plain = [a for a in reflection.attempts if not a.reflected]
    assert len(plain) == 9 and {a.shift for a in plain} >= {0.0, 2.0, -2.0}
    assert all(a.status(radii, reflection.scene.link_radius) is not Status.REACHED for a in plain)


def test_fig7_reflecting_alone_collides_and_reflecting_then_shifting_reaches(reflection):
    radii, link = [o.radius for o in reflection.scene.obstacles], reflection.scene.link_radius
    reflected = [a for a in reflection.attempts if a.reflected]
    assert reflected[0].shift == 0.0 and reflected[0].status(radii, link) is Status.BLOCKED
    assert reflection.winner is not None
    win = reflection.attempts[reflection.winner]
    assert win.reflected and win.shift != 0.0 and win is reflected[-1]
    assert win.status(radii, link) is Status.REACHED and min(win.clearances(radii, link)) > 0


def test_reflected_attempt_starts_p1_below_the_base_and_keeps_the_links(reflection):
    win = reflection.attempts[reflection.winner]
    p1 = win.result.control_points[1]
    assert p1[1] < PAPER_JOINTS[0, 1]
    np.testing.assert_allclose(link_lengths(win.result.joints), 1.0, atol=2e-2)
    np.testing.assert_array_equal(win.result.joints[0], PAPER_JOINTS[0])


def test_fig7_exact_search_reaches_on_the_reflected_side(reflection):
    assert reflection.exact.status is Status.REACHED and reflection.exact.clearance > 0
    assert "reflected" in reflection.exact.info["chosen"]


# --- Fig. 5: smoothing ----------------------------------------------------------------------


def test_smoothness_of_an_arc_has_zero_spread_and_a_straight_chain_no_bend():
    angles = np.linspace(0, np.pi / 2, 6)
    arc = np.column_stack([np.cos(angles), np.sin(angles)])
    max_bend, spread = smoothness(arc)
    assert spread == pytest.approx(0.0, abs=1e-9) and max_bend == pytest.approx(18.0)
    assert smoothness(PAPER_JOINTS) == (0.0, 0.0)


def test_fig5_shift_in_plus_x_lowers_the_largest_bend_and_the_spread_in_both_modes(smoothing):
    assert smoothing.shift > 0
    for unshifted, shifted in (smoothing.paper, smoothing.exact):
        assert shifted.result.status is Status.REACHED
        assert shifted.max_bend < unshifted.max_bend and shifted.spread < unshifted.spread


def test_fig5_exact_mode_places_p1_where_the_paper_mode_did_and_agrees_within_a_degree(
    smoothing,
):
    for paper_pose, exact_pose in zip(smoothing.paper, smoothing.exact, strict=True):
        assert exact_pose.along == pytest.approx(paper_pose.along)
        assert exact_pose.max_bend == pytest.approx(paper_pose.max_bend, abs=1.0)
        assert exact_pose.spread == pytest.approx(paper_pose.spread, abs=1.0)
    assert smoothing.paper[1].along == pytest.approx(0.5)  # P1 over the middle of base-target


def test_run_smoothing_rejects_a_sweep_that_does_not_start_unshifted():
    with pytest.raises(ValueError, match="starting at 0.0, got"):
        run_smoothing(COARSE, shifts=(0.5, 1.0))


# --- figures people can read ----------------------------------------------------------------


def _legend(ax):
    legend = ax.get_legend()
    return {t.get_text(): h for t, h in zip(legend.get_texts(), legend.legend_handles, strict=True)}


def test_fig9_attempt_j_is_drawn_in_colour_j_with_its_shift_and_status_in_the_legend(study):
    fig = figure9_paper(study)
    panels = [run for key in ("+x", "-x") for run in study.reading_runs(key)]
    assert len(fig.axes) == len(panels)
    for ax, run in zip(fig.axes, panels, strict=True):
        entries = _legend(ax)
        for j, attempt in enumerate(run.attempts):
            label = attempt_label(j, attempt.shift, attempt.status(*_ours(run)))
            assert to_rgba(entries[label].get_color()) == to_rgba(attempt_colour(j))
    first = _legend(fig.axes[0])  # reading +x, scene (a)
    assert {"attempt 1: shift +0, blocked", "attempt 2: shift +1.3, not_converged"} <= set(first)
    assert attempt_colour(0) == "tab:purple" and attempt_colour(1) == "tab:blue"
    assert attempt_colour(2) == "black"  # the paper's colours for attempts 1, 2, 3


def test_every_plane_figure_has_units_titles_and_a_legend_naming_its_parts(
    study, reflection, smoothing
):
    figures = [figure9_paper(study), figure7(reflection), figure5(smoothing)]
    for fig in figures:
        assert fig._suptitle is not None and fig._suptitle.get_text()
        for ax in fig.axes:
            assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel()
            assert ax.get_title() and ax.get_legend() is not None
    for fig in figures[:2]:
        names = set(_legend(fig.axes[0]))
        assert {"start pose", "target", "obstacle", "P1"} <= names
        assert any("curve" in n for n in names) and "control polygon" in names
    radius = figure_radius(study)
    assert all(
        "radius" in ax.get_xlabel() and "[link units]" in ax.get_xlabel() for ax in radius.axes
    )
    assert radius.legends  # one legend for both panels
