#!/usr/bin/env python
"""Plant faults in the harness, one at a time, and see whether the test suite catches each.

Each fault is ``(file, original snippet, planted snippet, description)``, listed in
``scripts/plant_faults.txt`` (the format is in its header). The tree (the files
git tracks or would track, as they are now in the working tree) is copied once to a temporary
folder; there every fault is applied alone, ``pytest -x -q`` runs with that copy first on the
import path, and the file is restored. Nothing in the checkout is touched. A fault whose
original snippet is no longer found exactly once is reported as ``stale`` (the code moved on:
update the snippet) and not counted; so is one whose planted file does not compile (any import
would fail: that says nothing about the tests).

Run: .venv/bin/python scripts/plant_faults.py [--only N,M|TEXT] [--jobs J] [--timeout S]
                                             [--list] [--natural-order] [-- PYTEST ARGS]

By default every test file runs, those that name the faulted module first, then those that
import ``sim`` (the whole suite either way; a fault is caught sooner); ``-- tests/test_env.py``
runs only that file. ``--list`` lists the faults and marks the stale ones (nothing runs).

Prints one markdown row per fault (caught / survived / timeout, and the first failing test),
then the catch rate over the faults that applied. Exit status 0, or 2 when the unmodified copy
does not pass (then no fault result would mean anything).
"""

from __future__ import annotations

import argparse
import os
import queue
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Fault:
    """One planted fault: ``original`` (found exactly once in ``file``) becomes ``planted``."""

    file: str
    original: str
    planted: str
    description: str


FAULTS_FILE = Path(__file__).with_suffix(".txt")
"""The faults, one block each (the file's header says how they are written)."""


def load_faults(path: Path = FAULTS_FILE) -> tuple[Fault, ...]:
    """Read the faults of ``path``: ``== FILE | DESCRIPTION``, then ``-`` and ``+`` lines.

    Raises:
        ValueError: A line outside the format, or a fault without an original snippet.
    """
    faults: list[Fault] = []
    block: dict[str, list[str]] | None = None
    header = ("", "")

    def close() -> None:
        if block is None:
            return
        if not block["-"]:
            raise ValueError(f"{path.name}: fault {header[1]!r} has no original ('-') lines")
        faults.append(Fault(header[0], "\n".join(block["-"]), "\n".join(block["+"]), header[1]))

    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if line.startswith("== "):
            close()
            file, sep, description = line[3:].partition(" | ")
            if not sep:
                raise ValueError(f"{path.name}:{number}: expected '== FILE | DESCRIPTION'")
            header, block = (file.strip(), description.strip()), {"-": [], "+": []}
        elif line[:1] in ("-", "+") and block is not None:
            block[line[0]].append(line[1:])
        elif line.strip() and not line.startswith("#"):
            raise ValueError(f"{path.name}:{number}: expected '-', '+' or '== ...', got {line!r}")
    close()
    return tuple(faults)


FAULTS = load_faults()


@dataclass
class Outcome:
    """What the suite did with one fault."""

    index: int
    fault: Fault
    result: str  # caught, survived, timeout, stale
    detail: str = ""
    seconds: float = 0.0


def _tree_files(root: Path) -> list[str]:
    listed = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard", "-z"],
        cwd=root,
        check=True,
        capture_output=True,
    ).stdout.decode()
    return [p for p in listed.split("\0") if p and (root / p).is_file()]


def _copy_tree(root: Path, dest: Path) -> None:
    for rel in _tree_files(root):
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / rel, target)


def _env(tree: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tree), *filter(None, [env.get("PYTHONPATH")])])
    # No bytecode: a planted file restored within the same second could reuse a stale .pyc.
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _run(tree: Path, pytest_args: list[str], timeout: float) -> tuple[int | None, str]:
    """Run pytest in ``tree``; ``(exit code or None on timeout, output)``."""
    command = [sys.executable, "-m", "pytest", "-x", "-q", "-rfE", "-p", "no:cacheprovider"]
    proc = subprocess.Popen(
        [*command, *pytest_args],
        cwd=tree,
        env=_env(tree),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,  # a timeout kills the worker processes too
    )
    try:
        out, _ = proc.communicate(timeout=timeout)
        return proc.returncode, out
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        return None, out


def _harness_first(tree: Path) -> list[str]:
    """Every test file, those that import ``sim`` first: the same suite, faults caught sooner."""
    files = sorted((tree / "tests").glob("test_*.py"))
    uses_sim = [f for f in files if re.search(r"^(from|import) sim\b", f.read_text(), re.M)]
    rest = [f for f in files if f not in uses_sim]
    return [str(f.relative_to(tree)) for f in uses_sim + rest]


def _nearest_first(tree: Path, files: list[str], fault: Fault) -> list[str]:
    """``files`` with those that name the fault's module first (the same suite, sooner)."""
    stem = Path(fault.file).stem
    word = re.compile(rf"\b{re.escape(stem)}\b")
    near = [f for f in files if word.search((tree / f).read_text(encoding="utf-8"))]
    return near + [f for f in files if f not in near]


def _first_failure(output: str) -> str:
    for line in output.splitlines():
        match = re.match(r"(FAILED|ERROR) (\S+)", line)
        if match:
            return match[2]
    lines = [line for line in output.splitlines() if line.strip()]
    return lines[-1] if lines else "(no output)"


def _check_imports(tree: Path) -> None:
    code = "import sim, bezier_ik; print(sim.__file__); print(bezier_ik.__file__)"
    done = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tree,
        env=_env(tree),
        capture_output=True,
        text=True,
        check=False,
    )
    paths = done.stdout.split()
    if done.returncode or len(paths) != 2 or not all(p.startswith(str(tree)) for p in paths):
        sys.exit(f"plant_faults: the copy is not what Python imports: {done.stdout}{done.stderr}")


def _stale(tree: Path, fault: Fault) -> str:
    """Why ``fault`` cannot be planted in ``tree`` (``""`` when it can)."""
    path = tree / fault.file
    if not path.is_file():
        return "file not found"
    found = path.read_text(encoding="utf-8").count(fault.original)
    return "" if found == 1 else f"original snippet found {found} times"


def _applies(tree: Path, fault: Fault) -> bool:
    return not _stale(tree, fault)


def _plant(tree: Path, index: int, fault: Fault, args: argparse.Namespace) -> Outcome:
    why = _stale(tree, fault)
    if why:
        return Outcome(index, fault, "stale", why)
    path = tree / fault.file
    text = path.read_text(encoding="utf-8")
    planted = text.replace(fault.original, fault.planted)
    if path.suffix == ".py":
        try:  # a fault that does not compile would be "caught" by any import: not a result
            compile(planted, fault.file, "exec")
        except SyntaxError as exc:
            return Outcome(index, fault, "stale", f"planted text does not compile ({exc.msg})")
    path.write_text(planted, encoding="utf-8")
    tic = time.perf_counter()
    tests = _nearest_first(tree, args.pytest, fault) if args.reorder else args.pytest
    try:
        code, output = _run(tree, tests, args.timeout)
    finally:
        path.write_text(text, encoding="utf-8")
    seconds = time.perf_counter() - tic
    if code is None:
        return Outcome(index, fault, "timeout", f"no verdict in {args.timeout:.0f} s", seconds)
    if code == 0:
        return Outcome(index, fault, "survived", "", seconds)
    return Outcome(index, fault, "caught", _first_failure(output), seconds)


def _select(spec: str | None) -> list[int]:
    if not spec:
        return list(range(len(FAULTS)))
    chosen = []
    for part in spec.split(","):
        if part.isdigit():
            chosen.append(int(part))
        else:
            chosen += [i for i, f in enumerate(FAULTS) if part in f.file or part in f.description]
    return sorted(set(i for i in chosen if 0 <= i < len(FAULTS)))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="fault numbers or text in file/description, comma list")
    parser.add_argument("--jobs", type=int, default=1, help="faults run in parallel (copies)")
    parser.add_argument("--timeout", type=float, default=600.0, help="per fault [s]")
    parser.add_argument("--list", action="store_true", help="list the faults and exit")
    parser.add_argument(
        "--natural-order",
        action="store_true",
        help="run tests/ in pytest's order (default: files that import sim first)",
    )
    parser.add_argument("pytest", nargs="*", help="pytest arguments (default: every test file)")
    args = parser.parse_args()
    # A shell starts background jobs with Ctrl-C ignored, and children inherit that: the
    # suite's Ctrl-C tests would fail. Python's own handler is reset to the default at exec.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    chosen = _select(args.only)
    if args.list:
        for i in chosen:
            mark = "" if _applies(ROOT, FAULTS[i]) else "  [stale]"
            print(f"{i:3d}  {FAULTS[i].file}: {FAULTS[i].description}{mark}")
        return 0

    with tempfile.TemporaryDirectory(prefix="plant-faults-") as scratch:
        trees = queue.Queue()
        for k in range(max(1, args.jobs)):
            tree = Path(scratch) / f"tree{k}"
            _copy_tree(ROOT, tree)
            trees.put(tree)
        first = trees.queue[0]
        _check_imports(first)
        # Given pytest arguments run as given; the default suite runs, per fault, the test
        # files that name its module first.
        args.reorder = not args.pytest and not args.natural_order
        if not args.pytest:
            args.pytest = ["tests"] if args.natural_order else _harness_first(first)
        shown = " ".join(args.pytest) if len(args.pytest) < 6 else f"{len(args.pytest)} test files"
        print(f"plant_faults: baseline: pytest {shown} on an unmodified copy")
        tic = time.perf_counter()
        code, output = _run(first, args.pytest, args.timeout)
        if code != 0:
            # Once more: a test that failed only once is flaky, and is named so that its catches
            # in the table below can be judged (a fault it "caught" may not be a catch).
            flaky = _first_failure(output)
            code, output = _run(first, args.pytest, args.timeout)
            if code != 0:
                print(output[-4000:])
                print("plant_faults: the unmodified copy does not pass; no fault result counts")
                return 2
            print(f"plant_faults: baseline: {flaky} failed once, then passed (flaky)")
        print(f"plant_faults: baseline passed in {time.perf_counter() - tic:.0f} s")

        def one(i: int) -> Outcome:
            tree = trees.get()
            try:
                outcome = _plant(tree, i, FAULTS[i], args)
            finally:
                trees.put(tree)
            print(f"  {i:3d} {outcome.result:8s} {FAULTS[i].description}", flush=True)
            return outcome

        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            outcomes = sorted(pool.map(one, chosen), key=lambda o: o.index)

    print()
    print("| # | file | planted fault | result | first failing test |")
    print("|---|---|---|---|---|")
    for o in outcomes:
        where = o.fault.file.removeprefix("sim/")
        print(f"| {o.index} | {where} | {o.fault.description} | {o.result} | {o.detail} |")
    counted = [o for o in outcomes if o.result != "stale"]
    caught = [o for o in counted if o.result in ("caught", "timeout")]
    stale = len(outcomes) - len(counted)
    rate = 100.0 * len(caught) / len(counted) if counted else 0.0
    print()
    print(
        f"caught {len(caught)} of {len(counted)} planted faults ({rate:.0f} %)"
        + (f"; {stale} stale (snippet not found, not counted)" if stale else "")
    )
    for prefix in ("blind:", "blind2:"):
        group = [o for o in counted if o.fault.description.startswith(prefix)]
        if group:
            hit = sum(o.result in ("caught", "timeout") for o in group)
            print(f"  of them {prefix[:-1]}: caught {hit} of {len(group)}")
    survivors = [o for o in counted if o.result == "survived"]
    for o in survivors:
        print(f"survived: #{o.index} {o.fault.file}: {o.fault.description}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
