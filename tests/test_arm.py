"""The physics wrapper: setpoints, stepping, tip, contact classification, warnings."""

import math

import numpy as np
import pytest

from bezier_ik import Capsule
from bezier_ik.obstacles import link_clearances
from bezier_ik.scenes import PAPER_JOINTS
from sim.pipeline.arm import COLLISION_DEPTH, Arm
from sim.pipeline.params import NEAR_MISS_GAP
from sim.pipeline.scene import build_scene
from sim.pipeline.setpoints import joint_angles, joint_positions


@pytest.fixture
def arm():
    return Arm(build_scene(PAPER_JOINTS, obstacle_slots=2))


def kinds(contacts):
    return {(c.kind, c.geoms) for c in contacts}


def test_tip_and_joints_follow_the_paper_plane(arm):
    q = np.array([0.3, -0.5, 0.8, 0.1, -0.4])
    arm.set_pose(q)
    expected = joint_positions(q, np.ones(5))
    np.testing.assert_allclose(arm.joint_positions(), expected, atol=1e-12)
    np.testing.assert_allclose(arm.tip(), expected[-1], atol=1e-12)
    np.testing.assert_allclose(joint_angles(arm.joint_positions()), q, atol=1e-12)


def test_servos_settle_the_tip_within_1e_5_under_gravity(arm):
    arm.reset()
    q = np.array([-0.9, 0.4, 0.3, 0.2, 0.1])
    assert arm.set_setpoints(q) == ()
    arm.step(600)
    assert np.hypot(*(arm.tip() - joint_positions(q, np.ones(5))[-1])) <= 1e-5
    assert np.abs(arm.qvel).max() < 1e-3


def test_setpoints_outside_the_actuator_range_are_reported_not_hidden(arm):
    arm.reset()
    assert arm.set_setpoints([2.0, 0, 3.0, 0, -3.0]) == (0, 2, 4)
    assert arm.out_of_range([0.0, 0.0, 0.0, 0.0, 0.0]) == ()


def test_contacts_are_classified_as_floor_self_and_obstacle(arm):
    arm.reset()
    arm.set_pose([0, 0, 2.9, 2.9, 0])
    assert ("self", ("link2", "link4")) in kinds(arm.current_contacts())
    arm.set_pose([1.7, 0, 0, 0, 0])
    assert {c.kind for c in arm.current_contacts()} == {"floor"}
    from sim.pipeline.index import set_obstacles

    set_obstacles(arm.model, [Capsule.disc((0.0, 2.5), 0.1)])
    try:
        arm.set_pose(np.zeros(5))
        found = arm.current_contacts()
        assert kinds(found) == {("obstacle", ("link3", "obstacle0"))}
        assert found[0].depth == pytest.approx(0.15)
    finally:
        set_obstacles(arm.model, [])


def test_adjacent_links_never_count_as_self_contact(arm):
    arm.set_pose([0, 0.0, 2.9, 0, 0])  # a sharp fold at one joint only
    assert not [c for c in arm.current_contacts() if c.kind == "self"]


def test_a_contact_event_keeps_time_depth_and_duration():
    arm = Arm(build_scene(PAPER_JOINTS, [Capsule.disc((1.2, 2.8), 0.1)]))
    arm.reset()
    arm.set_setpoints([-0.8, 0, 0, 0, 0])  # sweeps the straight arm through the disc
    arm.step(400)
    assert arm.contacts(), "the obstacle on the path must be a collision"
    event = arm.contacts()[0]
    assert event.kind == "obstacle" and event.geoms[1] == "obstacle0"
    assert event.depth > COLLISION_DEPTH and event.duration > 0 and event.time > 0


def test_a_near_miss_is_reported_but_is_not_a_collision():
    gap = NEAR_MISS_GAP / 2
    disc = Capsule.disc((-(0.05 + 0.1 + gap), 2.5), 0.1)
    arm = Arm(build_scene(PAPER_JOINTS, [disc]))
    arm.reset()
    arm.step(50)
    assert arm.contacts() == ()
    (miss,) = arm.near_misses()
    assert miss.geoms == ("link3", "obstacle0")
    assert miss.depth == pytest.approx(-gap, abs=1e-9)


def test_solver_clearance_and_mujoco_distance_agree_on_static_poses():
    obstacles = [Capsule.disc((1.5, 3.9), 0.1), Capsule((2.0, 1.0), (3.0, 2.5), 0.15)]
    arm = Arm(build_scene(PAPER_JOINTS, obstacles))
    rng = np.random.default_rng(4)
    for _ in range(25):
        q = rng.uniform(-1.5, 1.5, 5)
        joints = joint_positions(q, np.ones(5))
        arm.set_pose(q)
        np.testing.assert_allclose(
            arm.obstacle_distances(), link_clearances(joints, obstacles, 0.05), atol=1e-6
        )


def test_a_mujoco_warning_fails_loudly(arm, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo appends the warning to ./MUJOCO_LOG.TXT
    arm.reset()
    arm.data.ctrl[0] = math.nan
    with pytest.raises(RuntimeError, match="mjWARN_BADCTRL"):
        arm.step(2)
    arm.reset()


def test_same_setpoints_give_the_same_trajectory():
    def run():
        arm = Arm(build_scene(PAPER_JOINTS))
        arm.set_setpoints([0.5, -0.5, 0.5, -0.5, 0.5])
        out = []
        for _ in range(20):
            arm.step(10)
            out.append(arm.qpos)
        return np.array(out)

    np.testing.assert_array_equal(run(), run())


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda a: a.set_setpoints([0.0, 0.0]), ValueError, r"shape \(5,\)"),
        (lambda a: a.set_setpoints([0, 0, 0, 0, np.inf]), ValueError, "finite"),
        (lambda a: a.step(0), ValueError, r"n: expected an integer >= 1"),
        (lambda a: a.geom_distance("link1", "nope"), ValueError, "no geom named"),
        (lambda a: Arm("model"), TypeError, "MjModel"),
        (lambda a: Arm(a.model, collision_depth=-1), ValueError, "collision_depth"),
        (lambda a: Arm(a.model, near_gap=-0.01), ValueError, "near_gap"),
    ],
)
def test_bad_input_raises_a_clear_error(arm, call, error, match):
    with pytest.raises(error, match=match):
        call(arm)


def _beside(joints, link, gap, obstacle_radius=0.1):
    """A disc ``gap`` clear of the capsule of ``link`` (0-based), beside its midpoint."""
    a, b = joints[link], joints[link + 1]
    normal = np.array([-(b - a)[1], (b - a)[0]]) / np.hypot(*(b - a))
    return Capsule.disc((a + b) / 2 + normal * (0.05 + obstacle_radius + gap), obstacle_radius)


@pytest.mark.parametrize("gap", [0.012, 0.008, 0.002])
def test_a_link_near_but_clear_of_an_obstacle_feels_no_contact_force(gap):
    q = np.array([0.3, -0.5, 0.8, 0.1, -0.4])
    joints = joint_positions(q, np.ones(5))
    arm = Arm(build_scene(PAPER_JOINTS, [_beside(joints, 3, gap)]))
    arm.reset(q)
    assert arm.geom_distance("link4", "obstacle0") == pytest.approx(gap, abs=1e-9)
    assert arm.data.ncon == 0 and arm.data.nefc == 0
    np.testing.assert_array_equal(arm.data.qfrc_constraint, 0.0)
    assert arm.contacts() == ()
    if gap < NEAR_MISS_GAP:
        (miss,) = arm.near_misses()
        assert miss.geoms == ("link4", "obstacle0")
        assert miss.depth == pytest.approx(-gap, abs=1e-9)
    else:
        assert arm.events() == ()


def test_a_pose_0_005_from_an_obstacle_holds_its_setpoint_without_contact_force():
    q = np.array([0.3, -0.5, 0.8, 0.1, -0.4])
    joints = joint_positions(q, np.ones(5))
    arm = Arm(build_scene(PAPER_JOINTS, [_beside(joints, 4, 0.005)]))
    arm.reset(q)
    arm.set_setpoints(q)
    for _ in range(100):  # 1 s in 10 ms control periods
        arm.step(5)
        assert np.hypot(*(arm.tip() - joints[-1])) <= 1e-5
        assert arm.data.nefc == 0
    assert arm.contacts() == ()
    (miss,) = arm.near_misses()  # one event over the whole hold, not one per period
    assert miss.geoms == ("link5", "obstacle0")
    assert miss.duration == pytest.approx(arm.time, abs=1e-9)


def test_a_touching_contact_between_near_miss_samples_is_still_recorded():
    arm = Arm(build_scene(PAPER_JOINTS, [Capsule.disc((1.2, 2.8), 0.1)]))
    arm.reset()
    arm.set_setpoints([-0.8, 0, 0, 0, 0])
    arm.step(400)  # one call: near misses sampled only at its ends, touching at every step
    assert arm.contacts()
    for event in arm.contacts():
        assert event.kind == "obstacle" and event.depth > COLLISION_DEPTH and event.duration > 0
        assert arm.geom_distance(*event.geoms) > NEAR_MISS_GAP  # swept past: clear at the end


def test_reset_at_angles_holds_the_arm_there():
    arm = Arm(build_scene(PAPER_JOINTS))
    q = np.array([0.6, -0.4, 0.3, 0.2, -0.1])
    arm.reset(q)
    np.testing.assert_array_equal(arm.qpos, q)
    arm.step(200)  # 0.4 s with the servos holding their setpoints
    np.testing.assert_allclose(arm.qpos, q, atol=1e-6)
    assert arm.time == pytest.approx(0.4)
    arm.reset()
    np.testing.assert_array_equal(arm.qpos, 0.0)
    assert arm.time == 0.0


def test_only_events_deeper_than_collision_depth_are_collisions():
    overlap = 1e-4
    disc = Capsule.disc((0.05 + 0.1 - overlap, 2.5), 0.1)  # overlaps link 3 by 1e-4
    lenient = Arm(build_scene(PAPER_JOINTS, [disc]), collision_depth=1e-3)
    strict = Arm(build_scene(PAPER_JOINTS, [disc]), collision_depth=1e-5)
    for arm in (lenient, strict):
        (event,) = arm.events()
        assert event.depth == pytest.approx(overlap, abs=1e-9)
    assert lenient.contacts() == () and len(lenient.near_misses()) == 1
    assert len(strict.contacts()) == 1 and strict.near_misses() == ()


def test_a_touch_is_stamped_with_the_time_of_the_pose_that_touched():
    # mj_step detects contacts at the pose it starts from: the event time is that pose's time.
    disc = [Capsule.disc((1.2, 2.8), 0.1)]
    probe = Arm(build_scene(PAPER_JOINTS, disc))
    probe.set_setpoints([-0.8, 0, 0, 0, 0])
    first = None
    for _ in range(300):
        probe.step(1)
        if first is None and probe.obstacle_distances().min() < 0:
            first = probe.time
    assert first is not None
    arm = Arm(build_scene(PAPER_JOINTS, disc), near_gap=0.0)  # touching only
    arm.set_setpoints([-0.8, 0, 0, 0, 0])
    arm.step(300)  # one call: near pairs sampled once, at its end
    assert arm.contacts()[0].time == pytest.approx(first, abs=1e-12)


def test_near_misses_are_measured_at_the_pose_after_each_step():
    q = np.array([0.3, -0.5, 0.8, 0.1, -0.4])
    arm = Arm(build_scene(PAPER_JOINTS, [_beside(joint_positions(q, np.ones(5)), 3, 0.009)]))
    arm.reset(q)
    arm.set_setpoints(q + [0.0, 0.0, 0.0, 0.012, 0.0])  # link 4 turns toward the disc
    previous, checked = math.inf, 0
    for _ in range(15):
        arm.step(5)
        gap = arm.geom_distance("link4", "obstacle0")
        if gap >= previous:
            break  # the approach is over (the servo overshoots a little)
        previous, checked = gap, checked + 1
        (miss,) = [e for e in arm.events() if e.geoms == ("link4", "obstacle0")]
        assert miss.depth == pytest.approx(-gap, abs=1e-12)  # the closest gap is the latest
    assert checked >= 5 and 0 < previous < 0.004
