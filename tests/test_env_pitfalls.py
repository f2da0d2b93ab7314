"""Pitfalls of using the env from gymnasium: spawned async vector envs, RecordVideo headless."""

from __future__ import annotations

import sim  # isort: skip (first: it sets MUJOCO_GL before mujoco is imported)

import gymnasium
import imageio.v3 as iio
import numpy as np
import pytest
from gymnasium.wrappers import RecordVideo

from sim.gym.env import PlanarArmReachEnv
from sim.gym.vector import make_vec
from sim.render import backend

needs_gl = pytest.mark.skipif(backend.backend_status() is not None, reason="no off-screen GL")


@needs_gl
def test_async_vector_envs_spawn_their_workers_and_step_after_the_parent_rendered():
    # A forked worker would inherit the parent's GL context; spawned ones start clean.
    parent = PlanarArmReachEnv(render_mode="rgb_array", width=32, height=32)
    parent.reset(seed=0)
    assert parent.render().shape == (32, 32, 3)
    envs = make_vec(2, render_mode="rgb_array", width=32, height=32)
    try:
        assert {type(p).__name__ for p in envs.processes} == {"SpawnProcess"}
        obs, info = envs.reset(seed=0)
        assert obs.shape == (2, *envs.single_observation_space.shape)
        assert not np.array_equal(info["target"][0], info["target"][1])
        envs.action_space.seed(0)
        for _ in range(3):
            obs, reward, *_ = envs.step(envs.action_space.sample())
        assert np.all(np.isfinite(obs)) and reward.shape == (2,)
        frames = envs.render()
        assert len(frames) == 2 and frames[0].shape == (32, 32, 3)
    finally:
        envs.close()
        parent.close()


def test_the_vector_helper_refuses_bad_counts_and_modes():
    with pytest.raises(ValueError, match="num_envs"):
        make_vec(0)
    with pytest.raises(ValueError, match="vectorization_mode"):
        make_vec(2, "threads")


def test_sync_vector_envs_need_no_context_and_keep_env_arguments():
    envs = make_vec(2, "sync", obstacle_slots=1)
    try:
        obs, _ = envs.reset(seed=1)
        assert obs.shape == (2, 2 * 5 + 6 + 6)
    finally:
        envs.close()


@needs_gl
def test_record_video_saves_a_headless_episode_with_every_frame(tmp_path):
    steps = 8
    env = gymnasium.make(
        sim.ENV_ID, render_mode="rgb_array", width=64, height=64, max_episode_steps=steps
    )
    folder = tmp_path / "videos"
    env = RecordVideo(env, str(folder), episode_trigger=lambda _: True, disable_logger=True)
    env.reset(seed=0, options={"obstacles": []})
    # A small turn of the base: the arm moves and touches nothing, so no step ends it early.
    action = np.array([0.3, 0.0, 0.0, 0.0, 0.0], dtype=np.float32)
    for _ in range(steps):
        *_, terminated, truncated, _ = env.step(action)
        assert not terminated
    assert truncated
    env.close()
    (video,) = folder.glob("*.mp4")
    frames = iio.imread(video)
    # One frame at reset, one per step; the arm moves, so the frames differ.
    assert frames.shape[0] == steps + 1 and frames.shape[1:] == (64, 64, 3)
    assert np.ptp(frames.astype(float), axis=0).max() > 0
