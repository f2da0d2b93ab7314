"""The bench's batch section: rates of solve_batch, the per-call loop and the batch FABRIK."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sim.reports.bench import format_markdown
from sim.reports.bench_batch import markdown_section
from sim.studies import bench, bench_batch


@pytest.fixture(scope="module")
def measured():
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(bench_batch, "LOOP_ROWS", 50)  # the loop is timed on 30, then 50 rows
        return bench_batch.run_batch_bench(sizes=(30, 90), seed=2)


def test_every_size_times_every_method_on_its_own_rows(measured):
    assert [e["n"] for e in measured["sizes"]] == [30, 90]
    for entry in measured["sizes"]:
        rows = entry["rows"]
        assert [r["method"] for r in rows] == [
            "solve_batch",
            "loop",
            "fabrik_batch",
            "fabrik_batch",
        ]
        loop = min(entry["n"], 50)
        assert [r["n"] for r in rows] == [entry["n"], loop, entry["n"], entry["n"]]
        for r in rows:
            assert r["seconds"] > 0 and r["rate"] == pytest.approx(r["n"] / r["seconds"])
            assert r["cpu_seconds"] >= 0.0
            assert r["cpu_rate"] * r["cpu_seconds"] == pytest.approx(r["n"])
        assert rows[0]["reached"] == 1.0 and rows[1]["reached"] == 1.0  # the whole disc
        assert 0.9 <= rows[2]["reached"] <= 1.0
        assert rows[3]["iterations_mean"] > rows[2]["iterations_mean"]  # the tighter tolerance
        paths = rows[0]["paths"]  # every row took one path, most the vectorised ones
        assert sum(paths.values()) == entry["n"] and rows[0]["vectorised"] >= 0.5


def test_ratios_are_the_rates_of_the_same_run(measured):
    for entry in measured["sizes"]:
        rate = [r["rate"] for r in entry["rows"]]
        ratios = entry["ratios"]
        assert ratios["batch_over_loop"] == pytest.approx(rate[0] / rate[1])
        assert ratios["batch_over_fabrik_default"] == pytest.approx(rate[0] / rate[2])
        assert ratios["batch_over_fabrik_same_tol"] == pytest.approx(rate[0] / rate[3])
        cpu = [r["cpu_rate"] for r in entry["rows"]]
        assert ratios["batch_over_loop_cpu"] == pytest.approx(cpu[0] / cpu[1])
        assert ratios["batch_over_fabrik_default_cpu"] == pytest.approx(cpu[0] / cpu[2])
        assert ratios["batch_over_fabrik_same_tol_cpu"] == pytest.approx(cpu[0] / cpu[3])


def test_targets_are_seeded_prefixes_inside_the_reachable_disc():
    few, many = bench_batch.batch_targets(5, 10), bench_batch.batch_targets(5, 1000)
    np.testing.assert_array_equal(few, many[:10])
    assert np.hypot(*many.T).max() <= 5.0 and np.hypot(*many.T).min() < 1.0


def test_the_section_is_a_markdown_table_with_one_row_per_size(measured):
    lines = markdown_section(measured)
    table = [line for line in lines if line.startswith("| ")]
    assert len(table) == 1 + len(measured["sizes"])
    assert table[1].startswith("| 30 |") and "100.0 %" in table[1]
    assert any("bezier_backend" in line and "reference path" in line for line in lines)
    with pytest.raises(ValueError, match="sizes: expected integers >= 1"):
        bench_batch.run_batch_bench(sizes=(0,))


def test_bench_runs_the_section_when_bezier_is_chosen(monkeypatch):
    monkeypatch.setattr(bench_batch, "QUICK_SIZES", (20,))
    report = bench.run_bench(["bezier"], n=1, quick=True, progress=False)
    assert [e["n"] for e in report["batch"]["sizes"]] == [20]
    assert "## Batch solving" in format_markdown(report)
    without = bench.run_bench(["fabrik"], n=1, quick=True, progress=False)
    assert "batch" not in without and "## Batch solving" not in format_markdown(without)
    forced = bench.run_bench(["fabrik"], n=1, quick=True, progress=False, batch=True)
    assert math.isfinite(forced["batch"]["sizes"][0]["ratios"]["batch_over_loop"])
