"""Subcommands of the ``bezier-ik`` command line, one module each.

Each module defines ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``,
and imports MuJoCo only inside ``run`` where it needs it. The options several commands share
(``--out``, ``--seed``, ``--no-progress``, solver lists, counts) come from the helpers here, so
that they read and behave the same in every command.
"""

from __future__ import annotations

import argparse

__all__ = ["add_common_options", "positive_int", "solver_name", "solver_names"]


def positive_int(text: str) -> int:
    """An argparse type: an integer >= 1.

    Raises:
        argparse.ArgumentTypeError: ``text`` is not an integer >= 1.
    """
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {value}")
    return value


def solver_name(text: str) -> str:
    """An argparse type: the name of a solver in :data:`bezier_ik.SOLVERS`.

    Raises:
        argparse.ArgumentTypeError: Unknown name; the message lists the valid ones.
    """
    from bezier_ik import SOLVERS  # noqa: PLC0415 (numpy only; loaded when parsing)

    if text not in SOLVERS:
        raise argparse.ArgumentTypeError(f"expected one of {', '.join(SOLVERS)}, got {text!r}")
    return text


def solver_names(text: str) -> list[str]:
    """Comma-separated solver names, blanks dropped (may be empty: the command decides)."""
    return [name.strip() for name in text.split(",") if name.strip()]


def add_common_options(
    parser: argparse.ArgumentParser,
    *,
    out: str,
    seed: str | None = None,
    progress: bool = True,
) -> None:
    """Add ``--out DIR``, and ``--seed N`` (default 0) and ``--no-progress`` when asked.

    Args:
        parser: The command's parser.
        out: Default output folder.
        seed: What the seed seeds, for its help text; ``None`` adds no ``--seed``.
        progress: Add ``--no-progress`` (the command shows a progress bar).
    """
    parser.add_argument("--out", default=out, help=f"output folder (default: {out})")
    if seed is not None:
        parser.add_argument("--seed", type=int, default=0, help=f"seed of {seed} (default: 0)")
    if progress:
        parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
