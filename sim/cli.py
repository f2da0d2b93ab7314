"""The ``bezier-ik`` command line.

Each subcommand lives in ``sim.commands.<name>``; only the chosen one is imported, so that
``bezier-ik bench`` (kinematics only) never imports MuJoCo.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

COMMANDS = {
    "trials": "reach trials in MuJoCo: solve, drive the actuators, measure reach and contacts",
    "compare": "every solver on the same seeded gymnasium episodes (physics)",
    "render": "one off-screen clip per trial (mp4 or gif)",
    "bench": "kinematic benchmark of every solver (no physics)",
    "paper": "the paper's figures and tables, reproduced beside ours",
    "report": "rebuild a sweep's report from its trials.jsonl (after a crash, too)",
}


def _parser(selected: str | None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="bezier-ik",
        description="Planar Bezier-curve IK: solvers, MuJoCo trials, clips and benchmarks.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, help_text in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if name == selected:
            module = importlib.import_module(f"sim.commands.{name}")
            module.add_arguments(p)
            p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the process exit code."""
    args_in = list(sys.argv[1:] if argv is None else argv)
    selected = next((a for a in args_in if not a.startswith("-")), None)
    parser = _parser(selected if selected in COMMANDS else None)
    args = parser.parse_args(args_in)
    return int(args._run(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
