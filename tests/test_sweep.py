"""Sweep specs (TOML and command line), stable ids, the report by factor, and Ray."""

import csv
import importlib.util
import json

import pytest

from sim.cli import main
from sim.sweeps.rows import TIMINGS
from sim.sweeps.spec import Sweep, SweepError, trial_id
from sim.sweeps.stream import STREAM, read_rows

SWEEP_TOML = """
solvers = ["fabrik", "ccd"]
targets = ["random:2"]
scenes = ["random:1"]
motions = ["interpolate", "step"]
options = [{}, { tol = 1e-6 }]
seeds = [0, 1]
"""


def test_a_sweep_file_expands_to_the_product_of_its_factors(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP_TOML)
    sweep = Sweep.from_toml(path)
    trials = sweep.trials()
    # 2 seeds x (2 targets + 1 scene) x 2 solvers x 2 motions x 2 option sets
    assert len(trials) == 2 * 3 * 2 * 2 * 2
    assert len({t.id for t in trials}) == len(trials)
    assert {t.factors["set"] for t in trials} == {"targets:random:2", "scenes:random:1"}
    assert {t.factors["options"] for t in trials} == {"default", "tol=1e-06"}
    assert sum(t.scene for t in trials) == 2 * 1 * 8
    assert [t.id for t in trials] == [t.id for t in Sweep.from_toml(path).trials()]


def test_a_set_the_seed_does_not_change_runs_once_whatever_the_seeds():
    trials = Sweep(targets=("paper",), scenes=("paper-obstacles",), seeds=(0, 1, 2)).trials()
    assert len(trials) == 9 + 2
    assert {t.factors["seed"] for t in trials} == {None}
    random = Sweep(targets=("random:3",), seeds=(0, 1)).trials()
    assert len(random) == 6 and {t.factors["seed"] for t in random} == {0, 1}


def test_trial_ids_are_stable_across_versions_and_ignore_the_label():
    (first,) = [t for t in Sweep().trials() if t.name == "target-4-0"]
    assert first.id == trial_id({**first.spec, "name": "another label"}, None)
    # A changed id would orphan every stream written before: keep the scheme.
    assert first.id == "d79bd9e4be0ef238"
    assert trial_id({**first.spec, "tol": 1e-9}, None) != first.id
    assert trial_id(first.spec, 0) != first.id


def test_the_command_line_is_a_one_point_sweep_in_the_old_order():
    trials = Sweep(solvers=("fabrik",), targets=("paper",), scenes=("paper-obstacles",)).trials()
    assert [t.name for t in trials][:2] == ["target-4-0", "target-4-1.5"]
    assert [t.name for t in trials][-2:] == ["paper-fig10a", "paper-fig10b"]


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("solverz = ['bezier']", "solverz: unknown key"),
        ("solvers = ['nope']", "solvers: expected items among bezier"),
        ("solvers = 'bezier'", "solvers: expected a list"),
        ("targets = ['random:0']", r"targets: expected 'paper' or 'random:N' \(N >= 1\)"),
        ("scenes = ['paper']", "scenes: expected 'paper-obstacles'"),
        ("motions = ['teleport']", "motions: expected items among interpolate"),
        ("options = [{ target = 1 }]", "'target' is a factor or part of the problem"),
        ("options = [{ tol = [1] }]", "options: expected NAME = number"),
        ("seed = 1\nseeds = [2]", "expected one of them, got both"),
        ("seeds = [1.5]", "seeds: expected integers"),
        ("solvers = []", "at least one solver"),
        ("solvers = [", "sweep.toml: "),
    ],
)
def test_a_bad_sweep_file_names_the_key_and_what_was_wrong(tmp_path, text, match):
    path = tmp_path / "sweep.toml"
    path.write_text(text)
    with pytest.raises(SweepError, match=match):
        Sweep.from_toml(path)


def test_a_missing_sweep_file_is_a_clear_error(tmp_path):
    with pytest.raises(SweepError, match="nowhere.toml"):
        Sweep.from_toml(tmp_path / "nowhere.toml")


def run_cli(*args):
    return main(["trials", "--no-progress", "--processes", "1", *args])


def test_the_trials_command_runs_a_sweep_file_and_reports_by_factor(tmp_path, capsys):
    path = tmp_path / "sweep.toml"
    path.write_text('solvers = ["fabrik"]\ntargets = ["random:2"]\nmotions = ["interpolate", '
                    '"step"]\noptions = [{ tol = 1e-9 }]\n')  # fmt: skip
    assert run_cli("--sweep", str(path), "--out", str(tmp_path / "out")) == 0
    out = tmp_path / "out"
    rows = list(read_rows(out / STREAM))
    assert len(rows) == 4 and {r["motion"] for r in rows} == {"interpolate", "step"}
    report = (out / "report.md").read_text()
    assert "### motion" in report and "![motion](by_motion.png)" in report
    assert (out / "by_motion.png").stat().st_size > 1000
    assert "4 trials" in capsys.readouterr().out


def test_the_trials_command_refuses_a_sweep_file_with_factor_flags(tmp_path, capsys):
    path = tmp_path / "sweep.toml"
    path.write_text('solvers = ["fabrik"]\n')
    assert run_cli("--sweep", str(path), "--solver", "ccd", "--out", str(tmp_path)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["trials: --sweep: the file describes the factors; drop --solver"]


def test_address_without_ray_is_refused(tmp_path, capsys):
    assert run_cli("--address", "auto", "--out", str(tmp_path)) == 2
    assert "--address: only with --executor ray" in capsys.readouterr().err


def test_the_report_shows_mujocos_reach_error_the_outcome_and_exact_csv(tmp_path):
    assert run_cli("--solver", "fabrik", "--targets", "random:2", "--scene", "random:1",
                   "--option", "tol=1e-9", "--out", str(tmp_path)) == 0  # fmt: skip
    rows = list(read_rows(tmp_path / STREAM))
    report = (tmp_path / "report.md").read_text()
    with (tmp_path / "trials.csv").open() as handle:
        table = list(csv.DictReader(handle))
    header = list(table[0])
    assert "reach_error [link units]" in header and "settle_time [s]" in header
    assert "target_x [link units]" in header and "target_y [link units]" in header
    for row, line in zip(rows, table, strict=True):
        assert float(line["reach_error [link units]"]) == row["reach_error"]  # exact
        assert float(line["target_x [link units]"]) == row["target_x"]
        cells = next(r for r in report.splitlines() if r.startswith(f"| {row['name']} |"))
        cells = [c.strip() for c in cells.strip("|").split("|")]
        assert cells[1] == row["outcome"] and cells[8] == row["status"]
        assert cells[10] == f"{row['reach_error']:.2e}" != f"{row['ik_error']:.2e}"
    assert "reach error [link units]" in report and "outcomes: success" in report


def test_report_rebuilds_from_a_stream_and_says_what_is_missing(tmp_path, capsys):
    assert run_cli("--solver", "fabrik", "--targets", "random:3", "--out", str(tmp_path)) == 0
    lines = (tmp_path / STREAM).read_bytes().split(b"\n")
    (tmp_path / STREAM).write_bytes(b"\n".join(lines[:2]) + b"\n" + lines[2][:30])  # a crash
    (tmp_path / "report.md").unlink()
    assert main(["report", str(tmp_path)]) == 0
    assert "trials: 2 of 3 planned" in (tmp_path / "report.md").read_text()
    assert len(json.loads((tmp_path / "trials.json").read_text())) == 2
    assert main(["report", str(tmp_path / "empty")]) == 2
    assert "no trials.jsonl" in capsys.readouterr().err


def untimed(rows):
    return [{k: v for k, v in r.items() if k not in TIMINGS} for r in rows]


@pytest.mark.skipif(
    importlib.util.find_spec("ray") is None,
    reason="the ray extra is not installed (pip install -e '.[dev,ray]')",
)
def test_ray_runs_the_same_trials_as_the_local_pool_trial_by_trial(tmp_path):
    args = ["--solver", "fabrik", "--targets", "random:3", "--scene", "random:1",
            "--option", "tol=1e-9"]  # fmt: skip
    assert run_cli(*args, "--out", str(tmp_path / "local")) == 0
    assert run_cli(*args, "--executor", "ray", "--out", str(tmp_path / "ray")) == 0
    local = sorted(read_rows(tmp_path / "local" / STREAM), key=lambda r: r["id"])
    ray = sorted(read_rows(tmp_path / "ray" / STREAM), key=lambda r: r["id"])
    assert len(ray) == 4 and untimed(ray) == untimed(local)


def test_the_sweeps_motions_are_the_trials_motions():
    from sim.commands import trials as command
    from sim.pipeline import trial
    from sim.sweeps import spec

    assert spec.MOTIONS == trial.MOTIONS == command.MOTIONS
