"""``bezier-ik bench``: kinematic benchmark of every solver on the same seeded sets (no physics).

Imports no MuJoCo: the study, :mod:`sim.studies.bench`, needs only numpy (matplotlib for the
plots, tqdm for the progress bar).
"""

from __future__ import annotations

import argparse
import importlib.util

from ..external import EXTERNAL, EXTRA
from . import UsageError, add_common_options, positive_int, solver_list

HELP = "kinematic benchmark of every solver (no physics)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    parser.add_argument(
        "--solvers",
        type=solver_list(extra=EXTERNAL),
        default=None,
        help="comma-separated names from bezier_ik.SOLVERS, or mink, ikpy (default: every "
        "registered solver, and mink and ikpy when they are installed)",
    )
    parser.add_argument(
        "--n",
        type=positive_int,
        default=None,
        help="problems per set (default: 200; 20 with --quick)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="short run: 20 problems per set, moving-target sweeps on two chains at step 0.04, "
        "a smaller batch section (default: off)",
    )
    add_common_options(parser, out="out/bench", seed="the problem sets")


def run(args: argparse.Namespace) -> int:
    """Run the benchmark, print the markdown table, write bench.md/.csv/.json and plots."""
    from sim.reports.bench import write  # noqa: PLC0415 (loaded on demand)
    from sim.studies.bench import run_bench  # noqa: PLC0415

    chosen = args.solvers or []
    if chosen and all(n in EXTERNAL and importlib.util.find_spec(n) is None for n in chosen):
        # Missing external solvers are skipped, which would leave nothing to measure.
        raise UsageError(
            "--solvers",
            f"a solver that is installed ({', '.join(chosen)} need the extra '{EXTRA}')",
            repr(",".join(chosen)),
        )
    report = run_bench(
        args.solvers, n=args.n, seed=args.seed, quick=args.quick, progress=not args.no_progress
    )
    path = write(report, args.out)
    print(path.read_text(encoding="utf-8"), end="")
    print(f"\nwrote: {path} (and bench.csv, bench.json, PNG plots beside it)")
    return 0


def interrupted(args: argparse.Namespace) -> str:
    """The one line after Ctrl-C: the report is written at the end, so nothing changed."""
    return f"no report written; {args.out} holds what it held before"
