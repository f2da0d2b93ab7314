"""The scene index: the naming contract, geom roles, contact kinds, obstacle slots and target."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import sim  # noqa: F401  (sets MUJOCO_GL before MuJoCo renders anything)
from bezier_ik import Capsule, Floor
from bezier_ik.scenes import PAPER_JOINTS
from sim.pipeline import index, params
from sim.pipeline.index import FLOOR, LINK, OBSTACLE, OTHER, PARKED, SceneIndex
from sim.pipeline.scene import build_scene
from sim.pipeline.setpoints import joint_positions

TWO_LINKS = """
<mujoco>
  <compiler angle="radian"/>
  <worldbody>
    <geom name="floor" type="plane" pos="0 0 -0.2" size="5 5 0.1"/>
    <body name="link1">
      <joint name="joint1" type="hinge" axis="0 -1 0"/>
      <geom name="link1" type="capsule" fromto="0 0 0 0 0 1" size="0.05"/>
      <body name="link2" pos="0 0 1">
        <joint name="joint2" type="hinge" axis="0 -1 0"/>
        <geom name="link2" type="capsule" fromto="0 0 0 0 0 1" size="0.05"/>
        {tip}
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def two_links(tip: str = '<site name="tip" pos="0 0 1"/>') -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(TWO_LINKS.replace("{tip}", tip))


@pytest.fixture
def built():
    model = build_scene(PAPER_JOINTS, [Capsule.disc((2.0, 2.0), 0.2)], obstacle_slots=3)
    return model, SceneIndex(model)


def geom(model, name: str) -> int:
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)


def test_the_index_resolves_every_named_part(built):
    model, scene = built
    assert scene.n_links == 5
    assert [model.body(int(b)).name for b in scene.bodies] == [f"link{k}" for k in range(1, 6)]
    assert model.site(scene.tip_site).name == "tip"
    assert scene.floor == geom(model, "floor")
    assert [(model.body(b).name, model.geom(g).name) for b, g in scene.slots] == [
        (f"obstacle{k}", f"obstacle{k}") for k in range(3)
    ]
    assert model.body(scene.target_body).name == "target"
    assert scene.names == [model.geom(i).name for i in range(model.ngeom)]


def test_every_geom_has_its_role_and_links_their_index(built):
    model, scene = built
    for name, role in [("link1", LINK), ("link5", LINK), ("obstacle0", OBSTACLE),
                       ("obstacle2", OBSTACLE), ("floor", FLOOR), ("link3_visual", OTHER),
                       ("base", OTHER)]:  # fmt: skip
        assert scene.role[geom(model, name)] == role, name
    # An empty slot (contype 0) is still an obstacle slot.
    assert model.geom_contype[geom(model, "obstacle2")] == 0
    assert [model.geom(int(g)).name for g in scene.link_geoms] == [f"link{k}" for k in range(1, 6)]
    assert [scene.link_of[g] for g in scene.link_geoms] == [0, 1, 2, 3, 4]
    assert scene.link_of[geom(model, "link2_visual")] == -1
    assert [model.geom(int(g)).name for g in scene.obstacle_geoms] == [
        "obstacle0", "obstacle1", "obstacle2"
    ]  # fmt: skip


def test_a_geom_that_can_only_be_collided_with_is_still_a_link():
    # contype 0, conaffinity 1: it collides with geoms whose contype matches; a link all the same.
    model = mujoco.MjModel.from_xml_string(
        TWO_LINKS.replace(
            '<geom name="link2" type="capsule"', '<geom name="link2" contype="0" type="capsule"'
        ).replace("{tip}", '<site name="tip" pos="0 0 1"/>')
    )
    scene = SceneIndex(model)
    assert model.geom("link2").contype[0] == 0 and model.geom("link2").conaffinity[0] == 1
    assert scene.role[geom(model, "link2")] == LINK and scene.link_of[geom(model, "link2")] == 1


def test_a_model_without_a_link_body_or_a_tip_is_refused():
    with pytest.raises(ValueError, match=r"expected a site named 'tip'"):
        SceneIndex(two_links(tip=""))
    broken = mujoco.MjModel.from_xml_string(
        TWO_LINKS.replace('body name="link2"', 'body name="forearm"').replace(
            "{tip}", '<site name="tip" pos="0 0 1"/>'
        )
    )
    with pytest.raises(ValueError, match=r"missing link bodies \['link2'\]"):
        SceneIndex(broken)


def test_contact_kinds_name_what_the_link_touched(built):
    model, scene = built
    link1, link3 = geom(model, "link1"), geom(model, "link3")
    floor, rock = geom(model, "floor"), geom(model, "obstacle0")
    assert scene.kind(link3, rock) == ("obstacle", (link3, rock))
    assert scene.kind(rock, link3) == ("obstacle", (link3, rock))  # link first either way
    assert scene.kind(floor, link1) == ("floor", (link1, floor))
    assert scene.kind(link3, link1) == ("self", (link1, link3))
    assert scene.kind(link1, link3) == ("self", (link1, link3))
    assert scene.kind(rock, floor) is None  # no link involved
    assert scene.kind(link1, geom(model, "base")) is None  # the pedestal is decoration


def test_floor_height_is_the_top_face_of_a_box_floor_or_the_plane():
    for radius in (0.05, 0.12):
        model = build_scene(PAPER_JOINTS, link_radius=radius)
        height = SceneIndex(model).floor_height(model)
        assert height == pytest.approx(params.floor_height(radius), abs=1e-12)
        assert model.geom_type[geom(model, "floor")] == mujoco.mjtGeom.mjGEOM_BOX
    plane = two_links()
    assert SceneIndex(plane).floor_height(plane) == pytest.approx(-0.2)
    bare = build_scene(PAPER_JOINTS, floor=False)
    assert SceneIndex(bare).floor_height(bare) == -math.inf


def pose_with_depth(depth: float) -> tuple[mujoco.MjModel, mujoco.MjData, SceneIndex]:
    """The straight paper arm with a disc overlapping link 3 by ``depth``."""
    model = build_scene(PAPER_JOINTS, obstacle_slots=1)
    scene = SceneIndex(model)
    index.set_obstacles(model, [Capsule.disc((0.05 + 0.1 - depth, 2.5), 0.1)], scene)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data, scene


def test_collision_kind_reports_only_contacts_deeper_than_the_depth():
    model, data, scene = pose_with_depth(0.004)
    assert data.ncon == 1 and data.contact.dist[0] == pytest.approx(-0.004, abs=1e-9)
    assert scene.collision_kind(data, 0.001) == "obstacle"
    assert scene.collision_kind(data, 0.01) == ""
    data.qpos[0] = 1.8  # the straight arm lies down, through the floor
    mujoco.mj_forward(model, data)
    assert scene.collision_kind(data, 1e-5) == "floor"
    data.qpos[:] = [0.0, 0.0, 2.9, 2.9, 0.0]  # folded: link 4 crosses link 2
    mujoco.mj_forward(model, data)
    assert scene.collision_kind(data, 1e-5) == "self"


def test_set_obstacles_fills_slots_refreshes_bounds_and_disables_the_rest():
    model = build_scene(PAPER_JOINTS, obstacle_slots=3)
    scene = SceneIndex(model)
    big = Capsule((-2.0, 1.0), (-1.0, 3.0), 0.3)
    index.set_obstacles(model, [Capsule.disc((2.0, 2.0), 0.25), big], scene)
    g0, g1, g2 = scene.obstacle_geoms
    half = math.hypot(1.0, 2.0) / 2
    assert model.geom_size[g0].tolist() == pytest.approx([0.25, params.OBSTACLE_HALF_WIDTH, 0])
    assert model.geom_rbound[g0] == pytest.approx(0.25 + params.OBSTACLE_HALF_WIDTH)
    assert model.geom_size[g1].tolist() == pytest.approx([0.3, half, 0.0])
    assert model.geom_rbound[g1] == pytest.approx(0.3 + half)
    np.testing.assert_allclose(model.geom_aabb[g1], [0, 0, 0, 0.3, 0.3, 0.3 + half])
    np.testing.assert_allclose(model.body_pos[scene.slots[1][0]], [-1.5, 0.0, 2.0])
    for g in (g0, g1):
        assert model.geom_contype[g] == 1 and model.geom_conaffinity[g] == 1
        assert model.geom_rgba[g, 3] == 1.0
    assert model.geom_contype[g2] == 0 and model.geom_conaffinity[g2] == 0
    assert model.geom_rgba[g2, 3] == 0.0
    np.testing.assert_allclose(model.body_pos[scene.slots[2][0]], PARKED)
    # Emptying the scene disables every slot; filling it again enables the first.
    index.set_obstacles(model, [], scene)
    assert not model.geom_contype[scene.obstacle_geoms].any()
    assert not model.geom_conaffinity[scene.obstacle_geoms].any()
    index.set_obstacles(model, [big], scene)
    assert model.geom_contype[g0] == 1 and model.geom_contype[g1] == 0


def test_a_disabled_slot_collides_with_nothing_even_inside_the_arm():
    model = build_scene(PAPER_JOINTS, obstacle_slots=1)
    index.set_obstacles(model, [])
    model.body_pos[SceneIndex(model).slots[0][0]] = [0.0, 0.0, 2.5]  # moved onto link 3
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.ncon == 0


def test_obstacle_poses_put_the_capsule_section_in_the_plane():
    pos, quat, radius, half = index.obstacle_pose(Capsule.disc((1.0, 2.0), 0.3))
    np.testing.assert_allclose(pos, [1.0, 0.0, 2.0])
    assert (radius, half) == (0.3, params.OBSTACLE_HALF_WIDTH)
    axis = np.zeros(9)
    mujoco.mju_quat2Mat(axis, quat)
    np.testing.assert_allclose(np.abs(axis.reshape(3, 3)[:, 2]), [0, 1, 0], atol=1e-12)
    pos, quat, radius, half = index.obstacle_pose(Capsule((0.0, 0.0), (3.0, 4.0), 0.1))
    np.testing.assert_allclose(pos, [1.5, 0.0, 2.0])
    assert half == pytest.approx(2.5)
    mujoco.mju_quat2Mat(axis, quat)
    np.testing.assert_allclose(axis.reshape(3, 3)[:, 2], [0.6, 0.0, 0.8], atol=1e-12)


def test_set_target_moves_the_mocap_marker_and_refuses_a_model_without_one():
    model = build_scene(PAPER_JOINTS)
    data = mujoco.MjData(model)
    index.set_target(model, data, (1.5, -0.5))
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.site("target").xpos, [1.5, 0.0, -0.5])
    np.testing.assert_allclose(data.mocap_pos[0], [1.5, 0.0, -0.5])
    with pytest.raises(ValueError, match="no mocap body named 'target'"):
        plain = two_links()
        index.set_target(plain, mujoco.MjData(plain), (1.0, 1.0))
    with pytest.raises(ValueError, match="finite"):
        index.set_target(model, data, (1.0, math.nan))


def test_scene_obstacles_must_be_capsules_the_floor_is_built_in():
    assert index.as_capsules([Capsule.disc((1, 1), 0.1)]) == (Capsule.disc((1, 1), 0.1),)
    with pytest.raises(ValueError, match="expected Capsule items"):
        index.as_capsules([Capsule.disc((1, 1), 0.1), Floor(0.0)])
    model = build_scene(PAPER_JOINTS, obstacle_slots=1)
    with pytest.raises(ValueError, match="the floor is part of the scene"):
        index.set_obstacles(model, [Floor(-0.1)])


def test_the_chain_and_tip_read_from_mujoco_are_the_forward_kinematics(built):
    model, scene = built
    data = mujoco.MjData(model)
    q = np.array([0.4, -0.3, 0.9, -1.2, 0.5])
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    expected = joint_positions(q, np.ones(5))
    np.testing.assert_allclose(scene.chain(data), expected, atol=1e-12)
    np.testing.assert_allclose(scene.tip(data), expected[-1], atol=1e-12)
