"""Report contents: the values in every table cell and column, not just the headers.

Trials are synthetic (``fake_results``), so each cell can be compared with the number that was
put in; the bench table is checked against the rows of a real (tiny) ``run_bench``; the compare
table against a hand-made :class:`sim.studies.compare.Comparison`.
"""

from __future__ import annotations

import csv
import json
import math
import re
import statistics

import numpy as np
import pytest
from fake_results import contact, trial_result

from bezier_ik import Capsule
from sim.reports import bench as bench_report
from sim.reports import compare as compare_report
from sim.reports import trials as trials_report
from sim.studies import bench
from sim.studies.compare import Comparison, EpisodeResult, Summary


def strict_json(path):
    """Parse ``path`` as JSON proper: NaN and Infinity are not JSON."""

    def refuse(name):
        raise ValueError(f"{path.name}: {name} is not JSON")

    return json.loads(path.read_text(encoding="utf-8"), parse_constant=refuse)


def table(text: str, first_cell: str) -> list[dict[str, str]]:
    """The markdown table whose header starts with ``| first_cell |``, as header -> cell dicts."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(f"| {first_cell} |"))
    header = [c.strip() for c in lines[start].strip("|").split(" | ")]
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        assert len(cells) == len(header), line
        rows.append(dict(zip(header, cells, strict=True)))
    return rows


# ---- the trials report ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def trials(tmp_path_factory):
    results = [
        trial_result(name="ok", reach_error=2.5e-7, ik_error=1.5e-15, settle_time=0.1234,
                     ik_time=2.5e-4, near_misses=(contact(depth=-0.004),)),
        trial_result(name="hit", reach_error=3.2e-3, ik_error=2e-12, collided=True,
                     contacts=(contact(), contact(kind="floor", depth=0.01)), settle_time=0.3456,
                     obstacles=(Capsule.disc((1.0, 2.0), 0.1), Capsule((2, 1), (2.5, 1.5), 0.2)),
                     ik_time=1.25e-3, ik_solves=5,
                     planned=True, path_clearance=0.0123),
        trial_result(name="drift", reach_error=0.02, ik_error=4e-9, settled=False,
                     settle_time=math.nan, out_of_range=(1, 3), ik_time=7e-5),
    ]  # fmt: skip
    out = tmp_path_factory.mktemp("trials")
    report = trials_report.write(results, out)
    return results, out, report


def test_trials_json_rows_carry_mujocos_reach_error_and_the_ik_error_apart(trials):
    results, out, _ = trials
    rows = strict_json(out / "trials.json")
    assert [r["name"] for r in rows] == ["ok", "hit", "drift"]
    for row, result in zip(rows, results, strict=True):
        assert row["reach_error"] == result.reach_error
        assert row["ik_error"] == result.ik.error
        assert row["outcome"] == result.outcome
        assert row["near_misses"] == len(result.near_misses)
        assert len(row["contacts"]) == len(result.contacts)
        assert row["out_of_range"] == list(result.out_of_range)
        assert [row["target_x"], row["target_y"]] == result.target.tolist()
        assert row["setpoints"] == result.setpoints.tolist()
    assert [r["outcome"] for r in rows] == ["success", "collided", "out_of_range"]
    assert rows[2]["settle_time"] is None  # NaN is written as null
    assert rows[0]["clearance"] is None  # so is the clearance without obstacles (inf)
    assert rows[1]["contacts"][1] == {"time": 0.1, "kind": "floor",
                                      "geoms": ["link3", "floor"], "depth": 0.01,
                                      "duration": 0.05}  # fmt: skip
    assert rows[1]["obstacles"] == [
        {"a": [1.0, 2.0], "b": [1.0, 2.0], "radius": 0.1},
        {"a": [2.0, 1.0], "b": [2.5, 1.5], "radius": 0.2},
    ]


def test_trials_csv_columns_hold_the_same_values(trials):
    results, out, _ = trials
    with (out / "trials.csv").open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    for row, result in zip(rows, results, strict=True):
        assert float(row["reach_error [link units]"]) == result.reach_error
        assert float(row["ik_error [link units]"]) == result.ik.error
        assert row["outcome"] == result.outcome
        assert int(row["obstacles"]) == len(result.obstacles)
        assert int(row["contacts"]) == len(result.contacts)
        assert int(row["near_misses"]) == len(result.near_misses)
        assert (row["target_x [link units]"], row["target_y [link units]"]) == ("3.0", "2.0")
        assert row["settled"] == str(result.settled)
    assert [r["out_of_range"] for r in rows] == ["", "", "1 3"]
    assert rows[2]["settle_time [s]"] == ""  # NaN: an empty cell


def test_trials_markdown_cells_are_the_values_at_their_stated_precision(trials):
    results, _, report = trials
    text = report.read_text(encoding="utf-8")
    rows = table(text, "trial")
    assert [r["trial"] for r in rows] == ["ok", "hit", "drift"]
    for row, result in zip(rows, results, strict=True):
        assert float(row["reach error [link units]"]) == pytest.approx(result.reach_error, rel=5e-3)
        assert float(row["IK error [link units]"]) == pytest.approx(result.ik.error, rel=5e-3)
        assert float(row["IK time [ms]"]) == pytest.approx(result.ik_time * 1e3, abs=5e-4)
        assert row["outcome"] == result.outcome and row["IK status"] == result.status
        assert int(row["contacts"]) == len(result.contacts)
        assert int(row["near misses"]) == len(result.near_misses)
        assert row["settled"] == ("yes" if result.settled else "no")
    assert [r["settle time [s]"] for r in rows] == ["0.123", "0.346", "-"]
    assert [r["path"] for r in rows] == ["straight", "planned", "straight"]
    assert float(rows[1]["path clearance [link units]"]) == pytest.approx(0.0123, abs=5e-4)
    assert [r["out of range"] for r in rows] == ["-", "-", "1 3"]
    assert rows[1]["obstacles"] == "(1, 2) r 0.1; (2, 1)-(2.5, 1.5) r 0.2"


def test_trials_summary_counts_outcomes_and_summarises_errors(trials):
    results, _, report = trials
    text = report.read_text(encoding="utf-8")
    counts = dict(
        (name, int(n))
        for name, n in re.findall(r"(\w+) (\d+)", re.search(r"outcomes: (.*)", text)[1])
    )
    assert counts == {"success": 1, "collided": 1, "out_of_range": 1}
    reach = [r.reach_error for r in results]
    median, largest = map(float, re.search(r"reach error: median (\S+), max (\S+) ", text).groups())
    assert median == pytest.approx(statistics.median(reach), rel=5e-3)
    assert largest == pytest.approx(max(reach), rel=5e-3)
    assert "solver status (the IK's own verdict, not the trial's): reached 3" in text


def test_an_empty_sweep_writes_headers_and_no_summary(tmp_path):
    report = trials_report.write([], tmp_path)
    assert table(report.read_text(encoding="utf-8"), "trial") == []
    assert "## Summary" not in report.read_text(encoding="utf-8")
    assert strict_json(tmp_path / "trials.json") == []


# ---- the bench report ----------------------------------------------------------------------

STATIC_COLUMNS = {
    "err med [lu]": "err_median", "err max [lu]": "err_max", "drift max [lu]": "drift_max",
    "t med [ms]": "t_median_ms", "t p95 [ms]": "t_p95_ms", "t max [ms]": "t_max_ms",
    "t/ref": "t_ratio", "iter med": "iter_median", "iter max": "iter_max",
    "bend max [deg]": "bend_max_deg", "bend std [deg]": "bend_std_deg",
    "displ. [deg]": "displacement_deg",
}  # fmt: skip
MOVING_COLUMNS = {
    "worst jump [deg]": "worst", "worst off the edges [deg]": "inner", "p99 [deg]": "p99",
    "median [deg]": "median",
}  # fmt: skip


def close_to(cell: str, value: float) -> bool:
    """A bench cell (3 significant digits, ``0`` for zero) shows ``value``."""
    return float(cell) == pytest.approx(value, rel=6e-3, abs=1e-300)


@pytest.fixture
def bench_run(tiny_sweeps):
    return bench.run_bench(["fabrik", "ccd"], n=3, seed=2, quick=True, progress=False)


def test_bench_markdown_rows_carry_each_rows_numbers(bench_run):
    text = bench_report.format_markdown(bench_run)
    rows = table(text, "solver")
    assert len(rows) == len(bench_run["rows"])
    distinct = 0
    for cells, row in zip(rows, bench_run["rows"], strict=True):
        assert (cells["solver"], cells["set"], int(cells["n"])) == (
            row["solver"], row["set"], row["n"]
        )  # fmt: skip
        assert cells["success"] == f"{100 * row['success']:.0f} %"
        for header, key in STATIC_COLUMNS.items():
            assert close_to(cells[header], row[key]), (header, cells[header], row[key])
        distinct += row["err_median"] != pytest.approx(row["err_max"], rel=1e-2)
    assert distinct  # some row tells the median from the max
    assert {r["set"]: r["success"] for r in rows if r["solver"] == "fabrik"}["random"] == "100 %"
    moving = table(text[text.index("## Moving target") :], "solver")
    for cells, row in zip(moving, bench_run["moving"]["rows"], strict=True):
        assert (cells["solver"], cells["chain"]) == (row["solver"], row["chain"])
        assert int(cells["frames"]) == row["frames"]
        assert cells["reached"] == f"{100 * row['reached']:.3g} %"
        assert close_to(cells["t med [ms]"], row["t_median_ms"])
        for header, key in MOVING_COLUMNS.items():
            assert close_to(cells[header], row[key]), (header, cells[header], row[key])
    limits = table(text[text.index("## Targets with an in-limit pose") :], "solver")
    for cells, row in zip(limits, bench_run["limits"]["rows"], strict=True):
        assert (cells["solver"], cells["set"], int(cells["n"])) == (
            row["solver"], row["set"], row["n"]
        )  # fmt: skip
        assert cells["success"] == f"{100 * row['success']:.3g} %"
        assert cells["false REACHED"] == f"{100 * row['false_reached']:.3g} %"


# ---- the compare report --------------------------------------------------------------------

SUMMARIES = (
    Summary("fabrik", "free", 4, 0.75, 1.234e-3, 4.5e-2, 0.25, 12.5, 3.21e-4, 2.3456),
    Summary("fabrik", "obstacles", 4, 0.5, 2.5e-2, 0.31, 0.5, math.nan, 1.5e-4, 1.25),
)


def episode(scenario: str, k: int, success: bool) -> EpisodeResult:
    return EpisodeResult("fabrik", scenario, k, 10 + k, success, 1e-3 * (k + 1), not success,
                         "" if success else "obstacle", 40 + k, 12 if success else None,
                         2e-3, 3, 1.5 + k, "reached", 0)  # fmt: skip


@pytest.fixture(scope="module")
def compared(tmp_path_factory):
    results = tuple(episode(s, k, k % 2 == 0) for s in ("free", "obstacles") for k in range(4))
    comparison = Comparison(
        settings={"episodes": 4, "seed": 10, "obstacle_slots": 2, "mode": "once",
                  "max_steps": 200, "dt": 0.02, "frame_skip": 10, "reach_tolerance": 0.01,
                  "env_kwargs": {}, "solvers": ["fabrik", "gone"]},
        machine={"cpu": "test cpu", "cpu_count": 2, "platform": "test", "python": "3",
                 "numpy": "2", "mujoco": "4", "gymnasium": "1"},
        results=results,
        summaries=SUMMARIES,
        skipped={"gone": "not in bezier_ik.SOLVERS"},
    )  # fmt: skip
    out = tmp_path_factory.mktemp("compare")
    return comparison, out, compare_report.write(comparison, out)


def test_compare_markdown_rows_carry_each_summarys_numbers(compared):
    _, _, report = compared
    text = report.read_text(encoding="utf-8")
    for summary in SUMMARIES:
        section = text[text.index(f"## {summary.scenario}") :]
        (row,) = table(section, "solver")[:1]
        assert row["solver"] == summary.solver
        assert row["success"] == f"{round(100 * summary.success_rate)}%"
        assert row["collisions"] == f"{round(100 * summary.collision_rate)}%"
        assert float(row["median error [lu]"]) == pytest.approx(summary.median_error, rel=5e-3)
        assert float(row["max error [lu]"]) == pytest.approx(summary.max_error, rel=5e-3)
        ik_ms = float(row["IK time / solve [ms]"])
        assert ik_ms == pytest.approx(summary.ik_time_per_solve * 1e3, abs=5e-4)
        assert float(row["tip path [lu]"]) == pytest.approx(summary.mean_tip_path, abs=5e-3)
        steps = row["steps to reach"]
        if math.isnan(summary.mean_steps_to_reach):
            assert steps == "-"
        else:
            assert float(steps) == pytest.approx(summary.mean_steps_to_reach, abs=0.05)
    assert "- `gone`: not in bezier_ik.SOLVERS" in text


def test_compare_csv_and_json_hold_every_episode_result(compared):
    comparison, out, _ = compared
    with (out / "compare.csv").open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == len(comparison.results)
    for row, result in zip(rows, comparison.results, strict=True):
        assert (row["scenario"], int(row["episode [index]"]), int(row["seed"])) == (
            result.scenario, result.episode, result.seed
        )  # fmt: skip
        assert float(row["final_error [link units]"]) == result.final_error
        assert row["success"] == str(result.success)
        assert row["steps_to_reach [steps]"] == ("" if result.steps_to_reach is None else "12")
    payload = strict_json(out / "compare.json")
    assert payload["summaries"][1]["mean_steps_to_reach"] is None  # NaN
    np.testing.assert_allclose(
        [s["success_rate"] for s in payload["summaries"]], [s.success_rate for s in SUMMARIES]
    )
