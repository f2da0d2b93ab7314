"""The kinematic benchmark: seeded sets, metrics, writers, the CLI, and no MuJoCo import."""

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
from bezier_ik.scenes import PAPER_JOINTS
from bezier_ik.solvers import _REGISTRY
from sim import bench
from sim.cli import main

TOTAL = float(link_lengths(PAPER_JOINTS).sum())


def _distances(cases):
    return np.array([math.dist(c.target, c.joints[0]) for c in cases])


def test_sets_are_seeded_and_reproducible():
    a, b, c = bench.make_cases(3, 10), bench.make_cases(3, 10), bench.make_cases(4, 10)
    for name in bench.SETS:
        np.testing.assert_array_equal([x.target for x in a[name]], [x.target for x in b[name]])
    assert not np.array_equal([x.target for x in a["random"]], [x.target for x in c["random"]])


def test_a_sets_problems_do_not_depend_on_the_set_size():
    small, big = bench.make_cases(0, 5), bench.make_cases(0, 12)
    for name in bench.SETS:
        np.testing.assert_array_equal(
            [x.target for x in small[name]], [x.target for x in big[name][:5]]
        )


def test_sets_meet_their_definitions():
    cases = bench.make_cases(0, 60)
    assert all(len(v) == 60 for v in cases.values())
    assert _distances(cases["random"]).max() <= TOTAL + 1e-12
    assert _distances(cases["near-base"]).max() < 1.5
    d = _distances(cases["near-boundary"])
    assert d.min() >= 0.97 * TOTAL and d.max() <= 0.999 * TOTAL
    assert _distances(cases["unreachable"]).min() > TOTAL
    scenes = cases["obstacles"]
    assert [s.target.tolist() for s in scenes[:2]] == [[2.0, 4.0], [2.0, 4.0]]
    for scene in scenes:
        assert scene.obstacles and scene.link_radius == pytest.approx(0.05)
        for disc in scene.obstacles:  # the tip capsule fits at the target
            assert math.dist(scene.target, disc.a) > disc.radius + scene.link_radius


def test_moving_path_is_a_closed_circle_of_small_steps():
    path = bench.moving_path(100)
    assert path.shape == (101, 2)
    np.testing.assert_allclose(path[0], path[-1], atol=1e-12)
    np.testing.assert_allclose(
        np.hypot(*(path - bench.MOVING_CENTER).T), bench.MOVING_RADIUS, atol=1e-12
    )
    steps = np.hypot(*np.diff(path, axis=0).T)
    assert steps.max() < 0.15
    assert np.hypot(*path.T).max() < TOTAL


def test_run_bench_summarises_every_solver_and_set():
    report = bench.run_bench(["fabrik", "ccd"], n=6, seed=1, quick=True, progress=False)
    rows = {(r["solver"], r["set"]): r for r in report["rows"]}
    assert set(rows) == {(s, k) for s in ("fabrik", "ccd") for k in bench.SETS}
    for s in ("fabrik", "ccd"):
        assert rows[s, "random"]["success"] == 1.0
        assert rows[s, "random"]["err_max"] <= bench.BENCH_TOL
        assert rows[s, "unreachable"]["statuses"] == {Status.UNREACHABLE.value: 6}
        assert rows[s, "unreachable"]["success"] == 1.0
        for key in ("t_median_ms", "t_p95_ms", "iter_median", "bend_std_deg", "displacement_deg"):
            assert math.isfinite(rows[s, "random"][key])
    assert rows["fabrik", "random"]["t_ratio"] == pytest.approx(1.0)
    coherence = {r["solver"]: r for r in report["coherence"]}
    assert coherence["fabrik"]["steps"] == bench.QUICK_STEPS
    assert 0 < coherence["fabrik"]["jump_median_deg"] <= coherence["fabrik"]["jump_max_deg"]
    assert report["files"] == []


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
    assert "planted failure" in bench.format_markdown(report)


def test_unknown_solver_is_a_value_error_listing_valid_names():
    with pytest.raises(ValueError, match="fabrik"):
        bench.run_bench(["no-such-solver"], n=2, progress=False)


@pytest.mark.skipif(importlib.util.find_spec("ikpy") is not None, reason="ikpy is installed")
def test_missing_ikpy_is_skipped_and_said_so():
    report = bench.run_bench(["fabrik", "ikpy"], n=2, quick=True, progress=False)
    assert "not installed" in report["skipped"]["ikpy"]
    assert {r["solver"] for r in report["rows"]} == {"fabrik"}
    assert "Skipped: `ikpy`" in bench.format_markdown(report)


def test_markdown_names_machine_settings_and_every_row():
    report = bench.run_bench(["ccd"], n=2, seed=9, quick=True, progress=False)
    text = bench.format_markdown(report)
    assert "Machine:" in text and "numpy" in text and "logical cores" in text
    assert "seed 9" in text and "2 problems per set" in text
    assert text.count("| ccd |") == len(bench.SETS) + 1


def test_plots_are_skipped_with_a_note_without_matplotlib(monkeypatch, tmp_path):
    report = bench.run_bench(["fabrik"], n=2, quick=True, progress=False)
    monkeypatch.setitem(sys.modules, "matplotlib.backends.backend_agg", None)
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    written, note = bench.write_plots(report, tmp_path)
    assert written == [] and "matplotlib" in note
    assert not list(tmp_path.iterdir())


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
    assert len(rows) == 2 * len(bench.SETS) + 2
    if importlib.util.find_spec("matplotlib") is not None:
        for name in ("time.png", "error.png", "coherence.png"):
            assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_rejects_unknown_solver_with_exit_code_2(tmp_path, capsys):
    assert main(["bench", "--solvers", "nope", "--out", str(tmp_path)]) == 2
    assert "unknown solver" in capsys.readouterr().err


def test_bench_command_imports_no_mujoco():
    code = (
        "import sys, sim.cli, sim.commands.bench, sim.bench; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'mujoco'))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    assert done.stdout.strip() == "[]"
