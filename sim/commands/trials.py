"""``bezier-ik trials``: reach trials in MuJoCo, with a report (and optional clips)."""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np

from bezier_ik import Capsule, clearance
from bezier_ik.chain import link_lengths
from bezier_ik.scenes import (
    PAPER_JOINTS,
    PAPER_LINK_RADIUS,
    PAPER_OBSTACLE_RADIUS,
    PAPER_OBSTACLE_SCENES,
    PAPER_TARGETS,
)

from . import add_common_options, positive_int, solver_name

HELP = "reach trials in MuJoCo: solve, drive the actuators, measure reach and contacts"

MOTIONS = ("interpolate", "track", "step")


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


def _option(text: str) -> tuple[str, Any]:
    name, sep, value = text.partition("=")
    if not sep or not name.isidentifier():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    for kind in (int, float):
        try:
            return name, kind(value)
        except ValueError:
            pass
    return name, {"true": True, "false": False}.get(value.lower(), value)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the command's options."""
    parser.add_argument(
        "--solver", type=solver_name, default="bezier", help="solver name (default: bezier)"
    )
    parser.add_argument(
        "--targets",
        type=_targets,
        default=("paper", 0),
        metavar="paper|random:N",
        help="the paper's nine targets on its arm, or N seeded random reachable targets",
    )
    parser.add_argument(
        "--scene",
        type=_scene,
        default=("none", 0),
        metavar="none|paper-obstacles|random:N",
        help="obstacle scenes added to the target trials: none, the paper's two (Fig. 10), "
        "or N seeded random disc scenes",
    )
    parser.add_argument("--motion", choices=MOTIONS, default="interpolate")
    parser.add_argument(
        "--processes",
        type=positive_int,
        default=None,
        help="worker processes (default: one per CPU, at most one per trial)",
    )
    parser.add_argument(
        "--option",
        type=_option,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="solver option, repeatable (for example --option tol=1e-9)",
    )
    parser.add_argument(
        "--clip",
        action="store_true",
        help="render a clip of each obstacle-scene trial (or the first trial) to OUT/clips",
    )
    add_common_options(parser, out="out/trials", seed="the random targets and scenes")


def _specs(args: argparse.Namespace) -> list[dict[str, Any]]:
    common = {"solver": args.solver, "motion": args.motion, **dict(args.option)}
    rng = np.random.default_rng(args.seed)
    total = float(link_lengths(PAPER_JOINTS).sum())

    def random_target() -> tuple[float, float]:
        # Uniform over the reachable upper half disc, away from the base and the rim.
        r = math.sqrt(rng.uniform(0.3**2, (0.95 * total) ** 2))
        a = rng.uniform(0.05, math.pi - 0.05)
        return (r * math.cos(a), r * math.sin(a))

    specs: list[dict[str, Any]] = []
    kind, count = args.targets
    if kind == "paper":
        points = [tuple(float(v) for v in t) for t in PAPER_TARGETS]
    else:
        points = [random_target() for _ in range(count)]
    for point in points:
        name = "target-" + "-".join(f"{v:g}" for v in point).replace("--", "-m")
        specs.append(
            {
                "target": point,
                "joints": PAPER_JOINTS,
                "link_radius": PAPER_LINK_RADIUS,
                "name": name if kind == "paper" else f"random-target-{len(specs):03d}",
                **common,
            }
        )
    scene, count = args.scene
    if scene == "paper-obstacles":
        for s in PAPER_OBSTACLE_SCENES:
            specs.append(
                {
                    "target": tuple(s.target),
                    "joints": s.joints,
                    "obstacles": s.obstacles,
                    "link_radius": s.link_radius,
                    "name": s.name,
                    "scene": True,
                    **common,
                }
            )
    elif scene == "random":
        for k in range(count):
            target = np.array(random_target())
            discs = []
            for _ in range(int(rng.integers(1, 4))):
                # Near the straight path from the home tip to the target, off the target.
                along = rng.uniform(0.2, 0.8)
                centre = (1 - along) * PAPER_JOINTS[-1] + along * target + rng.normal(0, 0.4, 2)
                disc = Capsule.disc(centre, PAPER_OBSTACLE_RADIUS)
                # Off the target, above the floor, and clear of the arm's start pose (a scene
                # that starts in collision says nothing about the solver).
                start_gap = clearance(PAPER_JOINTS, [disc], PAPER_LINK_RADIUS)
                if np.hypot(*(centre - target)) > 0.4 and centre[1] > 0.3 and start_gap > 0.05:
                    discs.append(disc)
            specs.append(
                {
                    "target": tuple(target),
                    "joints": PAPER_JOINTS,
                    "obstacles": tuple(discs),
                    "link_radius": PAPER_LINK_RADIUS,
                    "name": f"random-scene-{k:03d}",
                    "scene": True,
                    **common,
                }
            )
    return specs


def _clips(results: list[Any], scene_names: set[str], out: Path) -> None:
    try:
        from sim import render  # noqa: PLC0415  (optional; imports MuJoCo's renderer)
    except ImportError as exc:
        print(f"trials: no clips: the renderer is not available ({exc})", file=sys.stderr)
        return
    status = render.backend_status()
    if status:
        print(f"trials: no clips: {status}", file=sys.stderr)
        return
    chosen = [r for r in results if r.name in scene_names] or results[:1]
    for result in chosen:
        path = render.render_trial(result, out / "clips" / f"{result.name or 'trial'}.mp4")
        print(f"trials: clip {path}")


def run(args: argparse.Namespace) -> int:
    """Run the trials and write the report; returns the exit code."""
    from sim.trial import run_trials, write_report  # noqa: PLC0415  (imports MuJoCo)

    specs = _specs(args)
    scene_names = {s["name"] for s in specs if s.pop("scene", False)}
    results = run_trials(specs, processes=args.processes, progress=not args.no_progress)
    out = Path(args.out)
    report = write_report(results, out)
    print(f"trials: {len(results)} trials; report {report}")
    if args.clip:
        _clips(results, scene_names, out)
    return 0
