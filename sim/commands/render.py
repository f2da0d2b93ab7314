"""``bezier-ik render``: one off-screen clip per trial (mp4 or gif)."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from . import add_common_options, solver_name

HELP = "one off-screen clip per trial (mp4 or gif)"

SCENES = ("paper-fig10a", "paper-fig10b", "none")


def _point(text: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y (two numbers), got {text!r}") from None
    return x, y


def _size(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"(\d+)[xX](\d+)", text.strip())
    if not match:
        raise argparse.ArgumentTypeError(f"expected WxH in pixels (e.g. 640x480), got {text!r}")
    return int(match[1]), int(match[2])


def _fps(text: str) -> float:
    value = float(text)
    if not value > 0:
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
    parser.add_argument(
        "--solver", type=solver_name, default="bezier", help="solver name (default: bezier)"
    )
    parser.add_argument(
        "--motion", default=None, help="how the arm moves to the solution (sim.run_trial's motion)"
    )
    parser.add_argument("--fps", type=_fps, default=30.0, help="frame rate (default: 30)")
    parser.add_argument("--size", type=_size, default=(640, 480), help="WxH (default: 640x480)")
    parser.add_argument(
        "--format", choices=("mp4", "gif"), default="mp4", help="clip format (default: mp4)"
    )
    parser.add_argument(
        "--quality", action="store_true", help="shadows, reflections, multisampling (slower)"
    )
    parser.add_argument("--no-overlays", action="store_true", help="draw the arm only")
    add_common_options(parser, out="out/render", progress=False)


def _name(index: int, target: tuple[float, float], scene: str, solver: str) -> str:
    stem = f"{index:02d}_{solver}_{target[0]:g}_{target[1]:g}"
    return stem if scene == "none" else f"{stem}_{scene}"


def run(args: argparse.Namespace) -> int:
    """Run one trial per target and write one clip each to ``--out``; print each path."""
    from sim.render.backend import backend_status  # noqa: PLC0415

    status = backend_status()
    if status is not None:
        print(f"render: {status}", file=sys.stderr)
        return 1

    from bezier_ik.scenes import PAPER_JOINTS, PAPER_OBSTACLE_SCENES, PAPER_TARGETS  # noqa: PLC0415
    from sim.pipeline.trial import run_trial  # noqa: PLC0415
    from sim.render.clips import render_trial  # noqa: PLC0415

    scene = next((s for s in PAPER_OBSTACLE_SCENES if s.name == args.scene), None)
    if args.target:
        targets = list(args.target)
    elif scene is not None:
        targets = [tuple(float(v) for v in scene.target)]
    else:
        targets = [tuple(float(v) for v in t) for t in PAPER_TARGETS]
    options = {} if args.motion is None else {"motion": args.motion}
    if scene is not None:
        options.update(obstacles=scene.obstacles, link_radius=scene.link_radius)
    width, height = args.size
    out = Path(args.out)
    for i, target in enumerate(targets):
        try:
            trial = run_trial(
                target,
                joints=scene.joints if scene is not None else PAPER_JOINTS,
                solver=args.solver,
                **options,
            )
            path = render_trial(
                trial,
                out / f"{_name(i, target, args.scene, args.solver)}.{args.format}",
                fps=args.fps,
                width=width,
                height=height,
                quality=args.quality,
                overlays=not args.no_overlays,
            )
        except ValueError as exc:
            print(f"render: {exc}", file=sys.stderr)
            return 2
        ik = trial.ik
        print(
            f"{path}  ik {ik.status.value}, reach error {trial.reach_error:.2e}, "
            f"collided {trial.collided}"
        )
    return 0
