"""What the commands leave on disk: whole files only, one run per output folder, units in every
header, exact numbers in CSV/JSON, and the figures each report links."""

from __future__ import annotations

import csv
import json
import math
import re
import shutil

import pytest

from sim._files import OutputSet, atomic_path, write_text
from sim.reports import bench as bench_report
from sim.reports import compare as compare_report
from sim.studies.bench import run_bench
from sim.studies.compare import Comparison, EpisodeResult, Summary


def _names(folder):
    return sorted(p.name for p in folder.iterdir())


def test_atomic_write_replaces_the_file_in_one_step(tmp_path):
    path = write_text(tmp_path / "a.md", "old\n")
    write_text(path, "new\n")
    assert path.read_text() == "new\n" and _names(tmp_path) == ["a.md"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = write_text(tmp_path / "a.json", "old\n")
    with pytest.raises(KeyboardInterrupt), atomic_path(path) as temporary:
        temporary.write_text("half")
        raise KeyboardInterrupt
    assert path.read_text() == "old\n" and _names(tmp_path) == ["a.json"]


def _run(folder, *names, kind="bench"):
    with OutputSet(folder, kind) as files:
        for name in names:
            write_text(files.stage(name), f"{name} of this run\n")
    return files


def test_a_later_run_replaces_the_earlier_runs_files_and_nothing_else(tmp_path):
    (tmp_path / "notes.txt").write_text("the user's\n")
    _run(tmp_path, "bench.md", "old.png")
    _run(tmp_path, "bench.md", "new.png")
    assert _names(tmp_path) == [".bezier-ik-bench.json", "bench.md", "new.png", "notes.txt"]
    assert (tmp_path / "notes.txt").read_text() == "the user's\n"
    manifest = json.loads((tmp_path / ".bezier-ik-bench.json").read_text())
    assert manifest == {"files": ["bench.md", "new.png"]}


def test_a_run_that_fails_before_committing_leaves_the_previous_run_whole(tmp_path):
    _run(tmp_path, "bench.md", "time.png")
    with pytest.raises(KeyboardInterrupt), OutputSet(tmp_path, "bench") as files:
        write_text(files.stage("bench.md"), "half of a new run\n")
        raise KeyboardInterrupt
    assert _names(tmp_path) == [".bezier-ik-bench.json", "bench.md", "time.png"]
    assert (tmp_path / "bench.md").read_text() == "bench.md of this run\n"


def test_files_committed_one_by_one_never_mix_with_the_previous_run(tmp_path):
    _run(tmp_path, "00_a.mp4", "01_b.mp4", "02_c.mp4", kind="render")
    clips = OutputSet(tmp_path, "render")
    write_text(clips.stage("00_x.gif"), "first clip of the new run\n")
    clips.commit()  # the new run's first clip: the old run's clips go
    assert _names(tmp_path) == [".bezier-ik-render.json", "00_x.gif"]
    write_text(clips.stage("01_y.gif"), "second\n")
    clips.commit()
    assert [p.name for p in clips.committed] == ["00_x.gif", "01_y.gif"]


def test_a_run_committing_the_previous_runs_names_one_by_one_keeps_all_it_wrote(tmp_path):
    _run(tmp_path, "00_a.mp4", "01_b.mp4", "02_c.mp4", kind="render")
    clips = OutputSet(tmp_path, "render")
    for name in ("00_a.mp4", "01_b.mp4"):
        write_text(clips.stage(name), f"{name} of the new run\n")
        clips.commit()
    # Only the first commit clears the previous run's files; later ones keep this run's.
    assert _names(tmp_path) == [".bezier-ik-render.json", "00_a.mp4", "01_b.mp4"]
    assert (tmp_path / "00_a.mp4").read_text() == "00_a.mp4 of the new run\n"


def test_two_kinds_of_output_share_a_folder_without_touching_each_other(tmp_path):
    _run(tmp_path, "bench.md", kind="bench")
    _run(tmp_path, "compare.md", kind="compare")
    _run(tmp_path, "compare.md", kind="compare")
    assert {"bench.md", "compare.md"} <= set(_names(tmp_path))


def test_a_manifest_never_removes_anything_outside_its_folder(tmp_path):
    outside = tmp_path / "precious.txt"
    outside.write_text("keep\n")
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / ".bezier-ik-bench.json").write_text(
        json.dumps({"files": ["../precious.txt", str(outside), 7]})
    )
    _run(folder, "bench.md")
    assert outside.read_text() == "keep\n"


@pytest.fixture(scope="module")
def bench_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bench")
    report = run_bench(["ccd", "fabrik"], n=3, seed=4, quick=True, progress=False)
    bench_report.write(report, folder)
    return folder


def _csv(path):
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_bench_headers_state_their_units(bench_folder):
    header = next(csv.reader((bench_folder / "bench.csv").open()))
    assert "err_median [link units]" in header and "t_median_ms [ms]" in header
    data = json.loads((bench_folder / "bench.json").read_text())
    numeric = {k for r in data["rows"] for k, v in r.items() if isinstance(v, float)}
    assert numeric <= set(data["units"]), f"no unit for {numeric - set(data['units'])}"
    table = (bench_folder / "bench.md").read_text()
    assert "| err med [lu] |" in table and "lu = link units" in table


def test_bench_numbers_are_exact_in_csv_and_json_and_rounded_in_markdown(bench_folder):
    rows = json.loads((bench_folder / "bench.json").read_text())["rows"]
    written = _csv(bench_folder / "bench.csv")
    key = (rows[0]["solver"], rows[0]["set"])
    first = next(r for r in written if (r["solver"], r["set"]) == key)
    assert float(first["t_median_ms [ms]"]) == rows[0]["t_median_ms"]
    assert float(first["err_max [link units]"]) == rows[0]["err_max"]
    cells = re.findall(r"\| (\d+\.\d+(?:e-?\d+)?) ", (bench_folder / "bench.md").read_text())
    digits = [re.sub(r"^[0.]+", "", c.split("e")[0]).replace(".", "") for c in cells]
    assert cells and all(len(d) <= 3 for d in digits)  # 3 significant digits for people


def test_bench_report_embeds_every_figure_it_wrote(bench_folder):
    text = (bench_folder / "bench.md").read_text()
    linked = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert sorted(set(linked)) == sorted(bench_report.PLOTS)  # moving.png: in its section too
    assert all((bench_folder / name).read_bytes()[:4] == b"\x89PNG" for name in linked)


def _comparison(with_results: bool) -> Comparison:
    results = (
        EpisodeResult("bezier", "free", 0, 5, True, 3.2e-7, False, "", 40, 12, 0.0012, 1, 2.5,
                      "reached", 0),
        EpisodeResult("bezier", "obstacles", 0, 5, False, 0.25, True, "obstacle", 200, None,
                      0.003, 1, 3.1, "blocked", 0),
    ) if with_results else ()  # fmt: skip
    summaries = (
        Summary("bezier", "free", 1, 1.0, 3.2e-7, 3.2e-7, 0.0, 12.0, 0.0012, 2.5),
        Summary("bezier", "obstacles", 1, 0.0, 0.25, 0.25, 1.0, math.nan, 0.003, 3.1),
    ) if with_results else ()  # fmt: skip
    settings = {
        "episodes": 1, "seed": 5, "obstacle_slots": 3, "mode": "once", "max_steps": 200,
        "dt": 0.02, "frame_skip": 10, "reach_tolerance": 1e-3, "env_kwargs": {},
        "solvers": ["bezier"],
    }  # fmt: skip
    machine = {"cpu": "cpu", "cpu_count": 2, "platform": "linux", "python": "3", "numpy": "2",
               "mujoco": "4", "gymnasium": "1"}  # fmt: skip
    return Comparison(settings, machine, results, summaries)


@pytest.fixture(scope="module")
def compare_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("compare")
    compare_report.write(_comparison(True), folder)
    return folder


def test_compare_headers_state_units_and_numbers_stay_exact(compare_folder):
    tmp_path = compare_folder
    rows = _csv(tmp_path / "compare.csv")
    assert float(rows[0]["final_error [link units]"]) == 3.2e-7
    assert float(rows[0]["ik_time [s]"]) == 0.0012
    data = json.loads((tmp_path / "compare.json").read_text())
    assert data["units"]["final_error"] == "link units"
    assert data["units"]["ik_time_per_solve"] == "s"
    text = (tmp_path / "compare.md").read_text()
    assert "| median error [lu] |" in text and "| 3.20e-07 |" in text
    linked = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert sorted(linked) == sorted(compare_report.PLOTS)
    assert all((tmp_path / name).exists() for name in linked)


def test_a_comparison_without_results_leaves_no_stale_figures(compare_folder, tmp_path):
    shutil.copytree(compare_folder, tmp_path, dirs_exist_ok=True)
    assert any(p.suffix == ".png" for p in tmp_path.iterdir())
    compare_report.write(_comparison(False), tmp_path)
    assert not any(p.suffix == ".png" for p in tmp_path.iterdir())
    assert "![" not in (tmp_path / "compare.md").read_text()
