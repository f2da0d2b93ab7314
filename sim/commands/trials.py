"""``bezier-ik trials``: reach trials in MuJoCo, with a report (and optional clips)."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Any

from bezier_ik.scenes import PAPER_JOINTS, PAPER_LINK_RADIUS, PAPER_OBSTACLE_SCENES, PAPER_TARGETS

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


def _specs(args: argparse.Namespace) -> list[dict[str, Any]]:
    from sim.problems import trial_scenes, trial_targets  # noqa: PLC0415 (numpy only)

    common = {"solver": args.solver, "motion": args.motion, **dict(args.option)}
    specs: list[dict[str, Any]] = []
    kind, count = args.targets
    if kind == "paper":
        points = [tuple(float(v) for v in t) for t in PAPER_TARGETS]
    else:
        points = [tuple(float(v) for v in t) for t in trial_targets(args.seed, count)]
    for k, point in enumerate(points):
        name = "target-" + "-".join(f"{v:g}" for v in point).replace("--", "-m")
        specs.append(
            {
                "target": point,
                "joints": PAPER_JOINTS,
                "link_radius": PAPER_LINK_RADIUS,
                "name": name if kind == "paper" else f"random-target-{k:03d}",
                **common,
            }
        )
    scene, count = args.scene
    if scene == "paper-obstacles":
        scenes = [(s.name, s) for s in PAPER_OBSTACLE_SCENES]
    elif scene == "random":
        drawn = trial_scenes(args.seed, count)
        scenes = [(f"random-scene-{k:03d}", s) for k, s in enumerate(drawn)]
    else:
        scenes = []
    for name, s in scenes:
        specs.append(
            {
                "target": tuple(float(v) for v in s.target),
                "joints": s.joints,
                "obstacles": tuple(s.obstacles),
                "link_radius": s.link_radius,
                "name": name,
                "scene": True,
                **common,
            }
        )
    return specs


def _clips(results: list[Any], scene_names: set[str], out: Path) -> None:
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
    chosen = [r for r in results if r.name in scene_names] or results[:1]
    for result in chosen:
        path = render_trial(result, out / "clips" / f"{result.name or 'trial'}.mp4")
        print(f"trials: clip {path}")


def run(args: argparse.Namespace) -> int:
    """Run the trials and write the report; returns the exit code."""
    check_solver_options(args.solver, args.option)  # before MuJoCo loads: bad input fails fast
    from sim.pipeline.runner import run_trials  # noqa: PLC0415  (imports MuJoCo)
    from sim.reports.trials import write  # noqa: PLC0415

    specs = _specs(args)
    scene_names = {s["name"] for s in specs if s.pop("scene", False)}
    results = run_trials(specs, processes=args.processes, progress=not args.no_progress)
    out = Path(args.out)
    report = write(results, out)
    print(f"trials: {len(results)} trials; report {report}")
    if args.clip:
        _clips(results, scene_names, out)
    return 0


def interrupted(args: argparse.Namespace) -> str:
    """The one line after Ctrl-C: the finished trials in the streamed file, if there is one."""
    stream = Path(args.out) / "trials.jsonl"
    try:
        with stream.open("rb") as handle:
            done = sum(1 for line in handle if line.endswith(b"\n"))
    except OSError:
        return f"no trials written (the report in {args.out} is written when all have finished)"
    return f"{done} finished trial(s) in {stream}"
