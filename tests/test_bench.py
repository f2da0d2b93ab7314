"""The kinematic benchmark: metrics, the report, the CLI, and no MuJoCo import."""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from bezier_ik import Status
from bezier_ik.chain import link_lengths
from bezier_ik.problem import finish, make_problem
from bezier_ik.scenes import PAPER_JOINTS
from bezier_ik.solvers import _REGISTRY
from sim.cli import main
from sim.problems import BENCH_SETS
from sim.reports.bench import format_markdown
from sim.studies import bench
from sim.studies.bench_limits import LIMIT_SETS

TOTAL = float(link_lengths(PAPER_JOINTS).sum())

# The moving-target section on a few dozen frames (tests/test_bench_moving.py checks it whole).
pytestmark = pytest.mark.usefixtures("tiny_sweeps")


def _distances(cases):
    return np.array([math.dist(c.target, c.joints[0]) for c in cases])


def test_run_bench_summarises_every_solver_and_set():
    report = bench.run_bench(["fabrik", "ccd"], n=6, seed=1, quick=True, progress=False)
    rows = {(r["solver"], r["set"]): r for r in report["rows"]}
    assert set(rows) == {(s, k) for s in ("fabrik", "ccd") for k in BENCH_SETS}
    for s in ("fabrik", "ccd"):
        assert rows[s, "random"]["success"] == 1.0
        assert rows[s, "random"]["err_max"] <= bench.BENCH_TOL
        assert rows[s, "unreachable"]["statuses"] == {Status.UNREACHABLE.value: 6}
        assert rows[s, "unreachable"]["success"] == 1.0
        for key in ("t_median_ms", "t_p95_ms", "iter_median", "bend_std_deg", "displacement_deg"):
            assert math.isfinite(rows[s, "random"][key])
    assert rows["fabrik", "random"]["t_ratio"] == pytest.approx(1.0)
    moving = {(r["solver"], r["chain"]): r for r in report["moving"]["rows"]}
    assert set(moving) == {(s, "paper") for s in ("fabrik", "ccd")}
    for row in moving.values():
        assert 0 < row["median"] <= row["p99"] <= row["worst"] and row["step"] == 0.5
    limits = {(r["solver"], r["set"]) for r in report["limits"]["rows"]}
    assert limits == {(s, k) for s in ("fabrik", "ccd") for k in LIMIT_SETS}


def test_success_is_measured_not_taken_from_the_solver(monkeypatch):
    fabrik = _REGISTRY["fabrik"]

    def loose(joints, target, **kwargs):  # says REACHED at a tolerance looser than the bench's
        return fabrik(joints, target, tol=1e-2, **kwargs)

    monkeypatch.setitem(_REGISTRY, "loose", loose)
    report = bench.run_bench(["loose"], n=8, seed=0, quick=True, progress=False)
    row = next(r for r in report["rows"] if r["set"] == "random")
    assert row["statuses"].get("reached", 0) == 8
    assert row["success"] < 1.0


def test_a_solver_that_raises_is_reported_not_fatal(monkeypatch):
    def broken(joints, target, **kwargs):
        raise RuntimeError("planted failure")

    monkeypatch.setitem(_REGISTRY, "broken", broken)
    report = bench.run_bench(["broken", "fabrik"], n=3, seed=0, quick=True, progress=False)
    rows = [r for r in report["rows"] if r["solver"] == "broken"]
    assert all(r["success"] == 0.0 and r["raised"] == 3 for r in rows)
    assert "planted failure" in report["errors"]["broken / random"]
    assert "broken / moving" in report["errors"]
    assert "broken / limits arm5" in report["errors"]
    assert "planted failure" in format_markdown(report)


def test_unknown_solver_is_a_value_error_listing_valid_names():
    with pytest.raises(ValueError, match="fabrik"):
        bench.run_bench(["no-such-solver"], n=2, progress=False)


@pytest.mark.skipif(importlib.util.find_spec("ikpy") is not None, reason="ikpy is installed")
def test_missing_ikpy_is_skipped_and_said_so():
    report = bench.run_bench(["fabrik", "ikpy"], n=2, quick=True, progress=False)
    assert "not installed" in report["skipped"]["ikpy"]
    assert {r["solver"] for r in report["rows"]} == {"fabrik"}
    assert "Skipped: `ikpy`" in format_markdown(report)


def test_markdown_names_machine_settings_and_every_row():
    report = bench.run_bench(["ccd"], n=2, seed=9, quick=True, progress=False)
    text = format_markdown(report)
    assert "Machine:" in text and "numpy" in text and "logical cores" in text
    assert "seed 9" in text and "2 problems per set" in text
    # static sets, the moving chain, in-limit sets, the self-crossing row
    assert text.count("| ccd |") == len(BENCH_SETS) + 1 + 2 + 1


def test_cli_quick_run_writes_table_csv_json_and_plots(tmp_path, capsys):
    out = tmp_path / "bench"
    code = main(["bench", "--quick", "--solvers", "fabrik,ccd", "--out", str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert "| fabrik | random |" in printed and "| ccd | moving" not in printed
    for name in ("bench.md", "bench.csv", "bench.json"):
        assert (out / name).stat().st_size > 0
    data = json.loads((out / "bench.json").read_text())
    assert {r["solver"] for r in data["rows"]} == {"fabrik", "ccd"}
    assert data["settings"]["quick"] is True
    with (out / "bench.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 2 * (len(BENCH_SETS) + 1 + len(LIMIT_SETS))
    for name in ("time.png", "error.png", "moving.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_rejects_unknown_solver_with_exit_code_2(tmp_path, capsys):
    assert main(["bench", "--solvers", "nope", "--out", str(tmp_path)]) == 2
    assert "unknown solver" in capsys.readouterr().err


def test_bench_command_imports_no_mujoco():
    code = (
        "import sys, sim.cli, sim.commands.bench, sim.studies.bench, sim.reports.bench; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'mujoco'))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    assert done.stdout.strip() == "[]"


def test_success_needs_every_link_kept_not_only_the_tip_on_target(monkeypatch):
    def stretch(joints, target, *, obstacles=(), link_radius=0.0, **options):
        # The tip on the target by stretching the last link: an exact tip, a wrong arm.
        problem = make_problem(joints, target, obstacles, link_radius)
        pose = problem.joints.copy()
        pose[-1] = problem.target
        return finish(problem, pose, solver="stretch", iterations=1, tol=10.0)

    monkeypatch.setitem(_REGISTRY, "stretch", stretch)
    report = bench.run_bench(["stretch"], n=4, seed=0, quick=True, progress=False)
    row = next(r for r in report["rows"] if r["set"] == "random")
    assert row["err_max"] == 0.0 and row["drift_max"] > bench.BENCH_TOL
    assert row["statuses"] == {"reached": 4} and row["success"] == 0.0


def test_time_ratios_are_each_solvers_median_over_the_references_on_the_same_set():
    report = bench.run_bench(["fabrik", "ccd"], n=4, seed=3, quick=True, progress=False)
    rows = {(r["solver"], r["set"]): r for r in report["rows"]}
    for name in BENCH_SETS:
        ref, other = rows["fabrik", name], rows["ccd", name]
        assert ref["t_reference"] == other["t_reference"] == "fabrik"
        assert ref["t_ratio"] == pytest.approx(1.0)
        assert other["t_ratio"] == pytest.approx(other["t_median_ms"] / ref["t_median_ms"])
