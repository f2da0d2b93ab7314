"""Contact events: open and close, depth, duration, near misses, and which pairs are followed."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import sim  # noqa: F401  (sets MUJOCO_GL before MuJoCo renders anything)
from bezier_ik import Capsule
from bezier_ik.scenes import PAPER_JOINTS
from sim.pipeline.contacts import ContactLog, near_pairs
from sim.pipeline.index import SceneIndex, set_obstacles
from sim.pipeline.scene import build_scene

GAP = 0.01


class Scene:
    """The straight paper arm and one obstacle slot, stepped by hand (no dynamics)."""

    def __init__(self) -> None:
        self.model = build_scene(PAPER_JOINTS, obstacle_slots=1)
        self.index = SceneIndex(self.model)
        self.data = mujoco.MjData(self.model)
        self.log = ContactLog(self.model, self.index, GAP)

    def beside_link3(self, gap: float, t: float) -> None:
        """Put the disc ``gap`` right of link 3 (negative: overlapping) and log at time ``t``."""
        self.place([Capsule.disc((0.05 + 0.1 + gap, 2.5), 0.1)], t)

    def place(self, obstacles, t: float, qpos=None) -> None:
        set_obstacles(self.model, obstacles, self.index)
        if qpos is not None:
            self.data.qpos[:] = qpos
        mujoco.mj_forward(self.model, self.data)
        self.log.touching(self.data, t)
        self.log.sample(self.data, t)


def test_an_event_opens_at_first_touch_keeps_its_deepest_depth_and_closes_when_clear():
    scene = Scene()
    for t, gap in [(0.10, -0.004), (0.11, -0.008), (0.12, -0.002), (0.13, 0.05)]:
        scene.beside_link3(gap, t)
    (event,) = scene.log.events()
    assert (event.kind, event.geoms) == ("obstacle", ("link3", "obstacle0"))
    assert event.time == pytest.approx(0.10)
    assert event.duration == pytest.approx(0.02)
    assert event.depth == pytest.approx(0.008, abs=1e-9)


def test_two_separate_touches_are_two_events():
    scene = Scene()
    for t, gap in [(0.2, -0.004), (0.21, 0.05), (0.22, 0.05), (0.23, -0.006), (0.24, -0.006)]:
        scene.beside_link3(gap, t)
    first, second = scene.log.events()  # the second is still going on
    assert (first.time, first.duration) == pytest.approx((0.2, 0.0))
    assert (second.time, second.duration) == pytest.approx((0.23, 0.01))
    assert first.depth == pytest.approx(0.004, abs=1e-9)
    assert second.depth == pytest.approx(0.006, abs=1e-9)


def test_a_near_miss_is_an_event_with_a_negative_depth_the_closest_gap():
    scene = Scene()
    for t, gap in [(0.0, 0.02), (0.01, 0.007), (0.02, 0.003), (0.03, 0.006), (0.04, 0.02)]:
        scene.beside_link3(gap, t)
    (miss,) = scene.log.events()
    assert miss.time == pytest.approx(0.01) and miss.duration == pytest.approx(0.02)
    assert miss.depth == pytest.approx(-0.003, abs=1e-9)


def test_pairs_beyond_the_near_gap_are_no_event():
    scene = Scene()
    for t in (0.0, 0.01, 0.02):
        scene.beside_link3(GAP + 0.001, t)
    assert scene.log.events() == ()


def test_an_end_on_near_miss_is_seen():
    # A capsule standing on the tip's axis, 0.005 above the tip capsule: the two bounding
    # spheres are 0.005 apart too, so only a broad phase that adds the gap finds the pair.
    scene = Scene()
    scene.place([Capsule((0.0, 5.155), (0.0, 6.155), 0.1)], 0.0)
    ((pair, distance),) = scene.log.near(scene.data)
    assert [scene.index.names[g] for g in pair] == ["link5", "obstacle0"]
    assert distance == pytest.approx(0.005, abs=1e-9)


def test_self_pairs_are_links_that_share_no_joint():
    scene = Scene()
    names = scene.index.names
    self_pairs = {
        (names[a], names[b])
        for a, b in near_pairs(scene.model, scene.index)
        if scene.index.kind(a, b)[0] == "self"
    }
    expected = {(f"link{i}", f"link{j}") for i in range(1, 6) for j in range(i + 2, 6)}
    assert self_pairs == expected
    others = [p for p in near_pairs(scene.model, scene.index) if scene.index.kind(*p)[0] != "self"]
    assert len(others) == 5 * 2  # every link against the floor and the one obstacle slot


def test_a_sharp_fold_at_one_joint_is_no_self_contact_but_a_crossing_is():
    scene = Scene()
    scene.place([], 0.0, qpos=[0.0, 0.0, 2.9, 0.0, 0.0])  # link 3 folded back onto link 2
    assert scene.log.events() == ()
    scene.place([], 0.01, qpos=[0.0, 0.0, 2.9, 2.9, 0.0])  # link 4 crosses link 2
    kinds = {(c.kind, c.geoms) for c in scene.log.events()}
    assert ("self", ("link2", "link4")) in kinds
    assert {k for k, _ in kinds} == {"self"}


def test_current_lists_pairs_touching_or_near_now():
    scene = Scene()
    scene.place([Capsule.disc((0.155, 2.5), 0.1)], 0.0, qpos=[1.8, 0.0, 0.0, 0.0, 0.0])
    found = {(c.kind, c.geoms[1]) for c in scene.log.current(scene.data, 0.0)}
    assert ("floor", "floor") in found  # lying down, through the floor
    assert all(c.duration == 0.0 for c in scene.log.current(scene.data, 0.0))
    scene.place([Capsule.disc((0.155, 2.5), 0.1)], 0.0, qpos=np.zeros(5))
    (near,) = scene.log.current(scene.data, 0.5)
    assert (near.kind, near.geoms, near.time) == ("obstacle", ("link3", "obstacle0"), 0.5)
    assert near.depth == pytest.approx(-0.005, abs=1e-9)


def test_clear_forgets_every_event():
    scene = Scene()
    scene.beside_link3(-0.004, 0.0)
    assert scene.log.events()
    scene.log.clear()
    assert scene.log.events() == ()
