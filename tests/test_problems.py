"""Seeded problem sets: reproducible, independent of their size and of each other, as defined."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik.chain import link_lengths
from bezier_ik.scenes import PAPER_JOINTS
from sim.problems import (
    BENCH_SETS,
    bench_sets,
    paper_targets,
    trial_scenes,
    trial_targets,
)

TOTAL = float(link_lengths(PAPER_JOINTS).sum())


def _distances(cases):
    return np.array([math.dist(c.target, c.joints[0]) for c in cases])


def test_sets_are_seeded_and_reproducible():
    a, b, c = bench_sets(3, 10), bench_sets(3, 10), bench_sets(4, 10)
    for name in BENCH_SETS:
        np.testing.assert_array_equal([x.target for x in a[name]], [x.target for x in b[name]])
    assert not np.array_equal([x.target for x in a["random"]], [x.target for x in c["random"]])


def test_a_sets_problems_do_not_depend_on_the_set_size():
    small, big = bench_sets(0, 5), bench_sets(0, 12)
    for name in BENCH_SETS:
        np.testing.assert_array_equal(
            [x.target for x in small[name]], [x.target for x in big[name][:5]]
        )


def test_sets_meet_their_definitions():
    cases = bench_sets(0, 60)
    assert all(len(v) == 60 for v in cases.values())
    assert _distances(cases["random"]).max() <= TOTAL + 1e-12
    assert _distances(cases["near-base"]).max() < 1.5
    d = _distances(cases["near-boundary"])
    assert d.min() >= 0.97 * TOTAL and d.max() <= 0.999 * TOTAL
    assert _distances(cases["unreachable"]).min() > TOTAL
    scenes = cases["obstacles"]
    assert [s.target.tolist() for s in scenes[:2]] == [[2.0, 4.0], [2.0, 4.0]]
    for scene in scenes:
        assert scene.obstacles and scene.link_radius == pytest.approx(0.05)
        for disc in scene.obstacles:  # the tip capsule fits at the target
            assert math.dist(scene.target, disc.a) > disc.radius + scene.link_radius


def test_paper_targets_are_seeded_reachable_and_in_the_test_region():
    a = paper_targets(200, seed=3)
    b = paper_targets(200, seed=3)
    c = paper_targets(200, seed=4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    total = link_lengths(PAPER_JOINTS).sum()
    r = np.hypot(*a.T)
    assert np.all(r < total) and np.all(r >= 0.4 * total - 1e-12)
    assert np.all(a >= 0)


def test_trial_scenes_do_not_depend_on_how_many_targets_were_drawn():
    # The scenes have their own stream: asking for more random targets leaves them unchanged.
    trial_targets(0, 3)
    first = trial_scenes(0, 4)
    trial_targets(0, 300)
    again = trial_scenes(0, 4)
    assert [s.target.tolist() for s in first] == [s.target.tolist() for s in again]
    assert [s.obstacles for s in first] == [s.obstacles for s in again]
    assert not np.allclose(trial_targets(0, 4), [s.target for s in first])


def test_trial_targets_lie_in_the_upper_half_disc_away_from_base_and_rim():
    points = trial_targets(7, 300)
    r = np.hypot(*points.T)
    assert r.min() >= 0.3 - 1e-12 and r.max() <= 0.95 * TOTAL + 1e-12
    angle = np.arctan2(points[:, 1], points[:, 0])
    assert angle.min() >= 0.05 - 1e-12 and angle.max() <= math.pi - 0.05 + 1e-12
    np.testing.assert_array_equal(trial_targets(7, 5), points[:5])
