"""The command line as people use it: bad input is one line and exit 2 before any work, every
option states its default, Ctrl-C is one line and exit 130, a closed pipe ends quietly."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import sim.commands as commands
from sim import cli
from sim.cli import COMMANDS, main

CLI = [sys.executable, "-m", "sim.cli"]


def _one_error_line(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert "Traceback" not in captured.err
    return lines[0]


@pytest.fixture
def no_work(monkeypatch):
    """Every command's work fails the test: checks must refuse the input before it starts."""

    def forbidden(*_args, **_kwargs):
        raise AssertionError("work started before the input was checked")

    import sim.pipeline.runner
    import sim.pipeline.trial
    import sim.studies.bench
    import sim.studies.compare
    import sim.studies.paper

    monkeypatch.setattr(sim.pipeline.runner, "run_trials", forbidden)
    monkeypatch.setattr(sim.pipeline.trial, "run_trial", forbidden)
    monkeypatch.setattr(sim.studies.bench, "run_bench", forbidden)
    monkeypatch.setattr(sim.studies.compare, "run_comparison", forbidden)
    monkeypatch.setattr(sim.studies.paper, "run_paper", forbidden)


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_out_that_is_a_file_is_refused_in_one_line(command, tmp_path, capsys, no_work):
    afile = tmp_path / "report.md"
    afile.write_text("keep me\n")
    assert main([command, "--out", str(afile)]) == 2
    line = _one_error_line(capsys)
    assert f"bezier-ik {command}: error: argument --out:" in line
    assert "expected a folder" in line and str(afile) in line
    assert afile.read_text() == "keep me\n"


def test_out_inside_a_file_is_refused(tmp_path, capsys, no_work):
    afile = tmp_path / "file"
    afile.write_text("")
    assert main(["bench", "--out", str(afile / "sub" / "dir")]) == 2
    line = _one_error_line(capsys)
    assert "--out" in line and "inside the file" in line and str(afile) in line


def test_out_that_cannot_be_written_is_refused(tmp_path, capsys, no_work):
    if os.geteuid() == 0:  # root writes anywhere a mode allows: use a place no one can write
        target = "/proc/bezier-ik-out"
        if not Path("/proc/self").exists():
            pytest.skip("needs /proc (Linux) when run as root")
    else:
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        target = str(locked / "out")
    assert main(["trials", "--out", target]) == 2
    line = _one_error_line(capsys)
    assert "--out" in line and "writable" in line and target in line


def test_a_missing_out_folder_is_accepted_and_not_created_by_the_check(tmp_path):
    folder = tmp_path / "new" / "deeper"
    assert commands.out_dir(str(folder)) == folder
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["trials", "--option", "nope=1"], "unknown option 'nope'"),
        (["trials", "--solver", "fabrik", "--option", "tol=-1"], "tol expected a number > 0"),
        (["trials", "--option", "max_iter=2.5"], "max_iter expected an integer"),
        (["trials", "--option", "tol"], "expected NAME=VALUE"),
        (["trials", "--option", "=3"], "expected NAME=VALUE"),
        (["render", "--option", "side=sideways"], "side expected"),
    ],
)
def test_a_bad_option_is_refused_by_the_solvers_own_check(argv, needle, tmp_path, capsys, no_work):
    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    line = _one_error_line(capsys)
    assert "argument --option:" in line and needle in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["trials", "--solver", "nope"],
        ["render", "--solver", "nope"],
        ["compare", "--solvers", "bezier,nope"],
        ["bench", "--solvers", "nope"],
        ["compare", "--solvers", ","],
    ],
)
def test_unknown_solver_names_are_refused_in_every_command(argv, tmp_path, capsys, no_work):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    line = _one_error_line(capsys)
    flag = argv[1]
    assert f"argument {flag}:" in line and "expected" in line and "bezier" in line


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["render", "--format", "gif", "--fps", "60"], "--fps"),
        (["render", "--size", "161x120"], "--size"),
        (["render", "--size", "8x8"], "--size"),
        (["render", "--target", "1,nan"], "--target"),
        (["render", "--fps", "0"], "--fps"),
        (["trials", "--targets", "random:0"], "--targets"),
        (["paper", "--tests", "0"], "--tests"),
        (["compare", "--episodes", "-1"], "--episodes"),
        (["bench", "--n", "x"], "--n"),
    ],
)
def test_other_bad_values_name_their_option(argv, flag, tmp_path, capsys, no_work):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    assert f"argument {flag}:" in _one_error_line(capsys)


def _options(command: str) -> dict[str, object]:
    """The options of one subcommand's parser, by option string."""
    parser, _ = cli._parser(command)
    (action,) = [a for a in parser._actions if a.dest == "command"]
    return action.choices[command]._option_string_actions


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_option_states_its_default(command):
    options = {a for a in _options(command).values() if a.dest != "help"}
    assert options
    missing = [a.option_strings[0] for a in options if "default" not in (a.help or "")]
    assert not missing, f"{command}: help without a default: {missing}"


@pytest.mark.parametrize("flag", ["--out", "--no-progress"])
def test_shared_flags_exist_in_every_command(flag):
    for command in COMMANDS:
        assert flag in _options(command), (command, flag)


def test_motions_named_by_the_cli_are_the_trials():
    from sim.pipeline.trial import MOTIONS

    assert commands.MOTIONS == tuple(MOTIONS)


def test_ctrl_c_prints_the_commands_summary_and_exits_130(monkeypatch, capsys, tmp_path):
    import sim.commands.render as render

    def interrupted_run(args):
        args.written = [tmp_path / "00.mp4"]
        raise KeyboardInterrupt

    monkeypatch.setattr(render, "run", interrupted_run)
    assert main(["render", "--out", str(tmp_path)]) == 130
    line = _one_error_line(capsys)
    assert line == f"bezier-ik render: interrupted; 1 clip(s) finished in {tmp_path}"


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def test_ctrl_c_while_the_trials_run_stops_the_workers_quietly(tmp_path):
    out, total = tmp_path / "out", 100_000  # more than any machine finishes before the interrupt
    log = tmp_path / "stderr"  # a file, not a pipe: the progress bar cannot fill it
    # A shell's background job runs with SIGINT ignored, and a child inherits that; a handled
    # signal is reset to the default at exec: the run gets Ctrl-C as a foreground job does.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    with log.open("wb") as stderr:
        try:
            proc = subprocess.Popen(
                [*CLI, "trials", "--targets", f"random:{total}", "--processes", "2", "--out",
                 str(out)],  # fmt: skip
                stdout=subprocess.DEVNULL,
                stderr=stderr,
                start_new_session=True,
            )
        finally:
            signal.signal(signal.SIGINT, previous)
        try:
            # Wait for finished rows: the pool is up and the workers are mid-trial.
            stream, deadline = out / "trials.jsonl", time.monotonic() + 120
            while time.monotonic() < deadline and proc.poll() is None:
                if stream.exists() and stream.read_bytes().count(b"\n") >= 10:
                    break
                time.sleep(0.1)
            assert proc.poll() is None, log.read_text()
            os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole group
            proc.wait(timeout=60)
            # The workers went with the parent (the resource tracker follows within moments).
            deadline = time.monotonic() + 30
            while _group_alive(proc.pid) and time.monotonic() < deadline:
                time.sleep(0.1)
            assert not _group_alive(proc.pid), "worker processes outlived the interrupted run"
        finally:
            if _group_alive(proc.pid):
                os.killpg(proc.pid, signal.SIGKILL)  # never leave a 100,000-trial run behind
    err = log.read_text()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "SpawnPoolWorker" not in err and "Process " not in err
    assert "Exception ignored" not in err, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("trials: interrupted: ") and "trials.jsonl" in last  # kept, and where
    kept = stream.read_text().splitlines()
    assert 10 <= len(kept) < total and f": {len(kept)} of {total} trials finished" in last


@pytest.mark.parametrize("buffered", [True, False])
def test_a_closed_stdout_ends_the_command_quietly(buffered, tmp_path):
    env = dict(os.environ)
    env.pop("PYTHONUNBUFFERED", None)  # buffered: the report fails at the last flush
    if not buffered:
        env["PYTHONUNBUFFERED"] = "1"  # unbuffered: it fails inside the command's print
    proc = subprocess.Popen(
        [*CLI, "bench", "--quick", "--n", "1", "--solvers", "ccd", "--no-progress", "--out",
         str(tmp_path)],  # fmt: skip
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
    )
    proc.stdout.close()  # as `| head` does once it has its lines
    err = proc.stderr.read()
    assert proc.wait(timeout=120) == 141
    assert err == b""


def test_help_of_every_command_runs_without_doing_work(capsys, no_work):
    for command in COMMANDS:
        assert main([command, "--help"]) == 0
    assert "usage: bezier-ik paper" in capsys.readouterr().out
