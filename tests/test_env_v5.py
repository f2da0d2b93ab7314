"""The env's v5 conventions: xml_file, max_geom, kwargs, camera, render modes, observations."""

from __future__ import annotations

import sim  # isort: skip (first: it sets MUJOCO_GL before mujoco is imported)

import warnings

import gymnasium
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from bezier_ik import Capsule
from sim.gym.env import OBSTACLE_FEATURES, PlanarArmReachEnv, observation_slices
from sim.gym.model import FAST_RENDER_FLAGS
from sim.pipeline.scene import ARM5_SCENE
from sim.render import backend

needs_gl = pytest.mark.skipif(backend.backend_status() is not None, reason="no off-screen GL")

# A two-link arm in this project's form (sim.gym.model): links 1.5 and 1 long, one slot.
TWO_LINK_XML = """
<mujoco model="arm2">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <worldbody>
    <light pos="0 -1 6" dir="0 0.5 -1" directional="true"/>
    <camera name="side" pos="0.5 -6 1.2" xyaxes="1 0 0 0 0 1"/>
    <geom name="floor" type="box" size="10 10 0.05" pos="0 0 -0.15"/>
    <body name="obstacle0" pos="0 1000 -1000">
      <geom name="obstacle0" type="capsule" size="0.1 0.25" contype="0" conaffinity="0"/>
    </body>
    <body name="target" pos="1 0 1" mocap="true">
      <site name="target" size="0.05"/>
    </body>
    <body name="link1">
      <joint name="joint1" type="hinge" axis="0 -1 0" range="-1.7 1.7" damping="50"/>
      <geom name="link1" type="capsule" fromto="0 0 0 0 0 1.5" size="0.05" mass="1.5"/>
      <body name="link2" pos="0 0 1.5">
        <joint name="joint2" type="hinge" axis="0 -1 0" range="-2.9 2.9" damping="10"/>
        <geom name="link2" type="capsule" fromto="0 0 0 0 0 1" size="0.04" mass="1"/>
        <site name="tip" pos="0 0 1"/>
      </body>
    </body>
  </worldbody>
  <contact><exclude body1="link1" body2="link2"/></contact>
  <actuator>
    <position name="joint1" joint="joint1" kp="2000" ctrlrange="-1.7 1.7"/>
    <position name="joint2" joint="joint2" kp="500" ctrlrange="-2.9 2.9"/>
  </actuator>
</mujoco>
"""


@pytest.fixture
def two_link(tmp_path):
    path = tmp_path / "arm2.xml"
    path.write_text(TWO_LINK_XML)
    return path


# ---- xml_file ------------------------------------------------------------------------------


def test_xml_file_drives_a_chain_read_from_the_file(two_link):
    environment = gymnasium.make(sim.ENV_ID, xml_file=str(two_link))
    obs, info = environment.reset(seed=0)
    base = environment.unwrapped
    np.testing.assert_allclose(base.home, [(0, 0), (0, 1.5), (0, 2.5)], atol=1e-12)
    assert base.reach == pytest.approx(2.5)
    assert base.obstacle_slots == 1 and info["link_radius"] == pytest.approx(0.05)
    assert info["floor_height"] == pytest.approx(-0.1)
    assert environment.action_space.shape == (2,)
    assert obs.shape == (2 * 2 + 6 + OBSTACLE_FEATURES,)
    for _ in range(5):
        obs, _, _, _, info = environment.step(np.array([0.3, -0.4], dtype=np.float32))
    assert info["warnings"] == 0
    np.testing.assert_allclose(obs[2 + 2 : 2 + 4], info["chain"][-1])
    environment.close()


def test_xml_file_accepts_the_shipped_scene_and_its_two_slots():
    environment = PlanarArmReachEnv(xml_file=ARM5_SCENE)
    _, info = environment.reset(seed=1)
    assert environment.obstacle_slots == 2
    assert len(info["obstacles"]) <= 2
    np.testing.assert_allclose(environment.home, PlanarArmReachEnv().home, atol=1e-9)
    environment.close()


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (('axis="0 -1 0" range="-2.9', 'axis="0 1 0" range="-2.9'), "hinge axes"),
        (('fromto="0 0 0 0 0 1" size="0.04"', 'fromto="0 0 0 1 0 0" size="0.04"'), None),
        (('<site name="tip" pos="0 0 1"/>', ""), "tip"),
        (('mocap="true"', ""), "mocap body named 'target'"),
        (('<body name="link2" pos="0 0 1.5">', '<body name="link2" pos="0.5 0 1.5">'), "up"),
        (('<body name="link2" pos="0 0 1.5">', '<body name="link2" pos="0 0.3 1.5">'), "plane"),
    ],
)
def test_xml_file_out_of_the_projects_form_is_refused_naming_the_part(tmp_path, edit, message):
    old, new = edit
    assert old in TWO_LINK_XML
    path = tmp_path / "bad.xml"
    path.write_text(TWO_LINK_XML.replace(old, new))
    if message is None:  # the geom moved, but the chain (bodies, tip) is still in form
        PlanarArmReachEnv(xml_file=path).close()
        return
    with pytest.raises(ValueError, match=message):
        PlanarArmReachEnv(xml_file=path)


def test_xml_file_that_is_missing_or_broken_or_given_with_joints_is_refused(tmp_path, two_link):
    with pytest.raises(FileNotFoundError, match="no such file"):
        PlanarArmReachEnv(xml_file=tmp_path / "none.xml")
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(ValueError, match="cannot compile"):
        PlanarArmReachEnv(xml_file=broken)
    with pytest.raises(ValueError, match="joints: expected None with xml_file"):
        PlanarArmReachEnv([(0, 0), (0, 1)], xml_file=two_link)
    with pytest.raises(ValueError, match="at most the model's 1 slots"):
        PlanarArmReachEnv(xml_file=two_link, obstacle_slots=2)


# ---- kwargs passed on to MujocoEnv ---------------------------------------------------------


def test_unknown_keywords_are_refused_listing_what_is_passed_on():
    with pytest.raises(TypeError, match=r"\['colour'\].*max_geom"):
        PlanarArmReachEnv(colour="red")


@needs_gl
def test_max_geom_width_height_and_visual_options_reach_the_renderer():
    flag = mujoco.mjtVisFlag.mjVIS_CONTACTPOINT
    environment = PlanarArmReachEnv(
        render_mode="rgb_array", width=40, height=30, max_geom=321, visual_options={flag: True}
    )
    environment.reset(seed=0)
    assert environment.render().shape == (30, 40, 3)
    viewer = environment.mujoco_renderer.viewer
    assert viewer.scn.maxgeom == 321
    assert viewer.vopt.flags[flag]
    environment.close()


@needs_gl
def test_fast_render_turns_off_shadows_multisampling_skybox_and_reflections():
    for fast in (True, False):
        environment = PlanarArmReachEnv(
            render_mode="rgb_array", width=32, height=32, fast_render=fast
        )
        environment.reset(seed=0)
        environment.render()
        flags = environment.mujoco_renderer.viewer.scn.flags
        assert all(not flags[f] for f in FAST_RENDER_FLAGS) is fast
        assert (environment.model.vis.quality.offsamples == 0) is fast
        assert (not environment.model.light_castshadow.any()) is fast
        environment.close()


# ---- cameras and render modes --------------------------------------------------------------


def _frame(**kwargs):
    environment = PlanarArmReachEnv(render_mode="rgb_array", width=64, height=64, **kwargs)
    environment.reset(seed=0, options={"target": (2.0, 2.0), "obstacles": []})
    frame = environment.render().astype(float)
    camera = environment.mujoco_renderer.viewer.cam
    environment.close()
    return frame, camera


def _changed(a, b):
    """Fraction of pixels that differ clearly (by more than 40 levels in a channel)."""
    return float(np.mean(np.abs(a - b).max(axis=2) > 40))


@needs_gl
def test_the_default_free_camera_frames_what_the_side_camera_frames():
    (free, camera), (side, _) = _frame(), _frame(camera_name="side")
    assert camera.type == mujoco.mjtCamera.mjCAMERA_FREE
    # Same view up to rasterisation; another camera changes a third of the pixels.
    assert np.mean(np.abs(free - side)) < 1.0
    assert _changed(free, _frame(camera_name="overview")[0]) > 0.2


@needs_gl
def test_default_camera_config_moves_the_default_camera():
    free, _ = _frame()
    for config in ({"distance": 4.0}, {"azimuth": 60.0}, {"elevation": -20.0}):
        moved, camera = _frame(default_camera_config=config)
        ((key, value),) = config.items()
        assert getattr(camera, key) == pytest.approx(value)
        assert _changed(free, moved) > 0.02, config


def test_an_unknown_camera_name_is_refused_listing_the_cameras():
    with pytest.raises(ValueError, match=r"camera_name: expected one of \['side', 'overview'\]"):
        PlanarArmReachEnv(camera_name="top")


@needs_gl
def test_render_modes_give_frames_of_the_documented_shapes_and_types():
    frames = {}
    for mode in ("rgb_array", "depth_array", "rgbd_tuple"):
        environment = gymnasium.make(sim.ENV_ID, render_mode=mode, width=48, height=36)
        environment.reset(seed=0)
        frames[mode] = environment.render()
        environment.close()
    rgb, depth = frames["rgbd_tuple"]
    assert frames["rgb_array"].shape == rgb.shape == (36, 48, 3)
    assert frames["rgb_array"].dtype == rgb.dtype == np.uint8
    assert frames["depth_array"].shape == depth.shape == (36, 48)
    assert frames["depth_array"].dtype == depth.dtype == np.float32
    np.testing.assert_array_equal(frames["rgb_array"], rgb)
    np.testing.assert_allclose(frames["depth_array"], depth)
    assert 0.0 <= depth.min() < depth.max() <= 1.0


def test_human_without_a_display_is_a_clear_error_made_or_constructed(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    for make in (
        lambda: PlanarArmReachEnv(render_mode="human"),
        lambda: gymnasium.make(sim.ENV_ID, render_mode="human"),
    ):
        with pytest.raises(ValueError, match="render_mode='human': expected a display"):
            make()


def test_the_class_lists_human_but_an_instance_lists_only_what_works_here(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    assert "human" in PlanarArmReachEnv.metadata["render_modes"]
    environment = PlanarArmReachEnv()
    assert environment.metadata["render_modes"] == ["rgb_array", "depth_array", "rgbd_tuple"]
    assert environment.metadata["render_fps"] == 50
    environment.close()


@needs_gl
def test_check_env_passes_with_every_listed_render_mode():
    environment = gymnasium.make(sim.ENV_ID, render_mode="rgb_array", width=32, height=32)
    with warnings.catch_warnings():
        # The checker recommends normalised, bounded boxes; ours are radians, like reacher's.
        warnings.simplefilter("ignore", UserWarning)
        check_env(environment.unwrapped)
    environment.close()


# ---- observation layout --------------------------------------------------------------------


def test_observation_holds_each_documented_block_at_its_documented_place():
    environment = PlanarArmReachEnv(obstacle_slots=2)
    obstacle = Capsule((1.5, 1.0), (2.0, 1.2), 0.2)
    target = np.array([1.0, 3.0])
    environment.reset(seed=0, options={"target": target, "obstacles": [obstacle]})
    for _ in range(3):  # moving, so that qvel differs from qpos and from zero
        obs, _, _, _, info = environment.step(np.array([0.4, -0.3, 0.2, 0.1, -0.2]))
    data, n = environment.data, 5
    tip = info["chain"][-1]
    assert np.all(np.abs(data.qvel) > 1e-3)
    np.testing.assert_array_equal(obs[0:n], data.qpos)
    np.testing.assert_array_equal(obs[n : 2 * n], data.qvel)
    np.testing.assert_allclose(obs[2 * n : 2 * n + 2], tip)
    np.testing.assert_array_equal(obs[2 * n + 2 : 2 * n + 4], target)
    np.testing.assert_allclose(obs[2 * n + 4 : 2 * n + 6], tip - target)
    np.testing.assert_allclose(obs[2 * n + 6 : 2 * n + 12], (1.5, 1.0, 2.0, 1.2, 0.2, 1.0))
    np.testing.assert_array_equal(obs[2 * n + 12 :], np.zeros(OBSTACLE_FEATURES))
    assert obs.shape == environment.observation_space.shape == (2 * n + 6 + 12,)
    layout = observation_slices(n, 2)
    assert [(s.start, s.stop) for s in layout.values()] == [
        (0, 5), (5, 10), (10, 12), (12, 14), (14, 16), (16, 28)
    ]  # fmt: skip
    environment.close()


def test_mujoco_warnings_are_counted_from_mujocos_own_counters():
    environment = PlanarArmReachEnv()
    environment.reset(seed=0, options={"obstacles": []})
    *_, info = environment.step(np.zeros(5))
    assert info["warnings"] == 0
    environment.data.qvel[0] = np.nan  # MuJoCo warns (bad qvel/qacc) and resets its state
    *_, info = environment.step(np.zeros(5))
    assert info["warnings"] >= 1
    environment.close()
