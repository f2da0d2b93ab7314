"""``bezier-ik compare``: every solver on the same seeded gymnasium episodes, in physics."""

from __future__ import annotations

import argparse
import sys

from ..external import EXTERNAL
from . import add_common_options, positive_int, solver_list

HELP = "every solver on the same seeded gymnasium episodes (physics)"

DEFAULT_SOLVERS = "bezier,fabrik,ccd,jacobian-dls"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    parser.add_argument(
        "--solvers",
        type=solver_list(extra=EXTERNAL),
        default=DEFAULT_SOLVERS,
        help="comma-separated names from bezier_ik.SOLVERS, or mink, ikpy (skipped with the "
        f"reason when not installed) (default: {DEFAULT_SOLVERS})",
    )
    parser.add_argument(
        "--episodes",
        type=positive_int,
        default=20,
        help="episodes per scenario (default: 20)",
    )
    parser.add_argument(
        "--obstacles",
        type=positive_int,
        default=3,
        metavar="K",
        help="obstacle slots; each obstacle episode has 1..K obstacles (default: 3)",
    )
    parser.add_argument(
        "--mode",
        choices=("once", "track", "plan"),
        default="once",
        help="solve once per episode and jump there, solve at every step from the current pose, "
        "or solve once and follow a collision-free planned path (default: once)",
    )
    parser.add_argument(
        "--max-steps", type=positive_int, default=200, help="step limit per episode (default: 200)"
    )
    add_common_options(parser, out="out/compare", seed="episode 0")


def run(args: argparse.Namespace) -> int:
    """Run the comparison and write compare.md, .csv, .json and PNG plots to ``--out``.

    Returns:
        0, or 1 when no solver ran an episode (each failed; compare.md says why).
    """
    from sim.reports.compare import write  # noqa: PLC0415 (MuJoCo on demand)
    from sim.studies.compare import run_comparison  # noqa: PLC0415

    comparison = run_comparison(
        args.solvers,
        episodes=args.episodes,
        seed=args.seed,
        obstacles=args.obstacles,
        mode=args.mode,
        max_steps=args.max_steps,
        progress=not args.no_progress,
    )
    path = write(comparison, args.out)
    for name, why in comparison.skipped.items():
        print(f"compare: skipped {name}: {why}", file=sys.stderr)
    print(path.read_text(encoding="utf-8"))
    print(f"wrote {path} (and compare.csv, compare.json, PNG plots beside it)")
    return 0 if comparison.summaries else 1


def interrupted(args: argparse.Namespace) -> str:
    """The one line after Ctrl-C: the report is written at the end, so nothing changed."""
    return f"no report written; {args.out} holds what it held before"
