"""The trials report shows the tail of trial wall, CPU and plan time, per set and over all."""

from __future__ import annotations

import numpy as np
import pytest
from fake_results import trial_result

from sim.reports import trials as trials_report
from sim.sweeps.rows import trial_row


def time_table(text: str) -> dict[str, list[str]]:
    """The rows of the summary's time table, by set (cells after the set name, in order)."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("| set | trials |"))
    rows = {}
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        rows[cells[0]] = cells[1:]
    return rows


def rows_of(set_name: str, walls: list[float], plans: list[float]) -> list[dict]:
    """Rows whose CPU time is 0.8 of their wall time (distinct from both other columns)."""
    out = []
    for k, (wall, plan) in enumerate(zip(walls, plans, strict=True)):
        result = trial_result(
            name=f"{set_name}-{k}", wall_time=wall, cpu_time=0.8 * wall, plan_time=plan
        )
        out.append({**trial_row(result), "set": set_name})
    return out


def test_the_summary_gives_median_p95_max_and_their_ratio_of_wall_cpu_and_plan_time_per_set(
    tmp_path,
):
    rng = np.random.default_rng(0)
    free = (rng.uniform(0.005, 0.02, 40).tolist(), rng.uniform(1e-4, 1e-3, 40).tolist())
    scenes = (rng.uniform(0.05, 2.0, 10).tolist(), rng.uniform(0.04, 1.9, 10).tolist())
    rows = rows_of("targets:random:40", *free) + rows_of("scenes:random:10", *scenes)
    text = trials_report.write(rows, tmp_path).read_text(encoding="utf-8")
    table = time_table(text)
    everything = tuple(a + b for a, b in zip(free, scenes, strict=True))
    expected = {"targets:random:40": free, "scenes:random:10": scenes, "all trials": everything}
    assert set(table) == set(expected)
    for name, (walls, plans) in expected.items():
        cells = table[name]
        assert int(cells[0]) == len(walls)
        cpus = [0.8 * w for w in walls]
        for values, got in ((walls, cells[1:5]), (cpus, cells[5:9]), (plans, cells[9:13])):
            median, p95, top = np.percentile(values, [50, 95, 100])
            assert [float(c) for c in got[:3]] == pytest.approx(
                [1e3 * median, 1e3 * p95, 1e3 * top], rel=5e-3
            )
            assert float(got[3]) == pytest.approx(p95 / median, abs=5e-3)
    # The slow set's tail is what the all-trials ratio shows, not the free set's.
    assert float(table["all trials"][4]) > float(table["targets:random:40"][4])


def test_one_set_has_no_all_trials_row_and_trials_without_times_are_left_out(tmp_path):
    rows = rows_of("paper", [0.01, 0.02, 0.03], [0.001, 0.002, 0.003])
    rows.append({**rows[0], "name": "broken", "wall_time": None, "plan_time": None})
    table = time_table(trials_report.write(rows, tmp_path).read_text(encoding="utf-8"))
    assert list(table) == ["paper"]
    assert table["paper"][0] == "3"
    assert float(table["paper"][1]) == pytest.approx(20.0)


def test_a_stream_written_before_trials_recorded_cpu_time_shows_dashes_in_its_columns(tmp_path):
    rows = [{k: v for k, v in r.items() if k != "cpu_time"} for r in rows_of("old", [0.01], [1e-3])]
    cells = time_table(trials_report.write(rows, tmp_path).read_text(encoding="utf-8"))["old"]
    assert cells[5:9] == ["-"] * 4
    assert float(cells[1]) == pytest.approx(10.0) and float(cells[9]) == pytest.approx(1.0)
