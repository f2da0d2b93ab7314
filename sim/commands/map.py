"""``bezier-ik map``: the workspace on a grid, solved in one batch per solver, drawn per solver.

Imports no MuJoCo: the study, :mod:`sim.studies.maps`, needs only numpy (matplotlib for the
panels, tqdm for the progress bar).
"""

from __future__ import annotations

import argparse

from . import (
    add_common_options,
    add_option_flag,
    check_solver_options,
    positive_int,
    solver_list,
)

HELP = "workspace maps: every cell of a grid over the reachable disc, one batch per solver"


def scene_spec(text: str) -> str:
    """An argparse type: ``none``, ``paper`` or ``random:N`` with N >= 1.

    Raises:
        argparse.ArgumentTypeError: Anything else.
    """
    kind, sep, count = text.partition(":")
    if text in ("none", "paper") or (kind == "random" and sep and count.isdigit() and int(count)):
        return text
    raise argparse.ArgumentTypeError(
        f"expected none, paper (Fig. 10 b's two discs) or random:N (N >= 1 seeded discs), "
        f"got {text!r}"
    )


def grid_size(text: str) -> int:
    """An argparse type: cells per side, an integer >= 2.

    Raises:
        argparse.ArgumentTypeError: Not an integer >= 2.
    """
    value = positive_int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"expected an integer >= 2 cells per side, got {value}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    from sim.studies.maps import DEFAULT_GRID, QUICK_GRID  # noqa: PLC0415 (numpy only)

    parser.add_argument(
        "--scene",
        type=scene_spec,
        default="none",
        help="obstacles: none, paper (the paper's Fig. 10 b discs, links of radius 0.05) or "
        "random:N (N seeded discs over the workspace, clear of the start pose) (default: none)",
    )
    parser.add_argument(
        "--solvers",
        type=solver_list(),
        default=["bezier", "fabrik"],
        help="comma-separated names from bezier_ik.SOLVERS; bezier and fabrik run as batches, "
        "the others row by row (default: bezier,fabrik)",
    )
    parser.add_argument(
        "--grid",
        type=grid_size,
        default=None,
        help=f"cells along each side of the square around the reachable disc (default: "
        f"{DEFAULT_GRID}; {QUICK_GRID} with --quick)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help=f"short run: a {QUICK_GRID} x {QUICK_GRID} grid (default: off)",
    )
    add_option_flag(parser, scope="every chosen solver")
    add_common_options(parser, out="out/map", seed="the random obstacles (--scene random:N)")


def run(args: argparse.Namespace) -> int:
    """Map the workspace, write map.md/.json/.npz/.png to ``--out``, print the summary."""
    from sim.reports.maps import write  # noqa: PLC0415 (matplotlib on demand)
    from sim.studies.maps import DEFAULT_GRID, QUICK_GRID, run_maps  # noqa: PLC0415

    options: dict = {}
    for solver in args.solvers:
        options = check_solver_options(solver, args.option)
    grid = args.grid or (QUICK_GRID if args.quick else DEFAULT_GRID)
    data = run_maps(
        args.solvers,
        scene=args.scene,
        grid=grid,
        seed=args.seed,
        options=options,
        progress=not args.no_progress,
    )
    path = write(data, args.out)
    print(path.read_text(encoding="utf-8"), end="")
    print(f"\nwrote: {path} (and map.json, map.npz, map.png beside it)")
    return 0


def interrupted(args: argparse.Namespace) -> str:
    """The one line after Ctrl-C: the files land together at the end, so nothing changed."""
    return f"no map written; {args.out} holds what it held before"
