"""``bezier-ik paper``: the paper's figures and tables, reproduced beside ours."""

from __future__ import annotations

import argparse
import sys

from . import add_common_options

HELP = "the paper's figures and tables, reproduced beside ours"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    add_common_options(parser, out="out/paper", progress=False)
    parser.add_argument(
        "--quick",
        action="store_true",
        help="reduced setting for smoke tests: 8 random targets, 3 table targets, one repeat, "
        "coarse n and k for the paper's searches (n=1001, k=200 in Figs. 5, 7 and 9/10)",
    )
    parser.add_argument(
        "--tests", type=int, default=None, help="number of random targets (default: 100)"
    )
    parser.add_argument(
        "--seed", type=int, default=None, help="seed of the random targets (default: fixed)"
    )


def run(args: argparse.Namespace) -> int:
    """Write the figures (Figs. 5, 7, 8, 9/10) and report.md to ``--out``; print its path."""
    from dataclasses import replace  # noqa: PLC0415

    from sim.reports.paper import write  # noqa: PLC0415 (matplotlib on demand)
    from sim.studies.paper import Settings, run_paper  # noqa: PLC0415

    settings = Settings.quick() if args.quick else Settings()
    if args.tests is not None:
        if args.tests < 1:
            print(f"paper: --tests expected an integer >= 1, got {args.tests}", file=sys.stderr)
            return 2
        settings = replace(settings, tests=args.tests)
    if args.seed is not None:
        settings = replace(settings, seed=args.seed)
    try:
        report = write(run_paper(settings), args.out)
    except ValueError as exc:
        print(f"paper: {exc}", file=sys.stderr)
        return 2
    print(report)
    return 0
