"""`bezier-ik compare`: every solver on the same seeded episodes, end to end."""

from __future__ import annotations

import csv
import json
import math

import pytest

from sim.cli import main
from sim.reports.compare import write as write_report
from sim.studies.compare import SCENARIOS, EpisodeResult, _summarise, draw_episodes, run_comparison

BASELINE = "fabrik"


def test_episodes_drawn_with_the_same_seed_are_the_same():
    first = draw_episodes(3, seed=11, obstacles=2)
    again = draw_episodes(3, seed=11, obstacles=2)
    assert first == again
    assert [e.seed for e in first] == [11, 12, 13]
    assert all(1 <= len(e.obstacles) <= 2 for e in first)
    shifted = draw_episodes(1, seed=12, obstacles=2)[0]
    assert (shifted.target, shifted.obstacles) == (first[1].target, first[1].obstacles)


def test_compare_runs_end_to_end_and_reports_a_missing_solver_as_skipped(tmp_path):
    comparison = run_comparison(
        [BASELINE, "no-such-solver"], episodes=2, seed=0, obstacles=2, progress=False
    )
    assert "no-such-solver" in comparison.skipped
    assert "not in bezier_ik.SOLVERS" in comparison.skipped["no-such-solver"]
    assert len(comparison.results) == 2 * len(SCENARIOS)
    assert {(s.solver, s.scenario) for s in comparison.summaries} == {
        (BASELINE, scenario) for scenario in SCENARIOS
    }
    for r in comparison.results:
        assert r.steps >= 1 and r.tip_path > 0 and r.solves >= 1
        assert r.success == (r.steps_to_reach is not None and not r.collided)

    report = write_report(comparison, tmp_path)
    assert report == tmp_path / "compare.md"
    markdown = report.read_text()
    assert "| solver | success |" in markdown and "no-such-solver" in markdown
    assert "Machine:" in markdown
    with (tmp_path / "compare.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(comparison.results)
    payload = json.loads((tmp_path / "compare.json").read_text())
    assert payload["settings"]["episodes"] == 2 and len(payload["episodes"]) == 2
    for name in ("compare.png", "compare_errors.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_every_solver_faces_the_same_targets_in_both_scenarios():
    other = "ccd"
    comparison = run_comparison([BASELINE, other], episodes=2, seed=5, progress=False)
    keys = {
        name: sorted(
            (r.scenario, r.episode, r.seed) for r in comparison.results if r.solver == name
        )
        for name in (BASELINE, other)
    }
    assert keys[BASELINE] == keys[other]


def test_the_compare_command_writes_its_outputs(tmp_path, capsys):
    code = main(
        [
            "compare",
            "--solvers",
            BASELINE,
            "--episodes",
            "2",
            "--seed",
            "3",
            "--obstacles",
            "1",
            "--mode",
            "track",
            "--out",
            str(tmp_path),
            "--no-progress",
        ]
    )
    assert code == 0
    assert (tmp_path / "compare.md").exists() and (tmp_path / "compare.png").exists()


def test_the_compare_command_rejects_an_unknown_solver_before_any_episode(tmp_path, capsys):
    code = main(
        ["compare", "--solvers", "nope", "--episodes", "1", "--out", str(tmp_path), "--no-progress"]
    )
    assert code == 2
    (line,) = capsys.readouterr().err.splitlines()
    assert "--solvers" in line and "'nope'" in line
    assert not (tmp_path / "compare.md").exists()


def _episode(k, *, success, collided=False, steps_to_reach=None, error=0.01, solves=2):
    return EpisodeResult(
        solver="fabrik", scenario="free", episode=k, seed=k, success=success,
        final_error=error, collided=collided, collision_kind="obstacle" if collided else "",
        steps=50, steps_to_reach=steps_to_reach, ik_time=1e-3 * solves, solves=solves,
        tip_path=1.0 + k, status="reached", out_of_range=0,
    )  # fmt: skip


def test_a_summary_averages_steps_over_successes_and_counts_every_collision():
    results = [
        _episode(0, success=False, collided=True, steps_to_reach=5, error=0.4),  # settled, hit
        _episode(1, success=True, steps_to_reach=10, error=0.001),
        _episode(2, success=True, steps_to_reach=20, error=0.003),
        _episode(3, success=False, error=0.2, solves=4),
    ]
    summary = _summarise(results)
    assert (summary.solver, summary.scenario, summary.episodes) == ("fabrik", "free", 4)
    assert summary.success_rate == 0.5
    assert summary.collision_rate == 0.25
    assert summary.mean_steps_to_reach == 15.0  # successes only: the hit that settled is not one
    assert summary.median_error == pytest.approx((0.003 + 0.2) / 2)
    assert summary.max_error == 0.4
    assert summary.ik_time_per_solve == pytest.approx(1e-3)
    assert summary.mean_tip_path == pytest.approx(2.5)
    assert math.isnan(_summarise([_episode(0, success=False)]).mean_steps_to_reach)


def test_out_of_range_counts_the_steps_with_a_setpoint_out_of_range(monkeypatch):
    from bezier_ik.problem import finish, make_problem
    from bezier_ik.solvers import _REGISTRY
    from sim.pipeline.setpoints import joint_positions

    def two_out(joints, target, *, obstacles=(), link_radius=0.0, **options):
        # Joints 2 and 4 at 3.1 rad, beyond their 170 degree range: two setpoints per step.
        problem = make_problem(joints, target, obstacles, link_radius)
        pose = joint_positions([0, 3.1, 0, 3.1, 0], problem.lengths, base=problem.base)
        return finish(problem, pose, solver="two-out", iterations=1, tol=10.0)

    monkeypatch.setitem(_REGISTRY, "two-out", two_out)
    comparison = run_comparison(
        ["two-out"], episodes=1, seed=0, obstacles=1, max_steps=4, progress=False,
        env_kwargs={"terminate_on_collision": False},
    )  # fmt: skip
    assert comparison.results and not comparison.skipped
    for result in comparison.results:
        assert result.out_of_range == result.steps == 4
