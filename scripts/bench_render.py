"""Off-screen rendering benchmark: frames per second (fast vs quality) and one clip's write time.

Renders the paper's arm in its Fig. 10 b) obstacle scene at the Bezier solution, with every
overlay drawn, from the ``side`` camera. Fast settings: shadows, reflections and multisampling
off, coarse built-in meshes; quality settings: all on. Then runs one trial (interpolate motion)
and times ``render_trial`` writing its mp4.

    .venv/bin/python scripts/bench_render.py [--frames 200] [--size 640x480]
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

import sim  # noqa: F401  (chooses MUJOCO_GL before mujoco is imported)
from bezier_ik import SOLVERS
from bezier_ik.scenes import PAPER_OBSTACLE_SCENES
from sim import overlay, render
from sim.model import build_scene
from sim.setpoints import joint_angles
from sim.trial import run_trial


def fps(
    quality: bool, frames: int, width: int, height: int, overlays: bool = True
) -> tuple[float, int]:
    scene = PAPER_OBSTACLE_SCENES[1]
    ik = SOLVERS["bezier"](
        scene.joints, scene.target, obstacles=scene.obstacles, link_radius=scene.link_radius
    )
    model = build_scene(
        scene.joints, scene.obstacles, link_radius=scene.link_radius, target=scene.target
    )
    angles = joint_angles(ik.joints)
    attempts = overlay.attempt_poses(ik)
    style = overlay.OverlayStyle()
    trail = np.column_stack([np.linspace(0, 2, 60), np.full(60, -0.15), np.linspace(5, 4, 60)])
    with render.FrameRenderer(model, width=width, height=height, quality=quality) as r:
        r.update(angles)
        offset = r.toward_camera(style.depth)

        def one() -> np.ndarray:
            r.update(angles)
            if not overlays:
                return r.render()
            overlay.draw_attempts(r.scene, attempts, offset, style)
            overlay.draw_curve(r.scene, ik, offset, style)
            overlay.draw_target(r.scene, scene.target, offset, style)
            overlay.draw_trail(r.scene, trail, style)
            return r.render()

        one()  # warm-up (shader compilation, first upload)
        start = time.perf_counter()
        for _ in range(frames):
            one()
        elapsed = time.perf_counter() - start
        return frames / elapsed, r.scene.ngeom


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=200, help="frames timed per setting")
    parser.add_argument("--size", default="640x480", help="WxH")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))
    status = render.backend_status()
    if status is not None:
        raise SystemExit(status)
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs; "
        f"MUJOCO_GL={os.environ.get('MUJOCO_GL')}; {width}x{height}; {args.frames} frames each"
    )
    bare, _ = fps(False, args.frames, width, height, overlays=False)
    fast, ngeom = fps(False, args.frames, width, height)
    quality, _ = fps(True, max(20, args.frames // 5), width, height)
    print(f"fast, no overlays:                      {bare:7.1f} fps")
    print(f"fast    (no shadows/reflections/MSAA): {fast:7.1f} fps  ({ngeom} scene geoms)")
    print(f"quality (shadows, reflections, 4xMSAA): {quality:7.1f} fps")
    print(f"fast / quality: {fast / quality:.1f}x; overlays cost {bare / fast:.2f}x")

    scene = PAPER_OBSTACLE_SCENES[1]
    trial = run_trial(scene.target, obstacles=scene.obstacles, link_radius=scene.link_radius)
    with tempfile.TemporaryDirectory() as tmp:
        for suffix in (".mp4", ".gif"):
            path = Path(tmp) / f"clip{suffix}"
            start = time.perf_counter()
            render.render_trial(trial, path, width=width, height=height)
            seconds = time.perf_counter() - start
            count = len(render.frame_times(trial.times, 30))
            print(
                f"clip {suffix}: {count} frames ({trial.times[-1]:.2f} s of motion) written in "
                f"{seconds:.2f} s ({count / seconds:.0f} frames/s incl. encoding), "
                f"{path.stat().st_size / 1e3:.0f} kB"
            )


if __name__ == "__main__":
    main()
