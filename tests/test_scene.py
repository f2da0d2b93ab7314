"""The MJCF models: every model compiles, steps cleanly, is fully named, and the shipped
paper arm is what build_scene builds."""

import mujoco
import numpy as np
import pytest

import sim  # noqa: F401  (sets MUJOCO_GL before mujoco is used)
from bezier_ik import Capsule
from bezier_ik.scenes import PAPER_JOINTS, PAPER_OBSTACLE_SCENES
from sim.pipeline import index, params, scene

FIG10B = PAPER_OBSTACLE_SCENES[1]


def chain(n: int, length: float = 1.0) -> np.ndarray:
    return np.column_stack([np.zeros(n + 1), length * np.arange(n + 1)])


def shipped() -> mujoco.MjModel:
    return scene.load_arm5()


def built_paper() -> mujoco.MjModel:
    return scene.build_scene(PAPER_JOINTS, FIG10B.obstacles, target=FIG10B.target)


MODELS = {
    "shipped-scene": shipped,
    "built-paper": built_paper,
    "built-3-link": lambda: scene.build_scene(
        chain(3, 1.5), (Capsule.disc((1.0, 2.5), 0.2), Capsule((2, 1), (3, 1.5), 0.1))
    ),
    "built-8-link": lambda: scene.build_scene(
        chain(8, 0.6), (Capsule.disc((1.5, 3.0), 0.15),), obstacle_slots=3, link_radius=0.03
    ),
}


@pytest.fixture(params=sorted(MODELS))
def model(request):
    return MODELS[request.param]()


def rollout(model: mujoco.MjModel, seed: int, steps: int = 400) -> np.ndarray:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    rng = np.random.default_rng(seed)
    low, high = model.actuator_ctrlrange.T
    out = []
    for k in range(steps):
        if k % 20 == 0:
            data.ctrl[:] = np.clip(data.qpos + rng.normal(0.0, 0.3, model.nu), low, high)
        mujoco.mj_step(model, data)
        out.append(data.qpos.copy())
    assert not np.any(data.warning.number), "MuJoCo warned during the rollout"
    return np.array(out)


def test_every_model_steps_under_seeded_control_noise_without_warnings(model):
    qpos = rollout(model, seed=3)
    assert np.all(np.isfinite(qpos))
    assert np.ptp(qpos, axis=0).max() > 0.05  # the noise really moved the arm


def test_same_seed_gives_the_same_trajectory(model):
    np.testing.assert_array_equal(rollout(model, seed=7, steps=200), rollout(model, 7, 200))


def test_every_component_is_named(model):
    kinds = {
        "body": (model.nbody, mujoco.mjtObj.mjOBJ_BODY),
        "joint": (model.njnt, mujoco.mjtObj.mjOBJ_JOINT),
        "geom": (model.ngeom, mujoco.mjtObj.mjOBJ_GEOM),
        "actuator": (model.nu, mujoco.mjtObj.mjOBJ_ACTUATOR),
        "site": (model.nsite, mujoco.mjtObj.mjOBJ_SITE),
        "camera": (model.ncam, mujoco.mjtObj.mjOBJ_CAMERA),
        "light": (model.nlight, mujoco.mjtObj.mjOBJ_LIGHT),
        "material": (model.nmat, mujoco.mjtObj.mjOBJ_MATERIAL),
        "texture": (model.ntex, mujoco.mjtObj.mjOBJ_TEXTURE),
        "key": (model.nkey, mujoco.mjtObj.mjOBJ_KEY),
    }
    for kind, (count, obj) in kinds.items():
        start = 1 if kind == "body" else 0  # the world body is MuJoCo's
        for i in range(start, count):
            assert mujoco.mj_id2name(model, obj, i), f"unnamed {kind} {i}"


def test_models_use_radians_implicitfast_and_position_servos(model):
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.timestep == params.TIMESTEP
    assert np.all(model.actuator_biastype == mujoco.mjtBias.mjBIAS_AFFINE)
    assert np.all(model.jnt_range[1:, 1] == pytest.approx(np.radians(170.0)))
    assert model.jnt_range[0, 1] == pytest.approx(np.radians(100.0))  # would be 0.03 in degrees
    np.testing.assert_allclose(model.actuator_ctrlrange, model.jnt_range)
    assert model.key("home").name == "home"
    np.testing.assert_array_equal(model.key_qpos[0], 0.0)


def _by_name(model, obj, count):
    return {mujoco.mj_id2name(model, obj, i): i for i in range(count)}


def test_shipped_scene_is_what_build_scene_builds():
    a, b = shipped(), built_paper()
    assert a.opt.timestep == b.opt.timestep and a.opt.integrator == b.opt.integrator
    checks = {
        (mujoco.mjtObj.mjOBJ_BODY, "nbody"): ("body_pos", "body_quat", "body_mocapid"),
        (mujoco.mjtObj.mjOBJ_JOINT, "njnt"): ("jnt_axis", "jnt_range", "jnt_limited"),
        (mujoco.mjtObj.mjOBJ_GEOM, "ngeom"): (
            "geom_type",
            "geom_size",
            "geom_pos",
            "geom_quat",
            "geom_contype",
            "geom_conaffinity",
            "geom_group",
            "geom_margin",
            "geom_gap",
            "geom_rgba",
        ),
        (mujoco.mjtObj.mjOBJ_ACTUATOR, "nu"): (
            "actuator_gainprm",
            "actuator_biasprm",
            "actuator_ctrlrange",
            "actuator_forcerange",
        ),
        (mujoco.mjtObj.mjOBJ_SITE, "nsite"): ("site_pos", "site_size", "site_rgba"),
        (mujoco.mjtObj.mjOBJ_CAMERA, "ncam"): ("cam_pos", "cam_quat"),
    }
    for (obj, count), fields in checks.items():
        names_a, names_b = _by_name(a, obj, getattr(a, count)), _by_name(b, obj, getattr(b, count))
        assert names_a.keys() == names_b.keys(), obj
        for name in names_a:
            for field in fields:
                np.testing.assert_allclose(
                    getattr(a, field)[names_a[name]],
                    getattr(b, field)[names_b[name]],
                    atol=1e-6,
                    err_msg=f"{field} of {name!r}",
                )
    for k in range(1, 6):
        for field in ("mass", "inertia", "ipos"):
            np.testing.assert_allclose(
                getattr(a.body(f"link{k}"), field), getattr(b.body(f"link{k}"), field), atol=1e-9
            )
    np.testing.assert_allclose(a.body_gravcomp, b.body_gravcomp)
    np.testing.assert_allclose(a.dof_damping, b.dof_damping)
    np.testing.assert_allclose(a.dof_armature, b.dof_armature)
    # the shipped numbers are the constants of sim.pipeline.params
    kp, damping, force = params.servo_parameters(np.ones(5))
    np.testing.assert_allclose(a.actuator_gainprm[:, 0], kp)
    np.testing.assert_allclose(a.dof_damping, damping)
    np.testing.assert_allclose(a.actuator_forcerange[:, 1], force)
    assert a.geom("link1").size[0] == params.LINK_RADIUS
    floor = a.geom("floor")
    # the floor box's top face is the floor surface
    assert floor.pos[2] + floor.size[2] == pytest.approx(params.floor_height())
    assert floor.size[2] == pytest.approx(params.FLOOR_THICKNESS / 2)


def test_shipped_and_built_arm_put_the_tip_at_the_same_place():
    a, b = shipped(), built_paper()
    da, db = mujoco.MjData(a), mujoco.MjData(b)
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform(-2.5, 2.5, 5)
        da.qpos[:] = db.qpos[:] = q
        mujoco.mj_kinematics(a, da)
        mujoco.mj_kinematics(b, db)
        np.testing.assert_allclose(da.site("tip").xpos, db.site("tip").xpos, atol=1e-12)


def test_home_pose_stands_straight_up_in_the_x_z_plane():
    m = shipped()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.site("tip").xpos, [0.0, 0.0, 5.0], atol=1e-12)
    assert d.ncon == 0


def test_positive_angle_is_counter_clockwise_in_the_paper_plane():
    m = shipped()
    d = mujoco.MjData(m)
    d.qpos[0] = np.pi / 2
    mujoco.mj_kinematics(m, d)
    np.testing.assert_allclose(d.site("tip").xpos, [-5.0, 0.0, 0.0], atol=1e-12)


def test_a_disc_obstacle_is_a_capsule_across_the_plane():
    m = built_paper()
    g = m.geom("obstacle0")
    assert g.type[0] == mujoco.mjtGeom.mjGEOM_CAPSULE
    assert g.size[0] == pytest.approx(0.1)
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    np.testing.assert_allclose(d.geom("obstacle0").xpos, [1.5, 0.0, 3.9])
    axis = d.geom("obstacle0").xmat.reshape(3, 3)[:, 2]
    np.testing.assert_allclose(np.abs(axis), [0, 1, 0], atol=1e-12)


def test_set_obstacles_moves_slots_and_disables_unused_ones():
    m = scene.build_scene(chain(5), obstacle_slots=2)
    d = mujoco.MjData(m)
    assert m.geom("obstacle0").contype[0] == 0
    index.set_obstacles(m, [Capsule.disc((0.0, 2.5), 0.2)])  # on the straight arm
    mujoco.mj_forward(m, d)
    pairs = {(m.geom(c.geom1).name, m.geom(c.geom2).name) for c in d.contact[: d.ncon]}
    assert any("obstacle0" in p for p in pairs)
    assert m.geom("obstacle1").contype[0] == 0 and m.geom("obstacle1").rgba[3] == 0
    index.set_obstacles(m, [])
    mujoco.mj_forward(m, d)
    assert d.ncon == 0


def test_set_target_moves_the_marker():
    m = scene.build_scene(chain(5))
    d = mujoco.MjData(m)
    index.set_target(m, d, (2.0, 1.0))
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.site("target").xpos, [2.0, 0.0, 1.0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"joints": [[0, 0]]}, "at least 2"),
        ({"joints": [[0, 0], [0, 1]], "link_radius": -1}, "link_radius"),
        (
            {
                "joints": [[0, 0], [0, 1]],
                "obstacles": [Capsule.disc((1, 1), 0.1)],
                "obstacle_slots": 0,
            },
            "obstacle_slots",
        ),
        ({"joints": [[0, 0], [0, 1]], "obstacles": ["rock"]}, "Capsule"),
        ({"joints": [[0, 0], [0, 1]], "target": (1, np.nan)}, "finite"),
    ],
)
def test_bad_input_raises_a_clear_value_error(kwargs, match):
    joints = kwargs.pop("joints")
    with pytest.raises(ValueError, match=match):
        scene.build_scene(joints, **kwargs)


def test_set_obstacles_rejects_more_obstacles_than_slots():
    m = scene.build_scene(chain(2), obstacle_slots=1)
    with pytest.raises(ValueError, match="1 obstacle slots"):
        index.set_obstacles(m, [Capsule.disc((1, 1), 0.1)] * 2)


@pytest.mark.parametrize(
    "obstacle",
    [
        Capsule.disc((0.0, 2.5), 0.3),  # larger than the slot's compiled size
        Capsule.disc((0.3, 2.5), 0.3),  # touches only through the grown radius
        Capsule((-3.0, 2.5), (0.1, 2.5), 0.05),  # long: crosses the arm far from its centre
    ],
)
def test_a_filled_obstacle_slot_collides_with_the_mid_phase_on(obstacle):
    m = scene.build_scene(PAPER_JOINTS, (), obstacle_slots=1)
    assert not m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_MIDPHASE
    index.set_obstacles(m, [obstacle])
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    pairs = {(m.geom(c.geom1).name, m.geom(c.geom2).name) for c in d.contact[: d.ncon]}
    assert pairs == {("link3", "obstacle0")}
    expected = mujoco.mj_geomDistance(m, d, m.geom("link3").id, m.geom("obstacle0").id, 1.0, None)
    assert d.contact.dist[0] == pytest.approx(expected, abs=1e-9) and expected < 0


def test_geoms_have_no_contact_margin(model):
    np.testing.assert_array_equal(model.geom_margin, 0.0)
    np.testing.assert_array_equal(model.geom_gap, 0.0)


def test_shipped_and_built_scenes_have_the_same_gradient_skybox():
    for m in (shipped(), built_paper()):
        sky = m.texture("skybox")
        assert sky.type[0] == mujoco.mjtTexture.mjTEXTURE_SKYBOX
        assert (sky.width[0], sky.height[0]) == (params.SKYBOX_SIZE, 6 * params.SKYBOX_SIZE)
    np.testing.assert_array_equal(shipped().tex_data, built_paper().tex_data)


def test_the_default_target_marker_is_the_home_tip_whatever_pose_is_given():
    from sim.pipeline.setpoints import joint_positions

    lengths = np.array([1.5, 1.0, 0.5])
    bent = joint_positions([0.5, -0.3, 0.9], lengths, base=(1.0, 0.5))
    m = scene.build_scene(bent)
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.site("target").xpos, [1.0, 0.0, 0.5 + 3.0], atol=1e-12)
    np.testing.assert_allclose(d.site("tip").xpos, [1.0, 0.0, 0.5 + 3.0], atol=1e-12)  # home
    placed = scene.build_scene(bent, target=(2.0, 1.0))
    np.testing.assert_allclose(placed.key_mpos[0], [2.0, 0.0, 1.0])


def test_each_joint_gets_the_servo_tuned_on_its_own_inertia():
    lengths = np.array([1.5, 1.0, 0.5])
    m = scene.build_scene(np.column_stack([np.zeros(4), np.concatenate([[0], np.cumsum(lengths)])]))
    kp, damping, force = params.servo_parameters(lengths)
    assert len(set(damping)) == 3  # three different joints, three different servos
    np.testing.assert_allclose(m.dof_damping, damping)
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], kp)
    np.testing.assert_allclose(m.actuator_biasprm[:, 1], -kp)
    np.testing.assert_allclose(m.actuator_forcerange, np.column_stack([-force, force]))
    for k, length in enumerate(lengths):
        mass, inertia = params.link_inertial(length, params.LINK_RADIUS)
        assert m.body(f"link{k + 1}").mass[0] == pytest.approx(mass)
        np.testing.assert_allclose(m.body(f"link{k + 1}").inertia, inertia)
