"""``bezier-ik report DIR``: rebuild a sweep's report from its stream (after a crash, too)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import out_dir

HELP = "rebuild report.md, trials.csv and trials.json from a sweep's trials.jsonl"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    parser.add_argument(
        "folder",
        nargs="?",
        default="out/trials",
        help="the sweep's folder: the --out of bezier-ik trials (default: out/trials)",
    )
    parser.add_argument(
        "--out",
        type=out_dir,
        default=None,
        metavar="DIR",
        help="where to write the report (default: the sweep's folder)",
    )
    parser.add_argument(
        "--no-progress",
        action="store_true",
        help="accepted like in every command; this one shows no progress bar (default: none)",
    )


def rebuild(folder: str | Path, out: str | Path | None = None) -> Path:
    """Write the trials report of the stream in ``folder`` (to ``out``, default ``folder``).

    Rows are reported once per trial, in the sweep's order when ``sweep.json`` gives it (so a
    resumed sweep reports like an uninterrupted one), and a torn last line is left out.

    Returns:
        Path of ``report.md``.

    Raises:
        FileNotFoundError: No stream in ``folder``.
        sim.sweeps.stream.StreamError: A broken line inside the stream.
    """
    from sim.reports.trials import write  # noqa: PLC0415 (matplotlib, MuJoCo)
    from sim.sweeps.stream import STREAM, read_manifest, sorted_rows  # noqa: PLC0415

    folder = Path(folder)
    manifest = read_manifest(folder)
    order = [str(t) for t in manifest["trials"]] if manifest else []
    rows, counts = sorted_rows(folder / STREAM, order)
    planned = len(order) if manifest else None
    return write(rows, folder if out is None else out, planned=planned,
                 duplicates=counts["duplicates"])  # fmt: skip


def run(args: argparse.Namespace) -> int:
    """Rebuild the report; returns the exit code."""
    from sim.sweeps.stream import STREAM, StreamError  # noqa: PLC0415

    stream = Path(args.folder) / STREAM
    if not stream.is_file():
        print(f"report: no {STREAM} in {args.folder} (bezier-ik trials --out writes it)",
              file=sys.stderr)  # fmt: skip
        return 2
    try:
        path = rebuild(args.folder, args.out)
    except StreamError as exc:
        print(f"report: {exc}", file=sys.stderr)
        return 1
    print(f"report: {path}")
    return 0
