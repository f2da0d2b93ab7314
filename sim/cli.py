"""The ``bezier-ik`` command line.

Each subcommand lives in ``sim.commands.<name>``; only the chosen one is imported, so that
``bezier-ik bench`` (kinematics only) never imports MuJoCo. What every command shares is
handled once, here:

- bad input is one line on stderr naming the option, what was expected and what was given,
  exit 2 (argparse's errors, and :class:`sim.commands.UsageError` from a command's early
  checks), before any work starts;
- Ctrl-C prints one line (the command's ``interrupted(args)`` summary, when it has one) and
  exits 130 (128 + SIGINT), without a traceback;
- a closed stdout (``bezier-ik ... | head``) ends the command quietly with exit 141
  (128 + SIGPIPE), as a command killed by the pipe would.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import NoReturn

COMMANDS = {
    "trials": "reach trials in MuJoCo: solve, drive the actuators, measure reach and contacts",
    "compare": "every solver on the same seeded gymnasium episodes (physics)",
    "render": "one off-screen clip per trial (mp4 or gif)",
    "bench": "kinematic benchmark of every solver (no physics)",
    "paper": "the paper's figures and tables, reproduced beside ours",
    "report": "rebuild a sweep's report from its trials.jsonl (after a crash, too)",
    "map": "workspace maps: every cell of a grid over the reachable disc, one batch per solver",
}

EXIT_USAGE = 2
EXIT_INTERRUPTED = 128 + signal.SIGINT
EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE


class _Parser(argparse.ArgumentParser):
    """argparse, with errors on one line (the usage is one ``--help`` away)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def version() -> str:
    """The installed distribution's version (package metadata), or why there is none."""
    from importlib.metadata import PackageNotFoundError  # noqa: PLC0415
    from importlib.metadata import version as dist_version  # noqa: PLC0415

    try:
        return dist_version("bezier-ik")
    except PackageNotFoundError:
        return "unknown (not installed: run from a source tree)"


def _parser(selected: str | None) -> tuple[argparse.ArgumentParser, ModuleType | None]:
    parser = _Parser(
        prog="bezier-ik",
        description="Planar Bezier-curve IK: solvers, MuJoCo trials, clips and benchmarks.",
    )
    parser.add_argument(
        "--version", action="version", version=f"bezier-ik {version()}", help="print the version"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    chosen = None
    for name, help_text in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == selected:
            chosen = importlib.import_module(f"sim.commands.{name}")
            chosen.add_arguments(p)
    return parser, chosen


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush cannot fail again."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)


def _interrupted(module: ModuleType | None, args: argparse.Namespace | None, prog: str) -> int:
    summary = getattr(module, "interrupted", None)
    note = summary(args) if summary is not None and args is not None else None
    print(f"{prog}: interrupted{f'; {note}' if note else ''}", file=sys.stderr, flush=True)
    return EXIT_INTERRUPTED


def _run(args_in: list[str]) -> int:
    """Parse, check and run one command; every way out is an exit code."""
    from sim.commands import UsageError  # noqa: PLC0415

    selected = next((a for a in args_in if not a.startswith("-")), None)
    prog = f"bezier-ik {selected}" if selected in COMMANDS else "bezier-ik"
    module: ModuleType | None = None
    args: argparse.Namespace | None = None
    try:
        parser, module = _parser(selected if selected in COMMANDS else None)
        try:
            args = parser.parse_args(args_in)
        except SystemExit as done:  # --help, --version, or a bad option (already printed)
            return done.code if isinstance(done.code, int) else EXIT_USAGE
        return int(module.run(args) or 0) if module is not None else EXIT_USAGE
    except UsageError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        return _interrupted(module, args, prog)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the process exit code."""
    try:
        code = _run(list(sys.argv[1:] if argv is None else argv))
        sys.stdout.flush()  # a closed pipe shows here, not in the interpreter's last flush
        return code
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE


if __name__ == "__main__":
    sys.exit(main())
