"""The path checker's clearance is the solver library's, in Python floats and in numpy batches.

:class:`sim.pipeline.clearance.PathChecker` computes the exact capsule geometry itself (both
paths skip pairs by a lower bound): here it is held against
:func:`bezier_ik.obstacles.clearance` and :func:`bezier_ik.self_clearance` on seeded random
chains, scenes and configurations, close to contact included.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import Capsule, Floor, clearance, self_clearance
from sim.pipeline.clearance import _SCALAR_BATCH, PathChecker
from sim.pipeline.setpoints import joint_positions

RADIUS = 0.05


def scene(rng: np.random.Generator, links: int, base: np.ndarray) -> list:
    """Discs and capsules over the chain's reach, and a floor just below the base."""
    reach = float(links)
    items: list = [Floor(float(base[1]) - 0.2)]
    for _ in range(int(rng.integers(1, 5))):
        centre = base + rng.uniform(-reach, reach, 2)
        if rng.random() < 0.5:
            items.append(Capsule.disc(centre, rng.uniform(0.05, 0.4)))
        else:
            half = rng.uniform(0.1, 1.0) * rng.normal(size=2)
            items.append(Capsule(centre - half, centre + half, rng.uniform(0.02, 0.3)))
    return items


def reference(q: np.ndarray, lengths: np.ndarray, base: np.ndarray, items: list) -> float:
    joints = joint_positions(q, lengths, base=base)
    return min(clearance(joints, items, RADIUS), self_clearance(joints, RADIUS))


def smallest_kind(q, lengths, base, items) -> str:
    joints = joint_positions(q, lengths, base=base)
    gaps = {
        "self": self_clearance(joints, RADIUS),
        "floor": clearance(joints, [o for o in items if isinstance(o, Floor)], RADIUS),
        "disc": clearance(joints, [o for o in items if getattr(o, "is_disc", False)], RADIUS),
        "capsule": clearance(
            joints, [o for o in items if isinstance(o, Capsule) and not o.is_disc], RADIUS
        ),
    }
    return min(gaps, key=gaps.get)


def cases(seed: int, count: int):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        links = int(rng.integers(2, 7))
        lengths = rng.uniform(0.3, 1.5, links)
        base = rng.uniform(-2.0, 2.0, 2)
        items = scene(rng, links, base)
        q = rng.uniform(-2.9, 2.9, (2 * _SCALAR_BATCH + 3, links))
        yield lengths, base, items, q


@pytest.mark.parametrize("batch", ["one at a time (floats)", "all at once (numpy)"])
def test_checker_clearance_equals_the_solver_librarys_world_and_self_clearance(batch):
    kinds = set()
    for lengths, base, items, q in cases(4, 60):
        checker = PathChecker(lengths, base, items, RADIUS)
        if batch.startswith("one"):
            got = np.concatenate([checker.clearances(row[None]) for row in q])
        else:
            assert len(q) > _SCALAR_BATCH
            got = checker.clearances(q)
        want = [reference(row, lengths, base, items) for row in q]
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
        kinds |= {smallest_kind(row, lengths, base, items) for row in q}
    # Every kind of gap was the smallest somewhere, so each one's code was held to account.
    assert kinds == {"self", "floor", "disc", "capsule"}


def test_both_paths_agree_near_contact_where_the_lower_bounds_are_tight():
    """Configurations whose smallest gap is within 0.05 of zero (where a skip matters most)."""
    rng = np.random.default_rng(5)
    near = 0
    for lengths, base, items, q in cases(6, 80):
        checker = PathChecker(lengths, base, items, RADIUS)
        # A dense fan through each configuration: some of its members graze something.
        fan = q[:1] + np.linspace(-0.6, 0.6, 40)[:, None] * rng.normal(size=q.shape[1])
        scalar = np.array([checker.clearance(row) for row in fan])
        batch = checker.clearances(fan)
        want = [reference(row, lengths, base, items) for row in fan]
        np.testing.assert_allclose(scalar, want, rtol=0, atol=1e-12)
        np.testing.assert_allclose(batch, want, rtol=0, atol=1e-12)
        near += int(np.sum(np.abs(want) < 0.05))
    assert near >= 50


def test_both_paths_count_one_check_per_configuration_and_refuse_configurations_out_of_limits():
    limits = np.array([[-1.0, 1.0], [-0.5, 0.5], [-2.0, 2.0]])
    checker = PathChecker(np.ones(3), (0.0, 0.0), [Floor(-0.1)], RADIUS, limits=limits)
    q = np.zeros((2 * _SCALAR_BATCH, 3))
    q[1, 0], q[3, 1], q[5, 2] = 1.01, -0.51, 2.5
    for rows in (q[:_SCALAR_BATCH], q):
        before = checker.checks
        gaps = checker.clearances(rows)
        assert checker.checks - before == len(rows)
        assert np.all(gaps[[1, 3, 5]] == -math.inf)
        assert np.all(np.isfinite(np.delete(gaps, [1, 3, 5])))


def test_the_clearance_self_gaps_included_changes_no_faster_than_d_along_a_segment():
    """The certificate's constant D = sum_i R_i |b_i - a_i| bounds the slope of every gap.

    A gap between two links changes no faster than one to an obstacle (in the first link's
    frame only the joints between them move the second): sampled slopes stay within D, and
    come close to it, so D is not loose by a factor the certificate could have used instead.
    """
    rng = np.random.default_rng(7)
    worst = {"self": 0.0, "world": 0.0}
    for _ in range(150):
        links = int(rng.integers(3, 7))
        lengths = rng.uniform(0.3, 1.5, links)
        base = np.zeros(2)
        items = scene(rng, links, base)
        for kind, obstacles in (("self", []), ("world", items)):
            checker = PathChecker(lengths, base, obstacles, RADIUS)
            a = rng.uniform(-2.9, 2.9, links)
            b = a + rng.uniform(-0.3, 0.3, links)
            s = np.linspace(0.0, 1.0, 2001)
            gaps = checker.clearances(a + s[:, None] * (b - a))
            finite = np.isfinite(gaps[:-1]) & np.isfinite(gaps[1:])
            slope = np.abs(np.diff(gaps))[finite] / np.diff(s)[finite]
            d = float(checker.reach @ np.abs(b - a))
            assert np.all(slope <= d * (1 + 1e-6) + 1e-9)
            if slope.size:
                worst[kind] = max(worst[kind], float(slope.max()) / d)
    assert worst["self"] > 0.5 and worst["world"] > 0.5


def tip_disc(q0: float, radius: float) -> Capsule:
    """A disc on the tip's arc of the straight two-link arm, at base angle ``q0`` [rad]."""
    return Capsule.disc((-2.0 * math.sin(q0), 2.0 * math.cos(q0)), radius)


@pytest.mark.parametrize(
    ("where", "q0", "radius", "most"),
    [
        ("at the near end", 0.3, 0.1, 1),  # refuted by the first end
        ("at the far end", -0.9, 0.1, 2),  # refuted by the ends
        ("at the segment's midpoint", -0.3, 0.1, 3),  # refuted by the first halving
        ("between samples", -0.336, 0.005, 10),  # refuted by halving toward it
    ],
)
def test_certify_stops_at_the_first_configuration_below_the_floor(where, q0, radius, most):
    checker = PathChecker(np.ones(2), (0.0, 0.0), [tip_disc(q0, radius)], RADIUS)
    a, b = np.array([0.3, 0.0]), np.array([-0.9, 0.0])  # the tip sweeps through the disc
    assert checker.clearance(np.array([q0, 0.0])) < 0
    before = checker.checks
    assert not checker.certify(a, b, 0.01)
    assert checker.checks - before <= most


def test_keeps_stops_at_the_first_configuration_below_the_floor():
    checker = PathChecker(np.ones(2), (0.0, 0.0), [tip_disc(-0.3, 0.1)], RADIUS)
    free, hit = np.zeros(2), np.array([-0.3, 0.0])
    assert checker.keeps([free, free + 0.1], 0.01) and checker.checks == 2
    assert not checker.keeps([free + 0.2, hit, free + 0.3], 0.01)
    assert checker.checks == 4  # the third was never evaluated


def test_certify_evaluates_a_known_end_once_and_decides_the_same():
    checker = PathChecker(np.ones(3), (0.0, 0.0), [tip_disc(-0.3, 0.1), Floor(-0.1)], RADIUS)
    a, b = np.array([0.3, 0.2, -0.1]), np.array([0.9, -0.4, 0.2])
    first = checker.certify(a, b, 0.01)
    spent = checker.checks
    assert spent > 2
    assert checker.certify(a, b, 0.01) == first
    assert checker.checks - spent == spent - 2  # the ends were remembered
    fresh = PathChecker(np.ones(3), (0.0, 0.0), [tip_disc(-0.3, 0.1), Floor(-0.1)], RADIUS)
    assert fresh.keeps([a, b], 0.01)
    assert fresh.certify(a, b, 0.01) == first and fresh.checks == spent


def test_sampled_path_is_the_smallest_clearance_of_every_sample_while_evaluating_fewer():
    """The skipping estimate equals evaluating every sample of every segment, with obstacles
    (where samples are skipped by the Lipschitz bound) and without (one numpy call)."""
    rng = np.random.default_rng(8)
    skipped = 0
    for lengths, base, items, q in cases(9, 60):
        for scene_items in (items, [o for o in items if isinstance(o, Floor)]):
            checker = PathChecker(lengths, base, scene_items, RADIUS, resolution=0.05)
            path = [q[0], q[0] + rng.normal(0.0, 0.8, q.shape[1]), q[1]]
            every = []
            for a, b in zip(path, path[1:], strict=False):
                count = max(2, math.ceil(float(np.abs(b - a).max()) / 0.05) + 1)
                s = np.linspace(0.0, 1.0, count)
                every += [checker.clearance(row) for row in a + s[:, None] * (b - a)]
            before = checker.checks
            got = checker.sampled_path(path)
            assert got == pytest.approx(min(every), abs=1e-12)
            skipped += len(every) - (checker.checks - before)
    assert skipped > 0  # the bound did skip samples (so the test held the skipping to account)


def test_smallest_is_the_same_float_as_the_minimum_of_every_clearance_with_a_floor():
    """:meth:`PathChecker.smallest` measures a self pair only where its bound is under the
    floor's gap; the minimum is still that of :meth:`PathChecker.clearances`, bit for bit, on
    sampled straight segments (what the estimate samples) of chains over floors at every
    depth, the arm's own gap the smallest on some, the floor's on others, some pairs measured
    and some skipped."""
    rng = np.random.default_rng(11)
    kinds, measured, skipped = set(), 0, 0
    for _ in range(150):
        links = int(rng.integers(2, 7))
        lengths, base = rng.uniform(0.3, 1.5, links), rng.uniform(-2.0, 2.0, 2)
        floor = Floor(float(base[1]) - rng.uniform(0.05, 2.0))
        limits = np.tile([-1.5, 1.5], (links, 1)) if rng.random() < 0.2 else None
        checker = PathChecker(lengths, base, [floor], RADIUS, limits=limits)
        q = rng.uniform(-2.9, 2.9, (2, links)) * rng.uniform(0.2, 1.0)
        s = np.linspace(0.0, 1.0, int(rng.integers(_SCALAR_BATCH + 1, 60)))
        rows = q[0] + s[:, None] * (q[1] - q[0])
        want = float(checker.clearances(rows).min())
        before = checker.checks
        got = checker.smallest(rows)
        assert np.float64(got).tobytes() == np.float64(want).tobytes()
        assert checker.checks - before == len(rows)  # every sample counts as evaluated
        if math.isfinite(want):
            joints = checker.positions(rows)
            floor_gap = float(joints[:, 1:, 1].min()) - RADIUS - floor.height
            kinds.add("floor" if want == floor_gap else "self")
            need = int(np.count_nonzero(_pair_bounds(checker, joints) < floor_gap))
            measured += need
            skipped += len(rows) * len(checker._first) - need
        else:
            kinds.add("outside the limits")
    assert kinds == {"floor", "self", "outside the limits"}
    assert measured > 0 and skipped > 0


def _pair_bounds(checker: PathChecker, joints: np.ndarray) -> np.ndarray:
    mid = 0.5 * (joints[:, :-1] + joints[:, 1:])
    apart = mid[:, checker._first] - mid[:, checker._second]
    return np.hypot(apart[..., 0], apart[..., 1]) - checker._pair_slack
