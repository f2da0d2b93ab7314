"""The stream: whole lines, torn tails, kill -9 and resume, failed trials, Ctrl-C, memory."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from sim.pipeline.runner import ProcessPool
from sim.sweeps.engine import EARLY_STOP, SweepInterrupted, run_sweep
from sim.sweeps.rows import TIMINGS
from sim.sweeps.spec import Sweep, SweepError
from sim.sweeps.stream import (
    STREAM,
    StreamError,
    StreamWriter,
    read_manifest,
    read_rows,
    repair,
    sorted_rows,
)
from sim.sweeps.task import run_task


def untimed(row):
    return {k: v for k, v in row.items() if k not in TIMINGS}


def trials(n=6, **options):
    options = ({"tol": 1e-9, **options},)
    return Sweep(solvers=("fabrik",), targets=(f"random:{n}",), options=options).trials()


def test_rows_are_whole_lines_and_read_back_in_order(tmp_path):
    path = tmp_path / STREAM
    with StreamWriter(path, fresh=True) as writer:
        for k in range(3):
            writer.write({"id": f"t{k}", "value": k / 3, "missing": float("nan")})
    lines = path.read_bytes().split(b"\n")
    assert lines[-1] == b"" and len(lines) == 4
    assert [r["id"] for r in read_rows(path)] == ["t0", "t1", "t2"]
    assert next(read_rows(path))["missing"] is None  # JSON has no NaN


def test_a_torn_last_line_is_dropped_by_readers_and_cut_by_repair(tmp_path):
    path = tmp_path / STREAM
    with StreamWriter(path, fresh=True) as writer:
        writer.write({"id": "a"})
        writer.write({"id": "b"})
    whole = path.read_bytes()
    path.write_bytes(whole + b'{"id": "c", "reach_err')  # killed inside the third write
    assert [r["id"] for r in read_rows(path)] == ["a", "b"]
    assert repair(path) == len(b'{"id": "c", "reach_err')
    assert path.read_bytes() == whole and repair(path) == 0
    with StreamWriter(path) as writer:
        writer.write({"id": "c"})
    assert [r["id"] for r in read_rows(path)] == ["a", "b", "c"]


def test_a_broken_line_inside_the_stream_names_its_line(tmp_path):
    path = tmp_path / STREAM
    path.write_text('{"id": "a"}\nnot json\n{"id": "b"}\n')
    with pytest.raises(StreamError, match="line 2"):
        list(read_rows(path))
    path.write_text('{"id": "a"}\n[1, 2]\n')
    with pytest.raises(StreamError, match="line 2 is not a trial row"):
        list(read_rows(path))


def test_sorted_rows_follow_the_given_order_and_keep_the_first_of_each_id(tmp_path):
    path = tmp_path / STREAM
    with StreamWriter(path, fresh=True) as writer:
        for tid, v in [("c", 1), ("a", 2), ("x", 3), ("a", 4), ("b", 5)]:
            writer.write({"id": tid, "v": v})
    rows, counts = sorted_rows(path, ["a", "b", "c"])
    assert [(r["id"], r["v"]) for r in rows] == [("a", 2), ("b", 5), ("c", 1), ("x", 3)]
    assert counts == {"rows": 4, "duplicates": 1}


def test_a_sweep_streams_every_trial_with_the_required_fields(tmp_path):
    sweep = trials(4)
    with ProcessPool(1) as pool:
        run = run_sweep(sweep, tmp_path, pool, progress=False)
    rows = list(read_rows(tmp_path / STREAM))
    assert run.finished == run.done == 4 and [r["id"] for r in rows] == [t.id for t in sweep]
    for key in ("id", "outcome", "status", "reach_error", "collided", "settled",
                "path_clearance", "sim_time", "wall_time", "target_x", "target_y"):  # fmt: skip
        assert all(key in r for r in rows), key
    assert read_manifest(tmp_path)["trials"] == [t.id for t in sweep]


def test_a_trial_that_raises_is_an_error_row_and_the_sweep_goes_on(tmp_path):
    sweep = trials(3)
    bad = sweep[1].__class__(sweep[1].id, "bad", sweep[1].factors, {**sweep[1].spec, "tol": -1.0})
    with ProcessPool(1) as pool:
        run = run_sweep([sweep[0], bad, sweep[2]], tmp_path, pool, progress=False)
    rows = {r["name"]: r for r in read_rows(tmp_path / STREAM)}
    assert run.finished == 3 and run.errors == 1 and not run.stopped
    assert rows["bad"]["outcome"] == "error" and "tol" in rows["bad"]["error"]
    assert rows["bad"]["status"] is None and rows["bad"]["reach_error"] is None
    assert {rows[t.name]["outcome"] for t in (sweep[0], sweep[2])} == {"success"}


def test_a_trial_that_kills_its_worker_is_an_error_row_and_the_rest_finish(tmp_path):
    import functools

    from pool_helpers import trial_or_death

    sweep = trials(3)
    task = functools.partial(trial_or_death, victim=sweep[1].id)
    with ProcessPool(2) as pool:
        run = run_sweep(sweep, tmp_path, pool, progress=False, task=task)
    rows = {r["id"]: r for r in read_rows(tmp_path / STREAM)}
    assert run.finished == 3 and run.errors == 1 and len(rows) == 3
    assert rows[sweep[1].id]["error"].startswith("WorkerDied: its worker process died 2 times")
    assert all(rows[t.id]["outcome"] == "success" for t in sweep if t is not sweep[1])


def test_a_sweep_whose_every_trial_fails_stops_early(tmp_path):
    sweep = trials(12, tol=-1.0)
    with ProcessPool(1) as pool:
        run = run_sweep(sweep, tmp_path, pool, progress=False)
    assert run.finished == EARLY_STOP == run.errors
    assert run.stopped.startswith(f"stopped: the first {EARLY_STOP} trials all failed (")
    assert "tol" in run.stopped and "\n" not in run.stopped


def test_a_short_sweep_whose_every_trial_failed_says_so(tmp_path, capsys, monkeypatch):
    from bezier_ik import solvers
    from sim.cli import main

    fabrik = solvers.SOLVERS["fabrik"]

    def broken(joints, target, **options):  # passes the options check, fails in every trial
        if tuple(target) == (0.0, 5.0):  # the options check: the paper arm, tip target
            return fabrik(joints, target, **options)
        raise RuntimeError("planted solver failure")

    monkeypatch.setitem(solvers._REGISTRY, "broken", broken)
    code = main(["trials", "--solver", "broken", "--targets", "random:2",
                 "--processes", "1", "--no-progress", "--out", str(tmp_path)])  # fmt: skip
    assert code == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("trials: every one of the 2 trials failed (")


class InterruptOn:
    """A task that is interrupted (Ctrl-C) at its n-th call."""

    def __init__(self, n):
        self.n, self.calls = n, 0

    def __call__(self, trial, trajectory=False):
        self.calls += 1
        if self.calls == self.n:
            raise KeyboardInterrupt
        return run_task(trial, trajectory)


def test_ctrl_c_keeps_the_finished_trials_and_says_where(tmp_path):
    sweep = trials(6)
    with ProcessPool(1) as pool:
        run_sweep(sweep[:2], tmp_path, pool, progress=False)
        with pytest.raises(SweepInterrupted) as caught:
            run_sweep(sweep, tmp_path, pool, progress=False, resume=True, task=InterruptOn(3))
    assert len(list(read_rows(tmp_path / STREAM))) == 4
    assert str(caught.value) == (
        f"interrupted: 4 of 6 trials finished, in {tmp_path / STREAM} (--resume runs the rest)"
    )


def test_resume_runs_only_the_missing_trials_and_reports_like_an_uninterrupted_run(tmp_path):
    from sim.commands.report import rebuild

    sweep = trials(6)
    full, cut = tmp_path / "full", tmp_path / "cut"
    with ProcessPool(1) as pool:
        run_sweep(sweep, full, pool, progress=False, trajectories=True)
        run_sweep(sweep[:4], cut, pool, progress=False, trajectories=True)
        # A crash: the last row torn, and the manifest of the whole sweep written at start.
        data = (cut / STREAM).read_bytes()
        (cut / STREAM).write_bytes(data[: -len(data.split(b"\n")[-2]) // 2 - 1])
        run = run_sweep(sweep, cut, pool, progress=False, resume=True, trajectories=True)
    assert (run.done_before, run.finished) == (3, 3)
    ids = [r["id"] for r in read_rows(cut / STREAM)]
    assert sorted(ids) == sorted(t.id for t in sweep) and len(set(ids)) == len(ids)
    paths = [json.loads(line)["id"] for line in (cut / "trajectories.jsonl").open()]
    assert sorted(paths) == sorted(t.id for t in sweep)
    rebuild(full), rebuild(cut)
    a = json.loads((full / "trials.json").read_text())
    b = json.loads((cut / "trials.json").read_text())
    assert [untimed(r) for r in a] == [untimed(r) for r in b]


def test_resume_refuses_a_stream_of_another_sweep(tmp_path):
    with ProcessPool(1) as pool:
        run_sweep(trials(2), tmp_path, pool, progress=False)
        other = Sweep(solvers=("ccd",), targets=("random:2",)).trials()
        with pytest.raises(SweepError, match="2 trials that are not in this sweep"):
            run_sweep(other, tmp_path, pool, progress=False, resume=True)


def test_a_new_run_without_resume_starts_the_stream_anew(tmp_path):
    with ProcessPool(1) as pool:
        run_sweep(trials(3), tmp_path, pool, progress=False, trajectories=True)
        run_sweep(trials(2), tmp_path, pool, progress=False)
    assert len(list(read_rows(tmp_path / STREAM))) == 2
    assert not (tmp_path / "trajectories.jsonl").exists()


CLI = [sys.executable, "-c", "import sys; from sim.cli import main; sys.exit(main(sys.argv[1:]))"]


def test_kill_9_then_resume_finishes_the_sweep_without_duplicates(tmp_path):
    args = ["trials", "--solver", "fabrik", "--targets", "random:40", "--option", "tol=1e-9",
            "--processes", "1", "--no-progress", "--out", str(tmp_path)]  # fmt: skip
    proc = subprocess.Popen([*CLI, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    stream = tmp_path / STREAM
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if stream.exists() and stream.read_bytes().count(b"\n") >= 5:
            break
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = [r["id"] for r in read_rows(stream)]  # readable, whatever the kill cut
    assert 5 <= len(before) < 40
    resume = [*CLI, *args, "--resume"]
    done = subprocess.run(resume, capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    ids = [r["id"] for r in read_rows(stream)]
    assert ids[: len(before)] == before and len(ids) == len(set(ids)) == 40
    report = json.loads((tmp_path / "trials.json").read_text())
    assert [r["id"] for r in report] == read_manifest(tmp_path)["trials"]


def test_memory_of_the_parent_does_not_hold_trial_results(tmp_path):
    """Rows cross back, not TrialResults: nothing with a trajectory stays in the parent."""
    seen = []

    def spy(trial, trajectory=False):
        out = run_task(trial, trajectory)
        seen.append(out)
        return out

    with ProcessPool(1) as pool:
        run_sweep(trials(2), tmp_path, pool, progress=False, task=spy)
    assert all(set(out) == {"row", "trajectory"} and out["trajectory"] is None for out in seen)
    assert all(isinstance(v, str | int | float | bool | list | type(None))
               for out in seen for v in out["row"].values())  # fmt: skip
