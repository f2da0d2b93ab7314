#!/usr/bin/env python3
"""Build the sdist and wheel, install the wheel as a user would, and run every command.

What a user gets from `pip install <checkout>`: a wheel built from the sdist (so the sdist is
complete enough to build it), installed into a fresh venv with no extras and not editable, run
from a folder outside the checkout. Checks, in order:

  artefacts  the sdist holds every test module, conftest.py, strategies.py, LICENSE and the
             MJCF models; the wheel holds every package (each folder with __init__.py) and
             the models; a quick run of tests from the unpacked sdist (the dev venv's pytest)
  install    `pip install <wheel>` into a new venv (pip's cache, the package registries)
  commands   --version, --help of every subcommand, a small real run of trials (2 worker
             processes, with a clip), render (mp4 and gif), bench --quick, paper --quick,
             compare (1 episode), and gymnasium.make + reset + step of the env
  bad input  --out that is a file, an unknown --option: exit 2, one line on stderr
  signals    Ctrl-C during trials: exit 130, one line, no traceback; `bench | head`: quiet

Prints one line per check with its wall time, and exits 1 if any failed. Usage:

    .venv/bin/python scripts/check_wheel.py [--keep] [--python PYTHON]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tarfile
import tempfile
import time
import zipfile
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


class Check:
    """Runs named checks, times them, and remembers which failed."""

    def __init__(self) -> None:
        self.failed: list[str] = []

    def __call__(self, name: str, step: Callable[[], str | None]) -> None:
        start = time.perf_counter()
        try:
            note = step() or ""
            mark = "ok  "
        except Exception as exc:  # noqa: BLE001 (every failure is reported, then the next runs)
            note, mark = f"{type(exc).__name__}: {exc}", "FAIL"
            self.failed.append(name)
        print(f"{mark} {time.perf_counter() - start:6.1f} s  {name}  {note}".rstrip(), flush=True)


def run(cmd: list[str], *, cwd: Path, env: dict[str, str], timeout: float = 300, code: int = 0):
    """Run a command; raise with its stderr's tail unless it exits with ``code``."""
    done = subprocess.run(
        cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout, check=False
    )
    if done.returncode != code:
        tail = "\n".join((done.stderr or done.stdout).strip().splitlines()[-8:])
        raise RuntimeError(f"{' '.join(cmd)} exited {done.returncode} (expected {code}):\n{tail}")
    return done


def one_line_error(done: subprocess.CompletedProcess, option: str) -> str:
    lines = done.stderr.strip().splitlines()
    if len(lines) != 1 or option not in lines[0]:
        raise RuntimeError(f"expected one line naming {option} on stderr, got {lines!r}")
    return lines[0][:90] + ("..." if len(lines[0]) > 90 else "")


def check_artefacts(dist: Path) -> str:
    (sdist,) = dist.glob("*.tar.gz")
    (wheel,) = dist.glob("*.whl")
    with tarfile.open(sdist) as tar:
        names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
    wanted = {"LICENSE", "tests/conftest.py", "tests/strategies.py"}
    wanted |= {str(p.relative_to(ROOT)) for p in (ROOT / "tests").glob("test_*.py")}
    wanted |= {str(p.relative_to(ROOT)) for p in (ROOT / "sim" / "models").rglob("*.xml")}
    missing = sorted(wanted - names)
    if missing:
        raise RuntimeError(f"sdist lacks {missing}")
    inside = set(zipfile.ZipFile(wheel).namelist())
    packages = {
        str(p.parent.relative_to(ROOT)) + "/__init__.py"
        for top in ("bezier_ik", "sim")
        for p in (ROOT / top).rglob("__init__.py")
    }
    models = {str(p.relative_to(ROOT)) for p in (ROOT / "sim" / "models").rglob("*.xml")}
    missing = sorted((packages | models) - inside)
    if missing:
        raise RuntimeError(f"wheel lacks {missing}")
    if not any(n.endswith("/licenses/LICENSE") for n in inside):
        raise RuntimeError("wheel lacks the LICENSE file")
    return f"{sdist.name}: {len(names)} files; {wheel.name}: {len(inside)} files"


def check_sdist_tests(dist: Path, tmp: Path, env: dict[str, str]) -> str:
    (sdist,) = dist.glob("*.tar.gz")
    with tarfile.open(sdist) as tar:
        tar.extractall(tmp / "sdist", filter="data")
    (tree,) = (tmp / "sdist").iterdir()
    # From the unpacked tree (first on sys.path), with the dev venv's pytest and hypothesis.
    tests = ["tests/test_package.py", "tests/test_chain.py", "tests/test_setpoints.py"]
    python = str(ROOT / ".venv" / "bin" / "python")
    where = run([python, "-c", "import sim; print(sim.__file__)"], cwd=tree, env=env).stdout
    if not where.startswith(str(tree)):
        raise RuntimeError(f"sim imported from {where.strip()}, not from the sdist")
    done = run([python, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *tests], cwd=tree,
               env=env)  # fmt: skip
    return done.stdout.strip().splitlines()[-1]


def expect_files(folder: Path, *names: str) -> None:
    missing = [n for n in names if not list(folder.glob(n))]
    if missing:
        raise RuntimeError(f"{folder} lacks {missing}")


def wait_for_rows(stream: Path, proc: subprocess.Popen, rows: int, timeout: float) -> None:
    """Wait until `stream` holds `rows` finished lines: the run is under way, workers included."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise RuntimeError(f"trials ended (exit {proc.returncode}) before the interrupt")
        if stream.exists() and stream.read_text().count("\n") >= rows:
            return
        time.sleep(0.2)
    proc.kill()
    raise RuntimeError(f"{stream} held fewer than {rows} rows after {timeout:.0f} s")


def interrupt_trials(work: Path, env: dict[str, str], bin_dir: Path) -> str:
    out = work / "interrupted"
    total = 100_000  # far more than any machine finishes before the interrupt
    cmd = [str(bin_dir / "bezier-ik"), "trials", "--targets", f"random:{total}", "--processes",
           "2", "--out", str(out)]  # fmt: skip
    log = work / "interrupted.stderr"  # a file, not a pipe: the progress bar cannot fill it
    # A background job runs with SIGINT ignored and a child inherits that; a handled signal is
    # reset at exec, so the run gets Ctrl-C as a terminal's foreground job does.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    with log.open("w") as stderr:
        try:
            proc = subprocess.Popen(cmd, cwd=work, env=env, stdout=subprocess.DEVNULL,
                                    stderr=stderr, text=True, start_new_session=True)  # fmt: skip
        finally:
            signal.signal(signal.SIGINT, previous)
        wait_for_rows(out / "trials.jsonl", proc, rows=20, timeout=120.0)
        os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
        proc.wait(timeout=60)
    err = log.read_text()
    lines = err.strip().splitlines()
    noise = ("Traceback", "SpawnPoolWorker", "Exception ignored")
    if proc.returncode != 130 or any(word in err for word in noise):
        raise RuntimeError(f"exit {proc.returncode}, stderr tail {lines[-5:]!r}")
    if "interrupted" not in lines[-1]:
        raise RuntimeError(f"last line {lines[-1]!r} does not say interrupted")
    rows = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines(True)
            if line.endswith("\n")]  # fmt: skip
    if not 0 < len(rows) < total:
        raise RuntimeError(f"{len(rows)} rows read back, expected some of {total}")
    return f"{lines[-1]} ({len(rows)} rows read back)"


class Installed:
    """The steps against one temporary folder: dist/, venv/ (the fresh install), work/."""

    def __init__(self, tmp: Path, python: str) -> None:
        self.tmp, self.python = tmp, python
        self.dist, self.venv, self.work = tmp / "dist", tmp / "venv", tmp / "work"
        self.work.mkdir()
        self.env = {k: v for k, v in os.environ.items() if k not in {"PYTHONPATH", "VIRTUAL_ENV"}}
        self.bin = self.venv / "bin"
        self.user_env = dict(self.env, PATH=f"{self.bin}{os.pathsep}{self.env.get('PATH', '')}")
        self.cli = str(self.bin / "bezier-ik")

    def user(self, *args: str, code: int = 0) -> subprocess.CompletedProcess:
        """Run the installed `bezier-ik` from the work folder, as a user would."""
        return run([self.cli, *args], cwd=self.work, env=self.user_env, code=code)

    def build(self) -> str:
        run([sys.executable, "-m", "build", "--outdir", str(self.dist), str(ROOT)], cwd=self.tmp,
            env=self.env)  # fmt: skip
        return check_artefacts(self.dist)

    def sdist_tests(self) -> str:
        return check_sdist_tests(self.dist, self.tmp, self.env)

    def install(self) -> str:
        run([self.python, "-m", "venv", "--without-pip", str(self.venv)], cwd=self.tmp,
            env=self.env)  # fmt: skip
        (wheel,) = self.dist.glob("*.whl")
        run([sys.executable, "-m", "pip", "--python", str(self.bin / "python"), "install",
             "--quiet", "--no-compile", str(wheel)], cwd=self.tmp, env=self.env,
            timeout=600)  # fmt: skip
        where = run([str(self.bin / "python"), "-c", "import sim; print(sim.__file__)"],
                    cwd=self.work, env=self.user_env).stdout.strip()  # fmt: skip
        if str(ROOT) in where:
            raise RuntimeError(f"sim imported from the checkout: {where}")
        return where

    def commands_help(self) -> str:
        version = self.user("--version").stdout.strip()
        names = ["trials", "compare", "render", "bench", "paper"]
        for name in names:
            self.user(name, "--help")
        return f"{version}; --help of {', '.join(names)}"

    def trials(self) -> str:
        self.user("trials", "--targets", "random:2", "--scene", "random:1", "--processes", "2",
                  "--clip", "--no-progress", "--out", "trials")  # fmt: skip
        expect_files(self.work / "trials", "report.md", "trials.csv", "trials.json", "clips/*.mp4")
        return "report.md, trials.csv, trials.json, clips/*.mp4"

    def render(self) -> str:
        self.user("render", "--target", "2,3", "--target", "7,1", "--size", "160x120",
                  "--no-progress", "--out", "render")  # fmt: skip
        self.user("render", "--scene", "paper-fig10b", "--format", "gif", "--fps", "20",
                  "--size", "160x120", "--no-progress", "--out", "render-gif")  # fmt: skip
        expect_files(self.work / "render", "00_*.mp4", "01_*.mp4")
        expect_files(self.work / "render-gif", "00_*.gif")
        return "2 mp4, 1 gif"

    def bench(self) -> str:
        self.user("bench", "--quick", "--solvers", "bezier,fabrik", "--no-progress", "--out",
                  "bench")  # fmt: skip
        expect_files(self.work / "bench", "bench.md", "bench.csv", "bench.json", "time.png")
        return "bench.md, .csv, .json, 3 PNG"

    def paper(self) -> str:
        self.user("paper", "--quick", "--out", "paper")
        expect_files(self.work / "paper", "report.md", "fig8.png", "fig10.png")
        return "report.md, fig8.png, fig10.png"

    def compare(self) -> str:
        self.user("compare", "--episodes", "1", "--solvers", "bezier,fabrik", "--no-progress",
                  "--out", "compare")  # fmt: skip
        expect_files(self.work / "compare", "compare.md", "compare.csv", "compare.json", "*.png")
        return "compare.md, .csv, .json, 2 PNG"

    def gym(self) -> str:
        code = (
            "import gymnasium\n"
            "env = gymnasium.make('sim:BezierIK/PlanarArmReach-v0')\n"
            "obs, info = env.reset(seed=0)\n"
            "obs, reward, terminated, truncated, info = env.step(env.action_space.sample())\n"
            "env.close()\n"
            "print(obs.shape, round(float(reward), 4))\n"
        )
        python = str(self.bin / "python")
        return run([python, "-c", code], cwd=self.work, env=self.user_env).stdout.strip()

    def bad_input(self) -> str:
        (self.work / "a-file").write_text("not a folder\n")
        start = time.perf_counter()
        out_line = one_line_error(self.user("bench", "--out", "a-file", code=2), "--out")
        out_s = time.perf_counter() - start
        start = time.perf_counter()
        option_line = one_line_error(self.user("trials", "--option", "nope=1", code=2), "--option")
        option_s = time.perf_counter() - start
        return f"--out {out_s:.2f} s, --option {option_s:.2f} s: {out_line} | {option_line}"

    def interrupt(self) -> str:
        return interrupt_trials(self.work, self.user_env, self.bin)

    def broken_pipe(self) -> str:
        env = {k: v for k, v in self.user_env.items() if k != "PYTHONUNBUFFERED"}
        proc = subprocess.Popen([self.cli, "bench", "--quick", "--solvers", "fabrik",
                                 "--no-progress", "--out", "pipe"], cwd=self.work, env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip
        proc.stdout.close()  # as `| head` does once it has what it wants
        err = proc.stderr.read().decode()
        proc.wait(timeout=120)
        if err.strip() or proc.returncode not in (0, 141):
            raise RuntimeError(f"exit {proc.returncode}, stderr {err[-300:]!r}")
        return f"exit {proc.returncode}, stderr empty"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder")
    parser.add_argument("--python", default="python3", help="interpreter of the fresh venv")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bezier-ik-wheel-"))
    steps = Installed(tmp, args.python)
    check = Check()
    print(f"check_wheel: {tmp}", flush=True)
    check("build sdist and wheel (the wheel from the sdist)", steps.build)
    check("tests run from the unpacked sdist", steps.sdist_tests)
    check("pip install <wheel> into a fresh venv, no extras", steps.install)
    if not check.failed or check.failed == ["tests run from the unpacked sdist"]:
        check("--version, --help", steps.commands_help)
        check("trials", steps.trials)
        check("render", steps.render)
        check("bench --quick", steps.bench)
        check("paper --quick", steps.paper)
        check("compare", steps.compare)
        check("gymnasium.make + reset + step", steps.gym)
        check("bad --out / --option", steps.bad_input)
        check("Ctrl-C during trials", steps.interrupt)
        check("closed stdout (| head)", steps.broken_pipe)
    if args.keep:
        print(f"check_wheel: kept {tmp}")
    else:
        shutil.rmtree(tmp, ignore_errors=True)
    if check.failed:
        print(f"check_wheel: FAILED: {', '.join(check.failed)}", file=sys.stderr)
        return 1
    print("check_wheel: the installed wheel works from outside the checkout")
    return 0


if __name__ == "__main__":
    sys.exit(main())
