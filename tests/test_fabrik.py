"""FABRIK and FABRIK with obstacles: convergence, budgets, obstacle avoidance.

The promises every solver shares are tested once, in test_solver_contract.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import Capsule, Floor, InvalidOptionError, Status
from bezier_ik.chain import forward_kinematics, link_lengths
from bezier_ik.fabrik import fabrik
from bezier_ik.fabrik_obstacles import fabrik_obstacles
from bezier_ik.scenes import PAPER_JOINTS, PAPER_OBSTACLE_SCENES, PAPER_TARGETS

SOLVES = {"fabrik": fabrik, "fabrik-obstacles": fabrik_obstacles}
LENGTHS = link_lengths(PAPER_JOINTS)


def _self_blocked(result) -> bool:
    """A reaching pose that crosses itself: BLOCKED, with the reason."""
    return (
        result.status is Status.BLOCKED
        and result.self_clearance <= 0.0
        and "self-collision" in result.info["reason"]
    )


def _random_targets(seed: int, count: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.array(
        [
            forward_kinematics((0, 0), LENGTHS, rng.uniform(-np.pi, np.pi, 5))[-1]
            for _ in range(count)
        ]
    )


@pytest.mark.parametrize("name", SOLVES)
@pytest.mark.parametrize("target", PAPER_TARGETS.tolist())
def test_reaches_every_paper_target_within_tol_keeping_links(name, target):
    result = SOLVES[name](PAPER_JOINTS, target, tol=1e-6)
    assert result.status is Status.REACHED
    assert result.error <= 1e-6
    assert math.dist(result.joints[-1], target) <= 1e-6
    np.testing.assert_allclose(link_lengths(result.joints), LENGTHS, atol=1e-12)
    np.testing.assert_array_equal(result.joints[0], PAPER_JOINTS[0])


@pytest.mark.parametrize("name", SOLVES)
def test_reaches_seeded_random_reachable_targets_at_tight_tol(name):
    for target in _random_targets(seed=4, count=40):
        result = SOLVES[name](PAPER_JOINTS, target, tol=1e-10)
        assert result.reached or _self_blocked(result), (target, result.status, result.error)
        assert math.dist(result.joints[-1], target) <= 1e-10
        assert result.link_error <= 1e-12


@pytest.mark.parametrize("name", SOLVES)
def test_one_iteration_budget_is_not_converged_not_reached(name):
    result = SOLVES[name](PAPER_JOINTS, (3.0, 2.0), max_iter=1)
    assert result.status is Status.NOT_CONVERGED
    assert not result.reached
    assert result.iterations == 1
    assert result.error > 1e-6


@pytest.mark.parametrize("name", SOLVES)
def test_target_exactly_at_full_reach_is_reached_exactly(name):
    result = SOLVES[name](PAPER_JOINTS, (4.0, 3.0))
    assert result.status is Status.REACHED
    assert result.error < 1e-12


@pytest.mark.parametrize("name", SOLVES)
def test_inner_disc_target_is_unreachable_with_best_folded_pose(name):
    # Links 3 and 1: every tip lies 2..4 from the base, so (0.5, 0.2) is out of reach.
    joints = [(0.0, 0.0), (0.0, 3.0), (0.0, 4.0)]
    target = np.array([0.5, 0.2])
    result = SOLVES[name](joints, target)
    assert result.status is Status.UNREACHABLE
    assert result.link_error <= 1e-12
    assert result.error == pytest.approx(2.0 - math.hypot(*target), abs=1e-6)


def test_plain_fabrik_reports_blocked_when_reached_pose_hits_paper_obstacle():
    scene = PAPER_OBSTACLE_SCENES[0]
    result = fabrik(
        scene.joints, scene.target, obstacles=scene.obstacles, link_radius=scene.link_radius
    )
    assert result.error <= 1e-6
    assert result.clearance < 0
    assert result.status is Status.BLOCKED


@pytest.mark.parametrize("scene", PAPER_OBSTACLE_SCENES, ids=lambda s: s.name)
def test_fabrik_obstacles_clears_paper_obstacles_plain_fabrik_hits(scene):
    kwargs = {"obstacles": scene.obstacles, "link_radius": scene.link_radius}
    assert fabrik(scene.joints, scene.target, **kwargs).clearance < 0
    result = fabrik_obstacles(scene.joints, scene.target, **kwargs)
    assert result.status is Status.REACHED
    assert result.clearance >= 0
    assert result.error <= 1e-6


def test_fabrik_obstacles_clears_disc_planted_on_plain_fabriks_pose():
    target = (3.0, 2.0)
    plain = fabrik(PAPER_JOINTS, target)
    middle = 0.5 * (plain.joints[2] + plain.joints[3])
    disc = Capsule.disc(middle, 0.15)
    assert fabrik(PAPER_JOINTS, target, obstacles=[disc], link_radius=0.05).clearance < 0
    result = fabrik_obstacles(PAPER_JOINTS, target, obstacles=[disc], link_radius=0.05)
    assert result.reached
    assert result.clearance >= 0
    assert result.info["rotations"] > 0


def test_fabrik_obstacles_lifts_links_off_the_floor():
    angle = math.radians(-30.0)
    start = [(k * math.cos(angle), k * math.sin(angle)) for k in range(6)]
    kwargs = {"obstacles": [Floor(0.0)], "link_radius": 0.05}
    assert fabrik(start, (4.0, 0.5), **kwargs).status is Status.BLOCKED
    result = fabrik_obstacles(start, (4.0, 0.5), **kwargs)
    assert result.reached
    assert result.clearance >= 0


def test_fabrik_obstacles_margin_is_checked():
    with pytest.raises(InvalidOptionError, match="margin"):
        fabrik_obstacles(PAPER_JOINTS, (3.0, 2.0), margin=-1.0)


@pytest.mark.parametrize("margin", [0.05, 0.1])
def test_fabrik_obstacles_keeps_the_requested_margin_from_the_planted_disc(margin):
    # The default margin leaves the links just clear (1e-3); a larger one keeps them farther.
    target = (3.0, 2.0)
    plain = fabrik(PAPER_JOINTS, target)
    disc = Capsule.disc(0.5 * (plain.joints[2] + plain.joints[3]), 0.1)
    tight = fabrik_obstacles(PAPER_JOINTS, target, obstacles=[disc], link_radius=0.05)
    wide = fabrik_obstacles(PAPER_JOINTS, target, obstacles=[disc], link_radius=0.05, margin=margin)
    assert tight.reached and wide.reached
    assert tight.clearance < margin <= wide.clearance
