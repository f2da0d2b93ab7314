#!/usr/bin/env python
"""Benchmark of a streamed sweep: trials per second and peak memory against the sweep's size.

Run: .venv/bin/python scripts/bench_sweep.py [--sizes 100,1500,10000] [--seconds S] [--legacy]

Each size runs in a fresh process (one worker: the trials run in that process) on N seeded
random targets with FABRIK, streaming to a temporary folder, then builds the report from the
stream; the peak resident memory (``ru_maxrss``) of that process is printed after the trials
and after the report. With ``--seconds``, a run stops after that long (as Ctrl-C would) and
reports the rate and memory of the part it ran. ``--legacy`` also runs ``sim.run_trials``
(every ``TrialResult`` kept in memory, as ``bezier-ik trials`` did before streaming) for
comparison.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import signal
import subprocess
import sys
import tempfile
import time

SOLVER = {"solvers": ("fabrik",), "options": ({"tol": 1e-9},)}


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: kB


def child(size: int, seconds: float, legacy: bool) -> dict[str, float]:
    """One measurement, in this (fresh) process."""
    from sim.commands.report import rebuild
    from sim.pipeline.runner import ProcessPool, run_trials
    from sim.sweeps.engine import SweepInterrupted, run_sweep
    from sim.sweeps.spec import Sweep

    trials = Sweep(targets=(f"random:{size}",), **SOLVER).trials()
    start_rss = _rss_mb()

    def stop(*_: object) -> None:
        raise KeyboardInterrupt

    signal.signal(signal.SIGALRM, stop)
    if seconds > 0:
        signal.setitimer(signal.ITIMER_REAL, seconds)
    tic = time.perf_counter()
    done = size
    if legacy:
        try:
            run_trials([t.spec for t in trials], processes=1, progress=False)
        except KeyboardInterrupt:
            done = -1  # run_trials keeps nothing when stopped
        return {"trials": done, "seconds": time.perf_counter() - tic, "start_mb": start_rss,
                "trials_mb": _rss_mb()}  # fmt: skip
    with tempfile.TemporaryDirectory() as out, ProcessPool(1) as pool:
        try:
            done = run_sweep(trials, out, pool, progress=False).done
        except SweepInterrupted:
            done = sum(1 for _ in open(os.path.join(out, "trials.jsonl"), "rb"))
        signal.setitimer(signal.ITIMER_REAL, 0)
        wall = time.perf_counter() - tic
        trials_mb = _rss_mb()
        tic = time.perf_counter()
        rebuild(out)
        return {"trials": done, "seconds": wall, "start_mb": start_rss, "trials_mb": trials_mb,
                "report_mb": _rss_mb(), "report_seconds": time.perf_counter() - tic}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="100,1500,10000")
    parser.add_argument("--seconds", type=float, default=0.0, help="stop each run after S s")
    parser.add_argument("--legacy", action="store_true")
    parser.add_argument("--child", type=int, default=0, help=argparse.SUPPRESS)
    parser.add_argument("--child-legacy", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(child(args.child, args.seconds, args.child_legacy)))
        return
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python "
          f"{platform.python_version()}; FABRIK (tol 1e-9) on seeded random targets, one "
          f"process, streamed to a temporary folder")  # fmt: skip
    modes = [False, True] if args.legacy else [False]
    for size in (int(s) for s in args.sizes.split(",")):
        for legacy in modes:
            cmd = [sys.executable, __file__, "--child", str(size), "--seconds", str(args.seconds)]
            out = subprocess.run(cmd + (["--child-legacy"] if legacy else []), check=True,
                                 capture_output=True, text=True).stdout  # fmt: skip
            m = json.loads(out.strip().splitlines()[-1])
            what = "run_trials (in memory)" if legacy else "streamed sweep"
            done = "stopped, nothing kept" if m["trials"] < 0 else f"{m['trials']:.0f} trials"
            rate = max(m["trials"], 0) / m["seconds"]
            line = (f"{what:>24} N={size:>6}: {done} in {m['seconds']:.1f} s ({rate:.0f}/s); "
                    f"peak RSS {m['start_mb']:.0f} MB before, {m['trials_mb']:.0f} MB after the "
                    "trials")  # fmt: skip
            if "report_mb" in m:
                line += f", {m['report_mb']:.0f} MB after the report ({m['report_seconds']:.1f} s)"
            print(line, flush=True)


if __name__ == "__main__":
    main()
