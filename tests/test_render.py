"""Off-screen rendering: frame shapes, motion, overlay pixels, clip files, backend message."""

from __future__ import annotations

import os
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

import sim  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
from bezier_ik.result import IKResult, Status
from sim.render import backend, clips, overlay
from sim.render import frames as rf

# Probe first (in a subprocess): importing mujoco itself fails under a MUJOCO_GL that cannot load.
if backend.backend_status() is not None:
    pytest.skip(backend.backend_status(), allow_module_level=True)

mujoco = pytest.importorskip("mujoco")

# A three-link planar arm in the world x-z plane (hinges about y), named like build_scene's.
ARM_XML = """
<mujoco>
  <compiler angle="radian"/>
  <visual><global offwidth="800" offheight="600"/></visual>
  <worldbody>
    <light pos="0 -3 4" dir="0 0.6 -0.8"/>
    <geom name="floor" type="plane" size="4 4 0.1" rgba="0.8 0.8 0.8 1"/>
    <geom name="obstacle0" type="capsule" fromto="1.2 -0.1 1.2 1.2 0.1 1.2" size="0.1"
          rgba="0.8 0.1 0.1 1"/>
    <camera name="side" pos="0.5 -6 1.5" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <body name="link1">
      <joint name="joint1" type="hinge" axis="0 1 0"/>
      <geom name="link1" type="capsule" fromto="0 0 0 0 0 1" size="0.05" rgba="0.2 0.2 0.2 1"/>
      <body name="link2" pos="0 0 1">
        <joint name="joint2" type="hinge" axis="0 1 0"/>
        <geom name="link2" type="capsule" fromto="0 0 0 0 0 1" size="0.05"
              rgba="0.2 0.2 0.2 1"/>
        <body name="link3" pos="0 0 1">
          <joint name="joint3" type="hinge" axis="0 1 0"/>
          <geom name="link3" type="capsule" fromto="0 0 0 0 0 1" size="0.05"
                rgba="0.2 0.2 0.2 1"/>
          <site name="tip" pos="0 0 1"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""

START = np.array([(0.0, 0.0), (0.0, 1.0), (0.0, 2.0), (0.0, 3.0)])
TARGET = np.array([1.5, 2.0])


def _model():
    return mujoco.MjModel.from_xml_string(ARM_XML)


def _ik(control=((0.0, 0.0), (0.0, 2.5), (1.5, 2.0)), attempts=()):
    return IKResult(
        joints=START,
        status=Status.REACHED,
        error=0.0,
        iterations=1,
        control_points=np.array(control),
        curve="quadratic",
        solver="test",
        info={"weights": (1.0, 1.0, 1.0), "attempts": attempts},
    )


def _trial(samples=10, hz=30.0, contacts=(), attempts=()):
    times = np.arange(samples) / hz
    # A negative rotation about +y turns the arm toward -x (counter-clockwise in the plane).
    qpos = np.outer(np.linspace(0.0, 1.0, samples), [-0.5, -0.3, -0.2])
    ik = _ik(attempts=attempts)
    return SimpleNamespace(
        target=TARGET,
        obstacles=(),
        start=START,
        link_radius=0.05,
        times=times,
        qpos=qpos,
        ik=ik,
        ik_frames=(ik,),
        contacts=contacts,
    )


def _frames(trial, **options):
    return list(rf.trial_frames(trial, _model(), **options))


def test_frames_have_the_requested_shape_and_dtype():
    frames = _frames(_trial(samples=3), width=320, height=240)
    assert len(frames) == 3
    assert all(f.shape == (240, 320, 3) and f.dtype == np.uint8 for f in frames)


def test_frames_change_when_the_arm_moves():
    first, *_, last = _frames(_trial(samples=4), width=160, height=120, overlays=False)
    assert np.abs(first.astype(int) - last.astype(int)).sum() > 1000


def test_a_still_arm_renders_identical_frames():
    trial = _trial(samples=3)
    trial.qpos = np.zeros_like(trial.qpos)
    a, b, c = _frames(trial, width=160, height=120, overlays=False)
    assert np.array_equal(a, c) and np.array_equal(a, b)


def test_overlay_pixels_appear_where_the_curve_projects():
    trial = _trial(samples=1)
    width, height = 320, 240
    plain = _frames(trial, width=width, height=height, overlays=False)[0].astype(int)
    drawn = _frames(trial, width=width, height=height, overlays=True)[0].astype(int)
    # Midpoint of the curve, where no link is (the arm stands straight up at x = 0).
    curve = overlay.ik_curve(trial.ik)
    mid = curve[len(curve) * 2 // 3]
    model = _model()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    depth = overlay.OverlayStyle().depth
    col, row = rf.project(
        model, data, overlay.plane_to_world(mid[None], (0, -depth, 0)), width=width, height=height
    )[0]
    c, r = round(col), round(row)
    region = (slice(r - 2, r + 3), slice(c - 2, c + 3))
    assert np.abs(drawn[region] - plain[region]).sum(axis=-1).mean() > 60
    # Far from every overlay (top-left corner) the two renders agree.
    assert np.array_equal(drawn[:10, :10], plain[:10, :10])


def test_quality_settings_render_the_same_shape():
    frame = _frames(_trial(samples=1), width=160, height=120, quality=True)[0]
    assert frame.shape == (120, 160, 3)


def test_obstacle_in_contact_changes_colour():
    model = _model()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    col, row = rf.project(model, data, [(1.2, -0.1, 1.2)], width=320, height=240)[0]
    region = (slice(round(row) - 1, round(row) + 2), slice(round(col) - 1, round(col) + 2))
    contact = SimpleNamespace(time=0.0, kind="obstacle", geoms=("link3", "obstacle0"), depth=0.01)
    free = _frames(_trial(samples=1), width=320, height=240)[0].astype(int)
    touched = _frames(_trial(samples=1, contacts=(contact,)), width=320, height=240)[0]
    assert np.abs(touched[region].astype(int) - free[region]).sum() > 100


def test_rejected_attempts_are_drawn():
    attempt = {
        "joints": np.array([(0, 0), (-0.8, 0.6), (-1.6, 1.2), (-2.0, 2.0)]),
        "control_points": None,
        "clearance": -0.1,
    }
    plain = _frames(_trial(samples=1), width=320, height=240)[0].astype(int)
    drawn = _frames(_trial(samples=1, attempts=(attempt,)), width=320, height=240)[0]
    assert np.abs(drawn.astype(int) - plain).sum() > 1000


def test_frame_times_cover_the_recording_at_the_requested_rate():
    assert len(rf.frame_times(np.arange(10) / 30, 30)) == 10
    assert len(rf.frame_times(np.arange(31) / 30, 10)) == 11
    np.testing.assert_allclose(rf.frame_times([1.0, 1.4, 2.0], 4), [1.0, 1.25, 1.5, 1.75, 2.0])
    with pytest.raises(ValueError, match="fps"):
        rf.frame_times([0.0], 0)


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_written_clip_reads_back_with_the_expected_frame_count(tmp_path, suffix):
    import imageio.v3 as iio

    trial = _trial(samples=7)
    path = clips.write_clip(
        rf.trial_frames(trial, _model(), width=160, height=120), tmp_path / f"c{suffix}", 30
    )
    frames = iio.imread(path, index=None)
    assert frames.shape[0] == 7
    assert frames.shape[1:3] == (120, 160)


def test_write_clip_rejects_unknown_extension(tmp_path):
    with pytest.raises(ValueError, match=r"\.mp4 or \.gif"):
        clips.write_clip([np.zeros((16, 16, 3), np.uint8)], tmp_path / "clip.avi")


def test_bad_size_is_rejected():
    with pytest.raises(ValueError, match="width"):
        _frames(_trial(samples=1), width=0, height=120)


def test_backend_message_when_mujoco_gl_is_bogus():
    code = "import sim.render.backend as r; print(r.backend_status())"
    env = dict(os.environ, MUJOCO_GL="bogus")
    done = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        check=False,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    message = done.stdout.strip()
    assert "MUJOCO_GL=bogus" in message
    assert message.endswith(".") and message.count("\n") == 0


def test_render_unavailable_raises_a_clear_error(monkeypatch):
    monkeypatch.setitem(backend._STATUS, os.environ.get("MUJOCO_GL", ""), "No GL here.")
    with pytest.raises(backend.RenderUnavailableError, match="No GL here"):
        backend.check_backend()


def test_render_trial_writes_one_frame_per_recorded_sample(tmp_path):
    import imageio.v3 as iio

    from bezier_ik.scenes import PAPER_OBSTACLE_SCENES
    from sim.pipeline.trial import run_trial

    scene = PAPER_OBSTACLE_SCENES[0]
    trial = run_trial(
        scene.target,
        obstacles=scene.obstacles,
        link_radius=scene.link_radius,
        solver="bezier",
    )
    path = clips.render_trial(trial, tmp_path / "trial.mp4", fps=15, width=160, height=120)
    frames = iio.imread(path, index=None)
    assert path == tmp_path / "trial.mp4"
    assert frames.shape == (len(rf.frame_times(trial.times, 15, rf.HOLD_AFTER)), 120, 160, 3)


# The arm over an infinite, checker-textured floor (size 0 0: MuJoCo's 200 x 200 quad grid).
FLOOR_XML = ARM_XML.replace(
    '<geom name="floor" type="plane" size="4 4 0.1" rgba="0.8 0.8 0.8 1"/>',
    '<geom name="floor" type="plane" size="0 0 0.05" material="checker"/>',
).replace(
    "<worldbody>",
    """<asset>
    <texture name="checker" type="2d" builtin="checker" width="64" height="64"
             rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" mark="edge" markrgb="0.8 0.8 0.8"/>
    <material name="checker" texture="checker" texuniform="true" texrepeat="5 5"/>
  </asset>
  <worldbody>""",
)
