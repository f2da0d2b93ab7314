"""Cyclic coordinate descent: convergence, budgets, obstacles measured (contract: elsewhere).

The promises every solver shares are tested once, in test_solver_contract.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import Capsule, Status
from bezier_ik.ccd import ccd
from bezier_ik.chain import forward_kinematics, link_lengths
from bezier_ik.scenes import PAPER_JOINTS, PAPER_TARGETS

LENGTHS = link_lengths(PAPER_JOINTS)


def _self_blocked(result) -> bool:
    """A reaching pose that crosses itself: BLOCKED, with the reason."""
    return (
        result.status is Status.BLOCKED
        and result.self_clearance <= 0.0
        and "self-collision" in result.info["reason"]
    )


@pytest.mark.parametrize("target", PAPER_TARGETS.tolist())
def test_reaches_every_paper_target_within_tol_keeping_links(target):
    result = ccd(PAPER_JOINTS, target)
    assert result.status is Status.REACHED or _self_blocked(result)
    assert math.dist(result.joints[-1], target) <= 1e-6
    np.testing.assert_allclose(link_lengths(result.joints), LENGTHS, atol=1e-12)
    np.testing.assert_array_equal(result.joints[0], PAPER_JOINTS[0])


def test_reaches_seeded_random_reachable_targets_at_tight_tol():
    rng = np.random.default_rng(5)
    for _ in range(40):
        target = forward_kinematics((0, 0), LENGTHS, rng.uniform(-np.pi, np.pi, 5))[-1]
        result = ccd(PAPER_JOINTS, target, tol=1e-10)
        assert result.reached or _self_blocked(result), (target, result.status, result.error)
        assert math.dist(result.joints[-1], target) <= 1e-10
        assert result.link_error <= 1e-12


def test_one_sweep_budget_is_not_converged_not_reached():
    result = ccd(PAPER_JOINTS, (3.0, 2.0), max_iter=1)
    assert result.status is Status.NOT_CONVERGED
    assert result.iterations == 1
    assert result.error > 1e-6


def test_inner_disc_target_is_unreachable_with_best_folded_pose():
    target = np.array([0.5, 0.2])
    result = ccd([(0.0, 0.0), (0.0, 3.0), (0.0, 4.0)], target)
    assert result.status is Status.UNREACHABLE
    assert result.link_error <= 1e-12
    assert result.error == pytest.approx(2.0 - math.hypot(*target), abs=1e-6)


def test_obstacles_are_measured_not_avoided():
    plain = ccd(PAPER_JOINTS, (3.0, 2.0))
    disc = Capsule.disc(0.5 * (plain.joints[2] + plain.joints[3]), 0.1)
    result = ccd(PAPER_JOINTS, (3.0, 2.0), obstacles=[disc], link_radius=0.05)
    np.testing.assert_array_equal(result.joints, plain.joints)
    assert result.clearance < 0
    assert result.status is Status.BLOCKED
