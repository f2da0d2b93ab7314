"""The bench's moving-target section: the sweeps, the jump measure, the rows, the plot."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from bezier_ik import SOLVERS
from bezier_ik.chain import forward_kinematics
from bezier_ik.problem import finish, make_problem
from sim.problems import (
    SWEEP_CHAINS,
    circle_sweep,
    radial_sweep,
    sweep_chain,
    sweep_paths,
)
from sim.reports.bench_moving import moving_figure, moving_section
from sim.studies import bench_moving
from sim.studies.bench_moving import (
    SweepPlan,
    edge_steps,
    joint_jumps,
    plan_for,
    run_moving_bench,
    sweep_summary,
)

PAPER = sweep_chain("paper")
DOMINANT = sweep_chain("dominant")


def _poses(angle_rows, lengths=(1.0,) * 5):
    return np.array([forward_kinematics((0.0, 0.0), lengths, a) for a in angle_rows])


def test_a_radial_sweep_runs_from_the_inner_radius_to_full_reach_in_equal_steps():
    for chain in (PAPER, DOMINANT):
        r_min, total = chain.reach
        path = radial_sweep(chain, 0.3, step=0.005)
        dist = np.hypot(*(path - chain.base).T)
        assert dist[0] == pytest.approx(r_min + 0.005) and dist[-1] == pytest.approx(total)
        steps = np.hypot(*np.diff(path, axis=0).T)
        assert steps.max() <= 0.005 + 1e-12 and np.all(steps > 0)
        np.testing.assert_allclose(np.arctan2(*(path - chain.base).T[::-1]), 0.3, atol=1e-12)
        inward = radial_sweep(chain, 0.3, step=0.005, inward=True)
        np.testing.assert_array_equal(inward, path[::-1])


def test_a_circle_sweep_is_closed_at_a_fixed_distance_in_steps_of_at_most_step():
    chain = sweep_chain("offset-base")
    path = circle_sweep(chain, 2.0, 1.0, step=0.005)
    np.testing.assert_allclose(path[0], path[-1], atol=1e-12)
    np.testing.assert_allclose(np.hypot(*(path - chain.base).T), 2.0, atol=1e-12)
    assert np.hypot(*np.diff(path, axis=0).T).max() <= 0.005


def test_sweeps_are_seeded_per_chain_and_cross_every_region():
    first = dict(sweep_paths(PAPER, seed=3))
    again = dict(sweep_paths(PAPER, seed=3))
    other = dict(sweep_paths(PAPER, seed=4))
    assert list(first) == list(again) and list(first) != list(other)
    labels = list(first)
    assert [label.split()[:2] for label in labels[:4]] == [["radial", "out"]] * 2 + [
        ["radial", "in"]
    ] * 2
    radii = sorted(float(label.split("=")[1]) for label in labels if label.startswith("circle"))
    assert radii == pytest.approx([0.75, 2.0, 3.25, 4.5])


def test_bad_sweep_steps_and_chain_names_are_clear_errors():
    with pytest.raises(ValueError, match="step: expected a finite number > 0"):
        radial_sweep(PAPER, 0.0, step=0.0)
    with pytest.raises(ValueError, match="step: expected a finite number > 0"):
        circle_sweep(PAPER, 1.0, 0.0, step=math.nan)
    with pytest.raises(ValueError, match="paper, uneven"):
        sweep_chain("no-such-chain")


def test_the_jump_is_the_largest_joint_change_between_frames_in_degrees():
    rows = [[0.0] * 5, [0.0, math.radians(3.0), 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0]]
    np.testing.assert_allclose(joint_jumps(_poses(rows)), [3.0, 3.0], atol=1e-9)
    # A turn through +-180 deg is a small step, not a jump of 359 deg.
    wrap = [[0.0, 0.0, math.pi - 0.01, 0.0, 0.0], [0.0, 0.0, -math.pi + 0.01, 0.0, 0.0]]
    np.testing.assert_allclose(joint_jumps(_poses(wrap)), [math.degrees(0.02)], atol=1e-9)
    assert joint_jumps(_poses(rows[:1])).size == 0


def test_edge_steps_are_those_within_one_and_a_half_steps_of_the_workspace_edges():
    path = radial_sweep(DOMINANT, 0.0, step=0.1)
    flags = edge_steps(DOMINANT, path, 0.1)
    r_min, total = DOMINANT.reach
    dist = np.hypot(*path.T)
    near = (dist >= total - 0.15) | (dist <= r_min + 0.15)
    np.testing.assert_array_equal(flags, near[1:] | near[:-1])
    assert flags[0] and flags[-1] and not flags[len(flags) // 2]


def test_bezier_follows_the_paper_arms_radial_lines_within_5_deg_per_0005_step_all_exact():
    # The target on the paper's arm: four radial lines through every family's region.
    plan = SweepPlan(("paper",), 0.005, 4, ())
    row = sweep_summary(SOLVERS["bezier"], PAPER, plan, 0, lambda n: None)
    assert row["frames"] > 3900
    assert row["worst"] <= 5.0 and row["reached"] == 1.0
    assert row["tip"] <= 1e-12 and row["link"] <= 1e-12
    assert {"quadratic", "blend", "arc"} <= set(row["curves"])


def test_a_solver_that_jumps_once_is_caught_where_it_jumps():
    bezier = SOLVERS["bezier"]
    calls = []

    def flips(joints, target, **options):
        # Bends to the other side on one frame near distance 3: a 2 x bend jump there.
        calls.append(1)
        side = "right" if 2.95 < math.hypot(*target) < 3.05 else "left"
        return bezier(joints, target, side=side, **options)

    plan = SweepPlan(("paper",), 0.02, 2, ())
    row = sweep_summary(flips, PAPER, plan, 0, lambda n: None)
    smooth = sweep_summary(functools.partial(bezier, side="left"), PAPER, plan, 0, lambda n: None)
    assert smooth["worst"] < 10.0 < row["worst"]
    assert row["worst_at"]["distance"] == pytest.approx(2.96, abs=0.1)
    assert row["worst_at"]["path"].startswith("radial")
    assert len(calls) == row["frames"]


def test_tip_and_link_errors_are_measured_from_the_poses_not_the_status():
    def liar(joints, target, **options):  # REACHED, with the tip 1e-3 off
        problem = make_problem(joints, target)
        pose = np.array(SOLVERS["bezier"](joints, target).joints)
        return finish(problem, pose + [1e-3, 0.0] * (np.arange(len(pose))[:, None] > 0),
                      solver="liar", iterations=1, tol=1.0)  # fmt: skip

    plan = SweepPlan(("paper",), 0.25, 2, ())
    row = sweep_summary(liar, PAPER, plan, 0, lambda n: None)
    assert row["reached"] == 1.0
    assert row["tip"] == pytest.approx(1e-3 / 5.0, rel=1e-6)


def test_slow_solvers_sweep_less_and_the_report_says_so(tiny_sweeps):
    assert plan_for("bezier", quick=False)[1] == "full"
    assert plan_for("bezier", quick=True)[1] == "quick"
    assert plan_for("ikpy", quick=False)[1] == "paper-radial"
    data = run_moving_bench({"bezier": SOLVERS["bezier"], "ccd": SOLVERS["ccd"]}, quick=True)
    assert {(r["solver"], r["chain"]) for r in data["rows"]} == {("bezier", "paper"),
                                                                 ("ccd", "paper")}  # fmt: skip
    text = "\n".join(moving_section(data))
    assert "| bezier | paper | 0.5 |" in text and "moving.png" in text


def test_a_solver_that_raises_loses_its_rows_and_the_error_is_kept(tiny_sweeps):
    def broken(joints, target, **options):
        raise RuntimeError("planted failure")

    errors: dict[str, str] = {}
    data = run_moving_bench({"broken": broken, "fabrik": SOLVERS["fabrik"]}, errors=errors)
    assert {r["solver"] for r in data["rows"]} == {"fabrik"}
    assert "planted failure" in errors["broken / moving"]


def test_the_plot_draws_every_joint_along_the_sweep_with_units_and_a_legend(tiny_sweeps):
    data = run_moving_bench({"bezier": SOLVERS["bezier"], "fabrik": SOLVERS["fabrik"]})
    plot = data["plot"]
    assert list(plot["angles"]) == ["bezier", "fabrik"]
    assert len(plot["angles"]["bezier"]) == len(plot["distance"])
    fig = moving_figure(plot)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 2
    for ax in axes:
        assert len(ax.get_lines()) == 5
        assert "[link units]" in ax.get_xlabel()
    assert "[deg]" in axes[0].get_ylabel()
    assert axes[0].get_legend() is not None


def test_every_chain_of_the_full_sweeps_is_named_in_the_full_plan():
    assert bench_moving.PLANS["full"].chains == tuple(c.name for c in SWEEP_CHAINS)
    assert bench_moving.PLANS["full"].step == 0.005
