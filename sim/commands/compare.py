"""``bezier-ik compare``: every solver on the same seeded gymnasium episodes, in physics."""

from __future__ import annotations

import argparse
import sys

HELP = "every solver on the same seeded gymnasium episodes (physics)"

DEFAULT_SOLVERS = "bezier,fabrik,ccd,jacobian-dls"


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    parser.add_argument(
        "--solvers",
        default=DEFAULT_SOLVERS,
        help=f"comma-separated names from bezier_ik.SOLVERS (default: {DEFAULT_SOLVERS}); "
        "names that are not registered are reported as skipped",
    )
    parser.add_argument("--episodes", type=_positive, default=20, help="episodes per scenario")
    parser.add_argument("--seed", type=int, default=0, help="seed of episode 0 (default: 0)")
    parser.add_argument(
        "--obstacles",
        type=_positive,
        default=3,
        metavar="K",
        help="obstacle slots; each obstacle episode has 1..K obstacles (default: 3)",
    )
    parser.add_argument(
        "--mode",
        choices=("once", "track"),
        default="once",
        help="solve once per episode, or at every step from the current pose (default: once)",
    )
    parser.add_argument(
        "--max-steps", type=_positive, default=200, help="step limit per episode (default: 200)"
    )
    parser.add_argument("--out", default="out/compare", help="output folder (default: out/compare)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def run(args: argparse.Namespace) -> int:
    """Run the comparison and write compare.md, .csv, .json and PNG plots to ``--out``."""
    from sim.compare import run_comparison, write_report  # noqa: PLC0415 (MuJoCo on demand)

    names = [name.strip() for name in args.solvers.split(",") if name.strip()]
    if not names:
        print("compare: --solvers names no solver", file=sys.stderr)
        return 2
    comparison = run_comparison(
        names,
        episodes=args.episodes,
        seed=args.seed,
        obstacles=args.obstacles,
        mode=args.mode,
        max_steps=args.max_steps,
        progress=not args.no_progress,
    )
    paths = write_report(comparison, args.out)
    for name, why in comparison.skipped.items():
        print(f"compare: skipped {name}: {why}", file=sys.stderr)
    print(paths["markdown"].read_text(encoding="utf-8"))
    print("wrote " + ", ".join(str(p) for p in paths.values()))
    return 0 if comparison.summaries else 1
