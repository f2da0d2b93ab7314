"""Clips people can read: the final pose held, a caption, the target in frame, the gif's colours
and frame rate, and no half-written file when rendering is interrupted."""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import sim  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
from sim.render import backend, caption, clips
from sim.render import frames as rf

if backend.backend_status() is not None:
    pytest.skip(backend.backend_status(), allow_module_level=True)

import mujoco  # noqa: E402

from sim.pipeline.scene import build_scene  # noqa: E402
from sim.pipeline.trial import run_trial  # noqa: E402

W, H = 240, 180


@pytest.fixture(scope="module")
def reached():
    return run_trial((2.0, 4.0))


@pytest.fixture(scope="module")
def unreachable():
    return run_trial((7.0, 1.0))


def _model(trial):
    return build_scene(
        trial.start, trial.obstacles, link_radius=trial.link_radius, target=trial.target
    )


def _pixels(model, points, width=W, height=H):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return rf.project(model, data, points, width=width, height=height)


def _target_world(trial):
    return np.array([[trial.target[0], 0.0, trial.target[1]]])


def test_a_clip_holds_the_final_pose_for_at_least_a_second(reached):
    fps = 10
    hold = inspect.signature(clips.render_trial).parameters["hold"].default
    assert hold >= 1.0
    frames = list(rf.trial_frames(reached, _model(reached), fps=fps, width=W, height=H, hold=hold))
    assert len(frames) == len(rf.frame_times(reached.times, fps)) + int(hold * fps)
    held = frames[-int(hold * fps) - 1 :]
    assert all(np.array_equal(f, frames[-1]) for f in held)


def test_a_rendered_clip_has_the_hold_frames(reached, tmp_path):
    import imageio.v3 as iio

    path = clips.render_trial(reached, tmp_path / "c.mp4", fps=10, width=W, height=H)
    count = iio.imread(path, index=None).shape[0]
    assert count == len(rf.frame_times(reached.times, 10, rf.HOLD_AFTER))
    assert count >= len(rf.frame_times(reached.times, 10)) + 10


def test_a_rendered_clip_holds_the_final_pose_as_long_as_asked(reached, tmp_path):
    import imageio.v3 as iio

    path = clips.render_trial(reached, tmp_path / "c.mp4", fps=10, width=W, height=H, hold=0.3)
    count = iio.imread(path, index=None).shape[0]
    assert count == len(rf.frame_times(reached.times, 10, 0.3))
    assert count == len(rf.frame_times(reached.times, 10)) + 3


def test_the_caption_says_solver_target_status_outcome_error_and_time(reached):
    first, second = caption.trial_lines(reached)
    assert first == "bezier  target (2, 4)"
    assert second == "IK reached  trial success"
    line = caption.time_line(0.5, end=2.0, reach_error=reached.reach_error)
    assert line == f"reach error {reached.reach_error:.1e}  t 0.50 s"


def test_the_clock_stops_at_the_end_and_says_settled():
    assert caption.time_line(3.7, end=2.0, reach_error=1e-7, settle_time=1.5).endswith(
        "t 2.00 s  settled"
    )
    assert "settled" not in caption.time_line(1.0, end=2.0, reach_error=1e-7, settle_time=1.5)


def test_the_caption_is_drawn_in_the_top_right_corner_only(reached):
    model = _model(reached)
    bare = next(rf.trial_frames(reached, model, width=W, height=H))
    titled = next(rf.trial_frames(reached, model, width=W, height=H, caption=True))
    changed = np.argwhere(np.any(bare != titled, axis=2))
    rows, cols = changed[:, 0], changed[:, 1]
    assert rows.min() == 0 and cols.max() == W - 1  # the box starts at the top right corner
    assert rows.max() < H // 3 and cols.min() > W // 5
    box = titled[: rows.max(), cols.min() :]
    assert (box.min(axis=2) > 200).sum() > 100  # white text on the dark box


def test_an_unreachable_target_stays_in_frame(unreachable):
    model = _model(unreachable)
    col, row = _pixels(model, _target_world(unreachable))[0]
    assert not 0 <= col < W  # the scene's camera alone would cut it off: the test means it
    frames = list(rf.trial_frames(unreachable, model, width=W, height=H))
    col, row = _pixels(model, _target_world(unreachable))[0]
    assert 0.03 * W < col < 0.97 * W and 0.03 * H < row < 0.97 * H
    arm = rf.keep_in_frame(unreachable, unreachable.qpos, rf.overlay.OverlayStyle())
    px = _pixels(model, arm)
    assert np.all((px >= 0) & (px <= [W, H]))
    r, g, b = frames[-1][int(row), int(col)].astype(int)
    assert r > 150 and r > g > b  # the orange marker is drawn where the target projects


def test_the_camera_backs_off_and_centres_to_fit_far_points(reached):
    model = _model(reached)
    before = model.cam_pos[model.camera("side").id].copy()
    far = np.array([[-10.0, 0.0, 0.0], [20.0, 0.0, 9.0]])  # wider than the view at any shift
    assert rf.fit_camera(model, far, width=W, height=H)
    after = model.cam_pos[model.camera("side").id]
    assert after[1] < before[1]  # the side camera looks along +y: it moved back
    assert after[0] == pytest.approx(5.0) and after[2] == pytest.approx(4.5)
    px = _pixels(model, far)
    assert np.all((px > 0) & (px < [W, H]))


def test_the_camera_is_left_alone_when_everything_is_in_view(reached):
    model = _model(reached)
    before = model.cam_pos.copy()
    points = rf.keep_in_frame(reached, reached.qpos, rf.overlay.OverlayStyle())
    assert not rf.fit_camera(model, points, width=W, height=H)
    assert np.array_equal(model.cam_pos, before)


def _around_target(image, model, trial, width, height, half=5):
    col, row = _pixels(model, _target_world(trial), width, height)[0].round().astype(int)
    return image[row - half : row + half + 1, col - half : col + half + 1].astype(int)


def test_a_gif_keeps_the_target_orange(reached, tmp_path):
    from PIL import Image

    width, height = 320, 240
    path = clips.render_trial(reached, tmp_path / "c.gif", width=width, height=height)
    with Image.open(path) as gif:
        first = np.asarray(gif.convert("RGB"))
    model = _model(reached)
    raw = next(rf.trial_frames(reached, model, width=width, height=height, caption=True))
    rendered = _around_target(raw, model, reached, width, height)
    written = _around_target(first, model, reached, width, height)
    orange = (rendered[..., 0] > 180) & (rendered[..., 0] - rendered[..., 2] > 120)
    assert orange.sum() >= 6  # the marker covers a few pixels here
    assert np.all(written[orange][:, 0] - written[orange][:, 2] > 120)  # still orange
    error = np.abs(written[orange] - rendered[orange]).max(axis=1)
    assert np.median(error) <= 15 and error.max() <= 60  # 60: a highlight at the rim


@pytest.mark.parametrize("fps", [30.0, 24.0, 12.5])
def test_a_gif_plays_at_the_requested_frame_rate(fps, tmp_path):
    from PIL import Image, ImageSequence

    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 255, (32, 32, 3), dtype=np.uint8) for _ in range(45)]
    path = clips.write_clip(frames, tmp_path / "c.gif", fps)
    with Image.open(path) as gif:
        delays = [f.info["duration"] for f in ImageSequence.Iterator(gif)]
    assert len(delays) == 45 and all(d % 10 == 0 and d >= 20 for d in delays)
    assert abs(sum(delays) - 45 * 1000 / fps) <= 10
    assert max(delays) - min(delays) <= 10


def test_a_gif_above_50_fps_is_refused(tmp_path):
    with pytest.raises(ValueError, match="at most 50"):
        clips.write_clip([np.zeros((16, 16, 3), np.uint8)], tmp_path / "c.gif", 60)


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_an_interrupted_clip_leaves_the_old_file_and_no_partial_one(suffix, tmp_path):
    path = tmp_path / f"clip{suffix}"
    path.write_bytes(b"the previous clip")

    def frames():
        for k in range(4):
            yield np.full((32, 32, 3), 40 * k, np.uint8)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        clips.write_clip(frames(), path, 10)
    assert path.read_bytes() == b"the previous clip"
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]
