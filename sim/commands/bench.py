"""``bezier-ik bench``: kinematic benchmark of every solver on the same seeded sets (no physics).

Imports no MuJoCo: the engine, :mod:`sim.bench`, needs only numpy (matplotlib for the plots,
tqdm for the progress bar, both optional at run time).
"""

from __future__ import annotations

import argparse
import sys

HELP = "kinematic benchmark of every solver (no physics)"


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    parser.add_argument(
        "--solvers",
        default=None,
        help="comma-separated names from bezier_ik.SOLVERS, or ikpy (default: every "
        "registered solver, and ikpy when it is installed)",
    )
    parser.add_argument(
        "--n", type=_positive, default=None, help="problems per set (default: 200; 20 with --quick)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the problem sets (default: 0)")
    parser.add_argument(
        "--quick", action="store_true", help="short run: 20 problems per set, 60 moving steps"
    )
    parser.add_argument("--out", default="out/bench", help="output folder (default: out/bench)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def run(args: argparse.Namespace) -> int:
    """Run the benchmark, print the markdown table, write bench.md/.csv/.json and plots."""
    from sim.bench import format_markdown, run_bench  # noqa: PLC0415 (loaded on demand)

    names = None
    if args.solvers is not None:
        names = [name.strip() for name in args.solvers.split(",") if name.strip()]
        if not names:
            print("bench: --solvers names no solver", file=sys.stderr)
            return 2
    try:
        report = run_bench(
            names,
            n=args.n,
            seed=args.seed,
            quick=args.quick,
            out_dir=args.out,
            progress=not args.no_progress,
        )
    except ValueError as exc:
        print(f"bench: {exc}", file=sys.stderr)
        return 2
    print(format_markdown(report), end="")
    print("\nwrote: " + ", ".join(report["files"]))
    return 0
