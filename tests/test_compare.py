"""`bezier-ik compare`: every solver on the same seeded episodes, end to end."""

from __future__ import annotations

import csv
import json

import pytest

from bezier_ik import SOLVERS
from sim.cli import main
from sim.reports.compare import write as write_report
from sim.studies.compare import SCENARIOS, draw_episodes, run_comparison

BASELINE = "fabrik"
needs_baseline = pytest.mark.skipif(BASELINE not in SOLVERS, reason="'fabrik' is not in SOLVERS")


def test_episodes_drawn_with_the_same_seed_are_the_same():
    first = draw_episodes(3, seed=11, obstacles=2)
    again = draw_episodes(3, seed=11, obstacles=2)
    assert first == again
    assert [e.seed for e in first] == [11, 12, 13]
    assert all(1 <= len(e.obstacles) <= 2 for e in first)
    shifted = draw_episodes(1, seed=12, obstacles=2)[0]
    assert (shifted.target, shifted.obstacles) == (first[1].target, first[1].obstacles)


@needs_baseline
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


@needs_baseline
def test_every_solver_faces_the_same_targets_in_both_scenarios():
    other = next((name for name in ("ccd", "jacobian-dls") if name in SOLVERS), BASELINE)
    comparison = run_comparison([BASELINE, other], episodes=2, seed=5, progress=False)
    keys = {
        name: sorted(
            (r.scenario, r.episode, r.seed) for r in comparison.results if r.solver == name
        )
        for name in (BASELINE, other)
    }
    assert keys[BASELINE] == keys[other]


@needs_baseline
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
