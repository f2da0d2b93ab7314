"""The paper's figures and report engine: formulas, seeded targets, files written end to end."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import SOLVERS
from bezier_ik.scenes import PAPER_JOINTS
from sim.cli import main
from sim.reports.paper import figure10
from sim.reports.paper import write as write_paper
from sim.studies import paper

PAPER_MODES = ("bezier", "bezier-paper-linear", "bezier-paper-binary")


def test_every_paper_mode_is_registered():
    # A broken registry must fail here, not skip the paper's tests.
    assert set(PAPER_MODES) <= set(SOLVERS)


def test_iteration_formulas_are_the_papers():
    # Conclusions: log2(k)*((m-2)*log2(n)) for binary search, k*(m-2)*n for linear search.
    assert paper.formula_iterations("bezier-paper-linear", 6, 4101, 800) == 800 * 4 * 4101
    binary = paper.formula_iterations("bezier-paper-binary", 6, 5001, 900)
    assert binary == pytest.approx(math.log2(900) * 4 * math.log2(5001))
    with pytest.raises(ValueError, match="bezier-paper-linear"):
        paper.formula_iterations("bezier", 6, 10, 10)


def test_summarize_reports_mean_median_and_reached_fraction():
    def solve(seconds, error, status):
        return paper.Solve("x", np.zeros(2), status, error, 2, seconds, None)

    stats = paper.summarize(
        [solve(1.0, 0.1, "reached"), solve(3.0, 0.3, "reached"), solve(8.0, 0.2, "blocked")]
    )
    assert stats["mean_time"] == pytest.approx(4.0)
    assert stats["median_time"] == pytest.approx(3.0)
    assert stats["mean_error"] == pytest.approx(0.2)
    assert stats["reached"] == pytest.approx(2 / 3)


def test_solve_timed_keeps_the_result_and_the_fastest_of_the_repeats(monkeypatch):
    # A fake clock: the three calls take 3, 1 and 2 s, so the fastest kept is 1 s.
    ticks = iter([0.0, 3.0, 10.0, 11.0, 20.0, 22.0])
    monkeypatch.setattr(paper.time, "perf_counter", lambda: next(ticks))
    solve = paper.solve_timed("fabrik", PAPER_JOINTS, (3.0, 2.0), repeats=3)
    assert solve.status == "reached" and solve.error < 1e-3
    assert solve.seconds == 1.0
    assert solve.result.error == solve.error


def test_report_engine_writes_figures_and_tables_with_any_solver(tmp_path):
    settings = paper.Settings.quick(
        modes=("fabrik", "no-such-solver"), figure_solver="fabrik", method_figures=False
    )
    report = write_paper(paper.run_paper(settings), tmp_path)
    text = report.read_text()
    for name in ("fig8.png", "fig10.png"):
        assert (tmp_path / name).stat().st_size > 10_000
        assert f"]({name})" in text
    assert "0.0019" in text and "5.0180e-04" in text
    assert "Not measured (solver not registered): no-such-solver" in text
    # One Table 1 row per target and mode, one statistics row per mode.
    lines = text.splitlines()
    table = [line for line in lines if line.startswith("| (") and "| fabrik |" in line]
    assert len(table) == settings.table_targets
    assert sum(line.startswith("| fabrik | baseline |") for line in lines) == 1


def test_figure10_draws_both_scenes_with_collision_free_final_poses(tmp_path):
    study = paper.run_paper(paper.Settings.quick(modes=("bezier",), method_figures=False))
    path = figure10(tmp_path / "fig10.png", study.fig10, "bezier")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(study.fig10) == 2
    assert all(result.clearance > 0 for _, result in study.fig10)


def test_paper_command_quick_runs_end_to_end(tmp_path, capsys):
    assert main(["paper", "--quick", "--out", str(tmp_path)]) == 0
    assert capsys.readouterr().out.strip().endswith("report.md")
    text = (tmp_path / "report.md").read_text()
    for mode in PAPER_MODES:
        assert f"| {mode} |" in text
    assert "Not measured" not in text
    # Every figure is written, is a PNG, and is embedded; no partial file is left behind.
    pngs = {p.name for p in tmp_path.glob("*.png")}
    assert pngs >= {"fig5.png", "fig7.png", "fig8.png", "fig10.png", "fig10-paper-linear.png"}
    assert "fig10-radius.png" in pngs and "fig8-paper-binary.png" in pngs
    for name in pngs:
        assert f"]({name})" in text
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*partial"))
    for heading in ("## Fig. 5", "## Fig. 7", "## Fig. 8", "## Fig. 9/10 in the paper's own mode"):
        assert heading in text
    assert "**What the paper meant.**" in text and "**Our choice:" in text
    assert "| `+x` | paper-fig10a | 2 | +1.3 |" in text
