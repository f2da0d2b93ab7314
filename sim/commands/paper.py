"""``bezier-ik paper``: the paper's figures and tables, reproduced beside ours."""

from __future__ import annotations

import argparse

from . import add_common_options, positive_int

HELP = "the paper's figures and tables, reproduced beside ours"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    from sim.studies.paper import RANDOM_SEED, Settings  # noqa: PLC0415 (numpy only)

    parser.add_argument(
        "--quick",
        action="store_true",
        help="reduced setting for smoke tests: 8 random targets, 3 table targets, one repeat, "
        "coarse n and k for the paper's searches (n=1001, k=200 in Figs. 5, 7 and 9/10; "
        "default: off)",
    )
    parser.add_argument(
        "--tests",
        type=positive_int,
        default=None,
        help=f"number of random targets (default: {Settings().tests}; "
        f"{Settings.quick().tests} with --quick)",
    )
    add_common_options(
        parser,
        out="out/paper",
        seed="the random targets",
        seed_default=RANDOM_SEED,
        progress=None,
    )


def run(args: argparse.Namespace) -> int:
    """Write the figures (Figs. 5, 7, 8, 9/10) and report.md to ``--out``; print its path."""
    from dataclasses import replace  # noqa: PLC0415

    from sim.reports.paper import write  # noqa: PLC0415 (matplotlib on demand)
    from sim.studies.paper import Settings, run_paper  # noqa: PLC0415

    settings = Settings.quick() if args.quick else Settings()
    settings = replace(settings, seed=args.seed)
    if args.tests is not None:
        settings = replace(settings, tests=args.tests)
    print(write(run_paper(settings), args.out))
    return 0


def interrupted(args: argparse.Namespace) -> str:
    """The one line after Ctrl-C: the report is written at the end."""
    return f"the report in {args.out} was not written (or not finished)"
