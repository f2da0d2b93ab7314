"""Off-screen rendering benchmark: frames per second (fast vs quality) and one clip's write time.

Renders the paper's arm in its Fig. 10 b) obstacle scene at the Bezier solution, with every
overlay drawn, from the ``side`` camera. Fast settings: shadows, reflections and multisampling
off, coarse built-in meshes; the scene's floor is a wide box (the "infinite plane floor" line
shows what MuJoCo's infinite plane, 40 000 quads, would cost instead); quality settings: all
on. The settings are timed in interleaved rounds (so load from other processes hits them alike);
each line gives the best and the median round, and ratios are of medians from this run. Then
runs one trial (interpolate motion) and times ``render_trial`` writing its mp4 and gif.

    .venv/bin/python scripts/bench_render.py [--frames 40] [--rounds 5] [--size 640x480]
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
from sim.pipeline.scene import build_scene
from sim.pipeline.setpoints import joint_angles
from sim.pipeline.trial import run_trial
from sim.render import backend, clips, frames, overlay


class Setting:
    """One renderer of the benchmark scene; :meth:`time` adds one round's frame rate [1/s]."""

    def __init__(
        self,
        label: str,
        width: int,
        height: int,
        *,
        overlays: bool = True,
        plane_floor: bool = False,
        **options: bool,
    ) -> None:
        scene = PAPER_OBSTACLE_SCENES[1]
        self.label, self.overlays = label, overlays
        self.ik = SOLVERS["bezier"](
            scene.joints, scene.target, obstacles=scene.obstacles, link_radius=scene.link_radius
        )
        self.target = scene.target
        model = build_scene(
            scene.joints, scene.obstacles, link_radius=scene.link_radius, target=scene.target
        )
        if plane_floor:  # the comparison: MuJoCo's infinite plane at the same height
            import mujoco  # noqa: PLC0415 (after sim has chosen MUJOCO_GL)

            floor = model.geom("floor")
            floor.pos[2] += floor.size[2]
            floor.type = mujoco.mjtGeom.mjGEOM_PLANE
            floor.size[:] = (0.0, 0.0, 0.05)
        self.angles = joint_angles(self.ik.joints)
        self.attempts = overlay.attempt_poses(self.ik)
        self.style = overlay.OverlayStyle()
        self.trail = np.column_stack(
            [np.linspace(0, 2, 60), np.full(60, -0.15), np.linspace(5, 4, 60)]
        )
        self.renderer = frames.FrameRenderer(model, width=width, height=height, **options)
        self.renderer.update(self.angles)
        self.offset = self.renderer.toward_camera(self.style.depth)
        self.frame = self.one()  # warm-up (shader compilation, first upload)
        self.rates: list[float] = []

    def one(self) -> np.ndarray:
        r = self.renderer
        r.update(self.angles)
        if self.overlays:
            overlay.draw_attempts(r.scene, self.attempts, self.offset, self.style)
            overlay.draw_curve(r.scene, self.ik, self.offset, self.style)
            overlay.draw_target(r.scene, self.target, self.offset, self.style)
            overlay.draw_trail(r.scene, self.trail, self.style)
        return r.render()

    def time(self, frames: int) -> None:
        start = time.perf_counter()
        for _ in range(frames):
            self.one()
        self.rates.append(frames / (time.perf_counter() - start))

    @property
    def median(self) -> float:
        return float(np.median(self.rates))


def load() -> str:
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "unknown"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=40, help="frames per round and setting")
    parser.add_argument("--rounds", type=int, default=5, help="interleaved rounds")
    parser.add_argument("--size", default="640x480", help="WxH")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))
    status = backend.backend_status()
    if status is not None:
        raise SystemExit(status)
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs; "
        f"MUJOCO_GL={os.environ.get('MUJOCO_GL')}; {width}x{height}; "
        f"{args.rounds} rounds of {args.frames} frames; load average {load()}"
    )
    settings = [
        Setting("fast, no overlays", width, height, overlays=False),
        Setting("fast", width, height),
        Setting("fast, infinite plane floor", width, height, plane_floor=True),
        Setting("quality (shadows, reflections, 4xMSAA)", width, height, quality=True),
    ]
    bare, fast, grid, quality = settings
    for _ in range(args.rounds):
        for setting in settings:
            # Quality is ~20x slower: fewer frames keep its rounds about as long.
            setting.time(max(2, args.frames // 10) if setting is quality else args.frames)
    ngeom = fast.renderer.scene.ngeom
    for setting in settings:
        print(
            f"{setting.label:40s} best {max(setting.rates):6.1f}  median {setting.median:6.1f} fps"
        )
    same = np.abs(fast.frame.astype(int) - grid.frame.astype(int)).max()
    print(
        f"fast: {ngeom} scene geoms; box floor / infinite plane floor: "
        f"{fast.median / grid.median:.2f}x (largest pixel difference {same}); "
        f"fast / quality: {fast.median / quality.median:.1f}x; "
        f"overlays cost {bare.median / fast.median:.2f}x"
    )
    for setting in settings:
        setting.renderer.close()

    scene = PAPER_OBSTACLE_SCENES[1]
    trial = run_trial(scene.target, obstacles=scene.obstacles, link_radius=scene.link_radius)
    with tempfile.TemporaryDirectory() as tmp:
        for suffix in (".mp4", ".gif"):
            path = Path(tmp) / f"clip{suffix}"
            start = time.perf_counter()
            clips.render_trial(trial, path, width=width, height=height)
            seconds = time.perf_counter() - start
            count = len(frames.frame_times(trial.times, 30))
            print(
                f"clip {suffix}: {count} frames ({trial.times[-1]:.2f} s of motion) written in "
                f"{seconds:.2f} s ({count / seconds:.0f} frames/s incl. encoding), "
                f"{path.stat().st_size / 1e3:.0f} kB"
            )
    print(f"load average after: {load()}")


if __name__ == "__main__":
    main()
