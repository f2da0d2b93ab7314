"""``bezier-ik trials``: reach trials in MuJoCo, with a report (and optional clips)."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Any

from . import (
    MOTIONS,
    add_common_options,
    add_solver_options,
    check_solver_options,
    positive_int,
)

HELP = "reach trials in MuJoCo: solve, drive the actuators, measure reach and contacts"


def _targets(text: str) -> tuple[str, int]:
    match = re.fullmatch(r"paper|random:(\d+)", text)
    if not match or (match[1] is not None and int(match[1]) < 1):
        raise argparse.ArgumentTypeError(f"expected 'paper' or 'random:N' (N >= 1), got {text!r}")
    return ("paper", 0) if match[1] is None else ("random", int(match[1]))


def _scene(text: str) -> tuple[str, int]:
    match = re.fullmatch(r"none|paper-obstacles|random:(\d+)", text)
    if not match or (match[1] is not None and int(match[1]) < 1):
        raise argparse.ArgumentTypeError(
            f"expected 'none', 'paper-obstacles' or 'random:N' (N >= 1), got {text!r}"
        )
    if match[1] is not None:
        return "random", int(match[1])
    return text, 0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    add_solver_options(parser)
    parser.add_argument(
        "--targets",
        type=_targets,
        default=("paper", 0),
        metavar="paper|random:N",
        help="the paper's nine targets on its arm, or N seeded random reachable targets "
        "(default: paper)",
    )
    parser.add_argument(
        "--scene",
        type=_scene,
        default=("none", 0),
        metavar="none|paper-obstacles|random:N",
        help="obstacle scenes added to the target trials: none, the paper's two (Fig. 10), "
        "or N seeded random disc scenes (default: none)",
    )
    parser.add_argument(
        "--motion",
        choices=MOTIONS,
        default="interpolate",
        help="how the arm moves to the solution (default: interpolate)",
    )
    parser.add_argument(
        "--processes",
        type=positive_int,
        default=None,
        help="worker processes (default: one per CPU, at most one per trial)",
    )
    parser.add_argument(
        "--clip",
        action="store_true",
        help="render a clip of each obstacle-scene trial (or the first trial) to OUT/clips "
        "(default: off)",
    )
    add_common_options(parser, out="out/trials", seed="the random targets and scenes")
    add_sweep_arguments(parser)


def add_sweep_arguments(parser: argparse.ArgumentParser) -> None:
    """The sweep's options: a sweep file, resume, the executor, trajectories."""
    parser.add_argument(
        "--sweep",
        metavar="FILE",
        default=None,
        help="a sweep in TOML: solvers, targets, scenes, motions, options, seeds (replaces "
        "--solver, --targets, --scene, --motion, --option and --seed; default: none)",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="finish the sweep in --out: keep the trials in OUT/trials.jsonl, run the rest "
        "(default: off, a new sweep)",
    )
    parser.add_argument(
        "--executor",
        choices=("local", "ray"),
        default="local",
        help="local worker processes, or Ray tasks (extra bezier-ik[ray]) (default: local)",
    )
    parser.add_argument(
        "--address",
        default=None,
        help="with --executor ray: the cluster's address (ray start --head prints it; "
        "default: start a local Ray instance)",
    )
    parser.add_argument(
        "--trajectories",
        action="store_true",
        help="also stream each trial's recorded trajectory to OUT/trajectories.jsonl "
        "(default: off)",
    )


_ONE_VALUE = {"solver": "bezier", "targets": ("paper", 0), "scene": ("none", 0),
              "motion": "interpolate", "option": [], "seed": 0}  # fmt: skip


def _sweep(args: argparse.Namespace) -> Any:
    """The sweep of the command line: the --sweep file, or one value per factor."""
    from sim.sweeps.spec import Sweep, SweepError  # noqa: PLC0415 (numpy only)

    if args.sweep is not None:
        given = [f"--{k}" for k, v in _ONE_VALUE.items() if getattr(args, k) != v]
        if given:
            raise SweepError(f"--sweep: the file describes the factors; drop {', '.join(given)}")
        return Sweep.from_toml(args.sweep)
    kind, count = args.targets
    scene, scenes = args.scene
    return Sweep(
        solvers=(args.solver,),
        targets=("paper",) if kind == "paper" else (f"random:{count}",),
        scenes=() if scene == "none" else (scene if not scenes else f"random:{scenes}",),
        motions=(args.motion,),
        options=(dict(args.option),),
        seeds=(args.seed,),
    )


def _pool(args: argparse.Namespace, trials: int) -> Any:
    import os  # noqa: PLC0415

    if args.executor == "ray":
        from sim.sweeps.ray_pool import RayPool  # noqa: PLC0415

        return RayPool(args.address, args.processes)
    from sim.pipeline.runner import ProcessPool  # noqa: PLC0415 (imports MuJoCo)

    return ProcessPool(min(trials, args.processes or os.cpu_count() or 1))


def _clips(trials: list[Any], out: Path) -> None:
    try:
        from sim.render.backend import backend_status  # noqa: PLC0415
        from sim.render.clips import render_trial  # noqa: PLC0415
    except ImportError as exc:
        print(f"trials: no clips: the renderer is not available ({exc})", file=sys.stderr)
        return
    status = backend_status()
    if status:
        print(f"trials: no clips: {status}", file=sys.stderr)
        return
    from sim.pipeline.runner import run_spec  # noqa: PLC0415

    # Physics is deterministic: the clip's trial, run again here, is the streamed one.
    for trial in [t for t in trials if t.scene] or trials[:1]:
        try:
            result = run_spec(trial.spec)
        except Exception as exc:  # a failed trial has no clip; the others still do
            print(f"trials: no clip of {trial.name}: {exc}", file=sys.stderr)
            continue
        path = render_trial(result, out / "clips" / f"{trial.name or 'trial'}.mp4")
        print(f"trials: clip {path}")


def run(args: argparse.Namespace) -> int:
    """Run the sweep, stream its trials, write the report; returns the exit code."""
    from sim.sweeps.engine import SweepInterrupted, run_sweep  # noqa: PLC0415
    from sim.sweeps.ray_pool import RayUnavailable  # noqa: PLC0415
    from sim.sweeps.spec import SweepError  # noqa: PLC0415

    from .report import rebuild  # noqa: PLC0415

    out = Path(args.out)
    try:
        if args.address is not None and args.executor != "ray":
            raise SweepError(f"--address: only with --executor ray, got {args.address!r}")
        sweep = _sweep(args)
        # Before MuJoCo loads: a bad option is one line, before any trial runs.
        for solver in sweep.solvers:
            for options in sweep.options:
                check_solver_options(solver, options.items(), trial=True)
        trials = sweep.trials()
        with _pool(args, len(trials)) as pool:
            done = run_sweep(
                trials,
                out,
                pool,
                sweep=sweep.describe(),
                resume=args.resume,
                trajectories=args.trajectories,
                progress=not args.no_progress,
            )
    except (SweepError, RayUnavailable) as exc:
        print(f"trials: {exc}", file=sys.stderr)
        return 2
    except SweepInterrupted as exc:
        print(f"trials: {exc}", file=sys.stderr)
        return 130
    report = rebuild(out)
    print(f"trials: {done.done} trials ({done.errors} failed this run) in {done.stream}; "
          f"report {report}")  # fmt: skip
    if done.stopped:
        print(f"trials: {done.stopped}", file=sys.stderr)
        return 1
    if args.clip:
        _clips(trials, out)
    return 0
