"""Subcommands of the ``bezier-ik`` command line, one module each.

Each module defines ``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``,
and imports MuJoCo only inside ``run`` where it needs it. It may also define
``interrupted(args) -> str | None``: after Ctrl-C, ``sim.cli`` prints that one line (what
finished, where it is) and exits 130.

Bad input is caught before any work starts, with one line that names the option, what was
expected and what was given (exit 2): single values by the argparse types here (``--out``,
``--solver``/``--solvers``, counts, ``--option NAME=VALUE``), values that depend on each other
(options against the chosen solver) by :func:`check_solver_options`, which raises
:class:`UsageError`. The options several commands share come from :func:`add_common_options`,
so that they read and behave the same in every command.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "MOTIONS",
    "UsageError",
    "add_common_options",
    "add_option_flag",
    "add_solver_options",
    "check_solver_options",
    "out_dir",
    "positive_int",
    "solver_list",
    "solver_name",
    "solver_option",
]

MOTIONS = ("interpolate", "track", "step")
"""How a trial moves the arm (``sim.pipeline.trial.MOTIONS``, named here without MuJoCo)."""


class UsageError(Exception):
    """A bad command-line value found after parsing: ``sim.cli`` prints one line, exits 2.

    Args:
        option: The option, as typed (``--option``).
        expected: What it takes.
        given: What it got.
    """

    def __init__(self, option: str, expected: str, given: object) -> None:
        super().__init__(f"argument {option}: expected {expected}, got {given}")
        self.option, self.expected, self.given = option, expected, given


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


def _registered() -> list[str]:
    from bezier_ik import SOLVERS  # noqa: PLC0415 (numpy only; loaded when parsing)

    return list(SOLVERS)


def solver_name(text: str) -> str:
    """An argparse type: the name of a solver in :data:`bezier_ik.SOLVERS`.

    Raises:
        argparse.ArgumentTypeError: Unknown name; the message lists the valid ones.
    """
    names = _registered()
    if text not in names:
        raise argparse.ArgumentTypeError(
            f"unknown solver: expected one of {', '.join(names)}, got {text!r}"
        )
    return text


def solver_list(extra: Sequence[str] = ()) -> Any:
    """An argparse type for comma-separated solver names (blanks dropped, duplicates kept once).

    Args:
        extra: Names accepted beside :data:`bezier_ik.SOLVERS` (``bench`` and ``compare`` take
            :data:`sim.external.EXTERNAL`).

    Returns:
        The type: ``text -> list[str]``, raising ``argparse.ArgumentTypeError`` for an unknown
        name (the message lists the valid ones) or an empty list.
    """

    def names(text: str) -> list[str]:
        valid = [*_registered(), *extra]
        chosen = list(dict.fromkeys(n.strip() for n in text.split(",") if n.strip()))
        unknown = [n for n in chosen if n not in valid]
        if unknown or not chosen:
            # Not map(): importing the subcommand sim.commands.map binds `map` in this package.
            listed = ", ".join(repr(n) for n in unknown)
            what = f"unknown solver {listed}" if unknown else "no solver"
            raise argparse.ArgumentTypeError(
                f"{what}: expected comma-separated names from {', '.join(valid)}, got {text!r}"
            )
        return chosen

    return names


def out_dir(text: str) -> Path:
    """An argparse type: an output folder that exists and is writable, or can be created.

    Nothing is created; a file is created and removed again in the nearest existing folder,
    which is the one test of writability that also holds for root and read-only mounts.

    Raises:
        argparse.ArgumentTypeError: Empty, a file, inside a file, or not writable.
    """
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a folder, got ''")
    path = Path(text).expanduser()
    try:
        if path.exists() and not path.is_dir():
            raise argparse.ArgumentTypeError(f"expected a folder, got the file {text!r}")
        existing = path
        while not existing.exists():
            existing = existing.parent
        if not existing.is_dir():
            raise argparse.ArgumentTypeError(
                f"expected a folder, got {text!r}, inside the file {str(existing)!r}"
            )
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError as exc:
        where = exc.filename or text
        raise argparse.ArgumentTypeError(
            f"expected a writable folder, got {text!r} ({where}: {exc.strerror})"
        ) from None
    return path


def solver_option(text: str) -> tuple[str, Any]:
    """An argparse type: ``NAME=VALUE``, the value an int, float, true/false, JSON list or text.

    Whether the solver takes it is checked by :func:`check_solver_options`.

    Raises:
        argparse.ArgumentTypeError: Not ``NAME=VALUE`` with an identifier for NAME.
    """
    name, sep, value = text.partition("=")
    if not sep or not name.isidentifier() or not value:
        raise argparse.ArgumentTypeError(
            f"expected NAME=VALUE (for example tol=1e-9), got {text!r}"
        )
    for kind in (int, float):
        try:
            return name, kind(value)
        except ValueError:
            pass
    if value.startswith("["):  # a list, e.g. joint_limits=[[-1.5,1.5],[-3,3]]
        try:
            return name, json.loads(value)
        except json.JSONDecodeError as exc:
            raise argparse.ArgumentTypeError(
                f"expected a JSON list after {name}=, got {value!r} ({exc.msg})"
            ) from None
    return name, {"true": True, "false": False}.get(value.lower(), value)


def check_solver_options(
    solver: str,
    options: Iterable[tuple[str, Any]],
    *,
    joints: Any = None,
    trial: bool = False,
) -> dict[str, Any]:
    """The options as a mapping, checked by the solver itself on the command's chain.

    The problem (the chain the command solves, target at its tip) takes no iterations, so the
    check costs well under a millisecond; the solver's own validation decides
    (``bezier_ik.BezierIKError``). Checking on the command's own chain matters for per-link
    options: ``joint_limits`` must hold one pair per link of *that* chain.

    Args:
        solver: Name in :data:`bezier_ik.SOLVERS`.
        options: ``(name, value)`` pairs from ``--option``.
        joints: The chain the command solves (m, 2) [link units]; default the paper's arm.
        trial: The options go to :func:`sim.run_trial`, which also takes
            ``joint_limits=model`` / ``auto`` (the arm model's ranges, checked here as
            :func:`sim.pipeline.params.joint_ranges` of the chain).

    Returns:
        The options as a mapping (a later repeat of a name wins).

    Raises:
        UsageError: The solver rejects an option; names ``--option`` and the solver's reason.
    """
    from bezier_ik import SOLVERS, BezierIKError  # noqa: PLC0415
    from bezier_ik.scenes import PAPER_JOINTS  # noqa: PLC0415

    chosen = dict(options)
    # (not map(): the ``map`` subcommand's module shadows the builtin in this package)
    chain = [tuple(float(v) for v in row) for row in (PAPER_JOINTS if joints is None else joints)]
    checked = dict(chosen)
    if trial and chosen.get("joint_limits") in ("model", "auto"):
        from sim.pipeline.params import joint_ranges  # noqa: PLC0415 (numpy only)

        checked["joint_limits"] = joint_ranges(len(chain) - 1).tolist()
    try:
        SOLVERS[solver](chain, chain[-1], **checked)
    except BezierIKError as exc:
        given = " ".join(f"{k}={v!r}" for k, v in chosen.items())
        raise UsageError("--option", f"options that {solver} takes ({exc})", given) from None
    return chosen


def add_solver_options(parser: argparse.ArgumentParser) -> None:
    """Add ``--solver NAME`` (default bezier) and the repeatable ``--option NAME=VALUE``."""
    parser.add_argument(
        "--solver",
        type=solver_name,
        default="bezier",
        help="solver name from bezier_ik.SOLVERS (default: bezier)",
    )
    add_option_flag(parser)


def add_option_flag(parser: argparse.ArgumentParser, *, scope: str = "the solver") -> None:
    """Add the repeatable ``--option NAME=VALUE``; ``scope`` says whose options they are."""
    parser.add_argument(
        "--option",
        type=solver_option,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"option of {scope}, repeatable, checked before any work (for example "
        "--option tol=1e-9; default: none, the solver's defaults)",
    )


def add_common_options(
    parser: argparse.ArgumentParser,
    *,
    out: str,
    seed: str | None = None,
    seed_default: int = 0,
    progress: str | None = "the progress bar",
) -> None:
    """Add ``--out DIR``, ``--no-progress``, and ``--seed N`` when the command draws anything.

    Args:
        parser: The command's parser.
        out: Default output folder.
        seed: What the seed seeds, for its help text; ``None`` adds no ``--seed``.
        seed_default: The seed's default.
        progress: What ``--no-progress`` hides; ``None`` for a command without progress output
            (it still takes the flag, so that scripts can pass it to every command).
    """
    parser.add_argument(
        "--out",
        type=out_dir,
        default=out,
        metavar="DIR",
        help=f"output folder, created if missing; a later run replaces the files an earlier "
        f"run of the same command wrote there and nothing else (default: {out})",
    )
    if seed is not None:
        parser.add_argument(
            "--seed",
            type=int,
            default=seed_default,
            help=f"seed of {seed} (default: {seed_default})",
        )
    helps = (
        f"hide {progress} (default: shown)"
        if progress
        else "accepted like in every command; this one shows no progress bar (default: none)"
    )
    parser.add_argument("--no-progress", action="store_true", help=helps)

