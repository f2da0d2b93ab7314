"""``bezier-ik render``: one off-screen clip per trial (mp4 or gif)."""

from __future__ import annotations

import argparse
import math
import re
import sys
from typing import Any

from . import (
    MOTIONS,
    UsageError,
    add_common_options,
    add_solver_options,
    check_solver_options,
)

HELP = "one off-screen clip per trial (mp4 or gif)"

SCENES = ("paper-fig10a", "paper-fig10b", "none")


def _point(text: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y (two numbers), got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise argparse.ArgumentTypeError(f"expected X,Y (two finite numbers), got {text!r}")
    return x, y


def _size(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"(\d+)[xX](\d+)", text.strip())
    if not match or min(int(match[1]), int(match[2])) < 16:
        raise argparse.ArgumentTypeError(
            f"expected WxH in pixels, each >= 16 (e.g. 640x480), got {text!r}"
        )
    return int(match[1]), int(match[2])


def _fps(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive frame rate, got {text!r}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    parser.add_argument(
        "--target",
        type=_point,
        action="append",
        metavar="X,Y",
        help="target in the paper's plane; repeat for several trials (default: the scene's "
        "target, or the paper's nine targets without a scene)",
    )
    parser.add_argument(
        "--scene", choices=SCENES, default="none", help="obstacle scene (default: none)"
    )
    add_solver_options(parser)
    parser.add_argument(
        "--motion",
        choices=MOTIONS,
        default="interpolate",
        help="how the arm moves to the solution (default: interpolate)",
    )
    parser.add_argument(
        "--fps",
        type=_fps,
        default=30.0,
        help="frame rate [1/s], at most 50 for gif (default: 30)",
    )
    parser.add_argument(
        "--size", type=_size, default=(640, 480), help="WxH [px], even for mp4 (default: 640x480)"
    )
    parser.add_argument(
        "--format", choices=("mp4", "gif"), default="mp4", help="clip format (default: mp4)"
    )
    parser.add_argument(
        "--quality",
        action="store_true",
        help="shadows, reflections, multisampling (slower; default: off)",
    )
    parser.add_argument(
        "--no-overlays", action="store_true", help="draw the arm only (default: overlays drawn)"
    )
    add_common_options(parser, out="out/render", progress="the progress bar over the clips")


def _check(args: argparse.Namespace) -> dict[str, Any]:
    """The checks across options, before any trial; returns the solver options."""
    from sim.render.clips import GIF_MAX_FPS  # noqa: PLC0415 (imports MuJoCo: not at parse time)

    if args.format == "gif" and args.fps > GIF_MAX_FPS:
        raise UsageError("--fps", f"at most {GIF_MAX_FPS:g} for --format gif", f"{args.fps:g}")
    width, height = args.size
    if args.format == "mp4" and (width % 2 or height % 2):
        raise UsageError("--size", "an even width and height for --format mp4", f"{width}x{height}")
    return check_solver_options(args.solver, args.option, trial=True)


def _name(index: int, target: tuple[float, float], scene: str, solver: str) -> str:
    stem = f"{index:02d}_{solver}_{target[0]:g}_{target[1]:g}"
    return stem if scene == "none" else f"{stem}_{scene}"


def run(args: argparse.Namespace) -> int:
    """Run one trial per target and write one clip each to ``--out``; print each path.

    The clips replace those of the previous ``render`` run in ``--out`` (see
    :class:`sim.reports.common.OutputSet`); each lands, whole, when it is done.
    """
    options = _check(args)
    from sim.render.backend import backend_status  # noqa: PLC0415

    status = backend_status()
    if status is not None:
        print(f"bezier-ik render: {status}", file=sys.stderr)
        return 1

    from tqdm import tqdm  # noqa: PLC0415

    from bezier_ik.scenes import PAPER_JOINTS, PAPER_OBSTACLE_SCENES, PAPER_TARGETS  # noqa: PLC0415
    from sim._files import OutputSet  # noqa: PLC0415
    from sim.pipeline.trial import run_trial  # noqa: PLC0415
    from sim.render.clips import render_trial  # noqa: PLC0415

    scene = next((s for s in PAPER_OBSTACLE_SCENES if s.name == args.scene), None)
    if args.target:
        targets = list(args.target)
    elif scene is not None:
        targets = [tuple(float(v) for v in scene.target)]
    else:
        targets = [tuple(float(v) for v in t) for t in PAPER_TARGETS]
    if scene is not None:
        options.update(obstacles=scene.obstacles, link_radius=scene.link_radius)
    width, height = args.size
    clips = OutputSet(args.out, "render")
    args.written = clips.committed
    with clips:  # on an exception, the clip in progress is discarded; finished ones stay
        for i, target in enumerate(tqdm(targets, desc="clips", disable=args.no_progress)):
            trial = run_trial(
                target,
                joints=scene.joints if scene is not None else PAPER_JOINTS,
                solver=args.solver,
                motion=args.motion,
                **options,
            )
            name = f"{_name(i, target, args.scene, args.solver)}.{args.format}"
            render_trial(
                trial,
                clips.stage(name),
                fps=args.fps,
                width=width,
                height=height,
                quality=args.quality,
                overlays=not args.no_overlays,
            )
            (path,) = clips.commit()
            args.written = clips.committed
            print(
                f"{path}  ik {trial.status}, outcome {trial.outcome}, "
                f"reach error {trial.reach_error:.2e}, collided {trial.collided}"
            )
    return 0


def interrupted(args: argparse.Namespace) -> str:
    """The one line after Ctrl-C: how many clips are finished, and where."""
    written = getattr(args, "written", [])
    return f"{len(written)} clip(s) finished in {args.out}" if written else "no clip finished"
