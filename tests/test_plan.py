"""Joint-space planning: the path checker's clearance and certificate, and plan_path's claims.

Planning runs on a two-link arm (a 2-D joint space): the same code as for the paper's arm,
a few hundred milliseconds per search instead of seconds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import Capsule, Floor, clearance
from bezier_ik.obstacles import segment_distances
from sim.pipeline.params import joint_ranges
from sim.pipeline.plan import PLAN_MARGIN, JointPath, PathChecker, end_margin, plan_path
from sim.pipeline.setpoints import joint_positions

RADIUS = 0.05
FLOOR = Floor(-0.1)
# The straight two-link arm turning its base right by 0.9 rad sweeps link 2 through this disc.
BLOCKER = Capsule.disc((1.5 * math.sin(0.45), 1.5 * math.cos(0.45)), 0.15)
START, GOAL = np.zeros(2), np.array([-0.9, 0.0])


def two_link(obstacles=(BLOCKER, FLOOR), limits=None) -> PathChecker:
    limits = joint_ranges(2) if limits is None else limits
    return PathChecker(np.ones(2), (0.0, 0.0), list(obstacles), RADIUS, limits=limits)


def dense_min(checker: PathChecker, a: np.ndarray, b: np.ndarray, n: int = 1001) -> float:
    return min(checker.clearance(a + s * (b - a)) for s in np.linspace(0.0, 1.0, n))


def self_gap(joints: np.ndarray, radius: float) -> float:
    """Smallest gap between links that do not share a joint, computed independently."""
    p, q = joints[:-1], joints[1:]
    gaps = [
        float(segment_distances(p[i], q[i], p[j], q[j])) - 2.0 * radius
        for i in range(len(p))
        for j in range(i + 2, len(p))
    ]
    return min(gaps, default=math.inf)


def test_checker_positions_are_the_forward_kinematics_of_the_setpoints():
    lengths = np.array([1.0, 0.7, 1.3, 0.5])
    checker = PathChecker(lengths, (0.5, -0.2), [], RADIUS)
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform(-3.0, 3.0, 4)
        np.testing.assert_allclose(
            checker.positions(q), joint_positions(q, lengths, base=(0.5, -0.2)), atol=1e-12
        )


def test_checker_clearance_is_the_solver_librarys_clearance_or_the_self_gap():
    obstacles = [Capsule.disc((1.0, 2.5), 0.2), Capsule((-2.0, 1.0), (-1.0, 2.0), 0.1), FLOOR]
    checker = PathChecker(np.ones(5), (0.0, 0.0), obstacles, RADIUS)
    rng = np.random.default_rng(1)
    kinds = set()
    for _ in range(300):
        q = rng.uniform(-2.9, 2.9, 5)
        joints = joint_positions(q, np.ones(5))
        world, own = clearance(joints, obstacles, RADIUS), self_gap(joints, RADIUS)
        assert checker.clearance(q) == pytest.approx(min(world, own), abs=1e-12)
        kinds.add("self" if own < world else "world")
    assert kinds == {"self", "world"}  # both terms were the smaller one somewhere


def test_links_two_apart_that_overlap_make_the_clearance_negative():
    checker = PathChecker(np.ones(3), (0.0, 0.0), [], RADIUS)
    # A zigzag: link 3 folds back across link 1 (links 1 and 3 share no joint).
    q = np.array([0.0, 2.6, 2.6])
    joints = joint_positions(q, np.ones(3))
    assert self_gap(joints, RADIUS) < 0
    assert checker.clearance(q) == pytest.approx(self_gap(joints, RADIUS), abs=1e-12)
    # Adjacent links always touch at their joint; alone they are no collision.
    assert PathChecker(np.ones(2), (0.0, 0.0), [], RADIUS).clearance(np.array([0.0, 2.9])) > 0


def test_configurations_outside_the_joint_limits_have_no_clearance():
    checker = two_link(obstacles=(), limits=np.array([[-1.0, 1.0], [-0.5, 0.5]]))
    assert checker.clearance(np.array([0.0, 0.0])) == math.inf
    assert checker.clearance(np.array([1.01, 0.0])) == -math.inf
    assert checker.clearance(np.array([0.0, -0.51])) == -math.inf


def test_the_lipschitz_bound_holds_and_is_tight_for_the_straight_arm():
    lengths = np.array([1.0, 0.5, 2.0])
    checker = PathChecker(lengths, (0.0, 0.0), [], RADIUS)
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(200):
        q = rng.uniform(-3.0, 3.0, 3)
        dq = rng.uniform(-1e-3, 1e-3, 3)
        moved = np.abs(np.array(checker.positions(q + dq)) - checker.positions(q))
        worst = max(worst, float(np.hypot(*moved.T).max()) / float(np.abs(dq).max()))
    assert worst <= checker.reach.sum()
    # Every joint turning the same way moves the straight arm's tip by the whole bound.
    dq = np.full(3, 1e-6)
    tip = math.dist(checker.positions(dq)[-1], checker.positions(np.zeros(3))[-1])
    assert tip / 1e-6 == pytest.approx(checker.reach.sum(), rel=1e-4)


def test_a_sweep_through_a_thin_obstacle_is_never_certified():
    thin = Capsule.disc((2.0 * math.sin(0.3), 2.0 * math.cos(0.3)), 0.01)  # on the tip's arc
    checker = two_link(obstacles=(thin,))
    assert dense_min(checker, START, np.array([-0.6, 0.0])) < 0
    assert not checker.certify(START, np.array([-0.6, 0.0]), PLAN_MARGIN)


def test_a_certified_segment_keeps_the_margin_under_dense_sampling():
    rng = np.random.default_rng(3)
    certified = 0
    for _ in range(60):
        discs = [Capsule.disc(rng.uniform([-1.5, 0.3], [1.5, 2.0]), 0.05) for _ in range(3)]
        checker = two_link(obstacles=(*discs, FLOOR))
        a = rng.uniform(-1.5, 1.5, 2)
        b = a + rng.uniform(-1.5, 1.5, 2)
        if checker.certify(a, b, PLAN_MARGIN):
            certified += 1
            assert dense_min(checker, a, b, 501) >= PLAN_MARGIN
    assert certified >= 10


def test_end_margin_is_the_margin_or_half_an_end_clearance_below_it():
    checker = two_link(obstacles=(FLOOR,))
    assert end_margin(checker, START, GOAL, PLAN_MARGIN) == PLAN_MARGIN
    low = np.array([-math.pi / 2 - 0.044, 0.2])  # elbow 0.006 above the floor's clearance
    ends = checker.clearance(low)
    assert 0 < ends < PLAN_MARGIN
    assert end_margin(checker, START, low, PLAN_MARGIN) == pytest.approx(0.5 * ends)


def test_a_free_straight_ramp_is_kept_without_a_search():
    checker = two_link(obstacles=(FLOOR,))
    path = plan_path(START, GOAL, checker)
    assert not path.planned and path.nodes == 0
    np.testing.assert_array_equal(path.waypoints, [START, GOAL])
    assert path.clearance == path.direct_clearance > PLAN_MARGIN


def test_a_free_straight_ramp_is_certified_once_at_half_its_sampled_clearance():
    # Proving the larger floor proves the margin too: the ramp costs one certificate, not two.
    checker = two_link(obstacles=(FLOOR,))
    path = plan_path(START, GOAL, checker)
    assert path.certified == 0.5 * path.direct_clearance > PLAN_MARGIN
    alone = two_link(obstacles=(FLOOR,))
    sampled = alone.sampled(START, GOAL)
    alone.clearance(START), alone.clearance(GOAL)
    assert alone.certify(START, GOAL, 0.5 * sampled)
    assert path.checks == alone.checks


def test_a_straight_ramp_is_never_reported_certified_beyond_what_it_keeps(monkeypatch):
    # An estimate far above the truth: the larger floor fails, the margin is what is proven.
    checker = two_link(obstacles=(FLOOR,))
    truth = dense_min(checker, START, GOAL)
    monkeypatch.setattr(checker, "sampled", lambda a, b: 10.0 * truth)
    path = plan_path(START, GOAL, checker)
    assert path.certified == PLAN_MARGIN < truth


def test_a_configurations_clearance_is_evaluated_once():
    checker = two_link()
    first = checker.clearance(GOAL)
    spent = checker.checks
    assert checker.clearance(GOAL.copy()) == first
    assert checker.checks == spent == 1
    assert first == checker.clearances(GOAL[None] + 0.0)[0]


@pytest.fixture(scope="module")
def planned() -> JointPath:
    return plan_path(START, GOAL, two_link(), margin=PLAN_MARGIN, seed=0)


def test_plan_path_goes_around_the_obstacle_the_straight_ramp_hits(planned):
    checker = two_link()
    assert not checker.certify(START, GOAL, PLAN_MARGIN)
    assert planned.planned and planned.direct_clearance < 0 and planned.nodes > 0
    np.testing.assert_array_equal(planned.waypoints[0], START)
    np.testing.assert_array_equal(planned.waypoints[-1], GOAL)
    assert len(planned.waypoints) > 2
    assert planned.clearance >= PLAN_MARGIN
    for a, b in zip(planned.waypoints, planned.waypoints[1:], strict=False):
        assert checker.certify(a, b, PLAN_MARGIN)
        assert dense_min(checker, a, b, 301) >= planned.certified >= PLAN_MARGIN
    low, high = joint_ranges(2).T
    assert np.all(planned.waypoints >= low) and np.all(planned.waypoints <= high)


def test_plan_path_is_deterministic_for_a_seed(planned):
    again = plan_path(START, GOAL, two_link(), margin=PLAN_MARGIN, seed=0)
    np.testing.assert_array_equal(again.waypoints, planned.waypoints)
    assert again.clearance == planned.clearance and again.nodes == planned.nodes


def test_a_failed_search_returns_the_straight_ramp_with_planned_false():
    # The disc sits on link 1's sweep: no path turns the base past it.
    wall = Capsule.disc((0.7 * math.sin(0.45), 0.7 * math.cos(0.45)), 0.15)
    checker = two_link(obstacles=(wall, FLOOR))
    path = plan_path(START, GOAL, checker, max_nodes=40)
    assert not path.planned
    np.testing.assert_array_equal(path.waypoints, [START, GOAL])
    assert path.clearance == path.direct_clearance < 0


def test_a_colliding_goal_is_not_searched_for():
    inside = Capsule.disc(joint_positions(GOAL, np.ones(2))[-1], 0.1)  # on the goal's tip
    checker = two_link(obstacles=(BLOCKER, inside, FLOOR))
    path = plan_path(START, GOAL, checker)
    assert not path.planned and path.nodes == 0 and path.clearance < 0


def test_joint_path_positions_along_its_arc_length():
    path = JointPath(np.array([[0.0, 0.0], [0.5, 0.0], [0.5, -1.0]]), 0.1, True, -0.1)
    np.testing.assert_allclose(path.knots, [0.0, 0.5, 1.5])
    assert path.length == 1.5
    np.testing.assert_allclose(path.at(0.25), [0.25, 0.0])
    np.testing.assert_allclose(path.at(1.0), [0.5, -0.5])
    np.testing.assert_array_equal(path.at(-1.0), [0.0, 0.0])
    np.testing.assert_array_equal(path.at(9.0), [0.5, -1.0])


def test_tree_nearest_is_the_live_node_nearest_in_the_max_norm_as_the_tree_grows():
    from sim.pipeline.plan import _Trees

    rng = np.random.default_rng(8)
    trees = _Trees(np.zeros(3), np.ones(3))
    for step in range(300):  # past several doublings of the node table
        k = int(rng.integers(2))
        parent = int(rng.integers(len(trees.nodes[k])))
        trees.add(k, rng.uniform(-3, 3, 3), parent)
        if step % 37 == 36:  # cut a live subtree (not the root) out now and then
            alive = [i for i, a in enumerate(trees.alive[k]) if a and i > 0]
            trees.remove(k, alive[int(rng.integers(len(alive)))])
        target = rng.uniform(-3, 3, 3)
        for tree in (0, 1):
            alive = [i for i, a in enumerate(trees.alive[tree]) if a]
            nodes = np.array(trees.nodes[tree])[alive]
            want = alive[int(np.argmin(np.abs(nodes - target).max(axis=1)))]
            assert trees.nearest(tree, target) == want
    assert not all(trees.alive[0]) and not all(trees.alive[1])


def test_a_tree_edge_the_probe_proves_keeps_the_margin_and_one_it_refuses_cannot_be_certified():
    """The search's check of a new edge: a proof is sound under dense sampling and is certify's
    own proof; a refusal is a sample below the margin, so certify refuses the edge too."""
    from sim.pipeline.plan import _probe  # the search's own edge check

    obstacles = [Capsule.disc((1.0, 2.5), 0.25), Capsule((-2.0, 1.0), (-1.0, 2.0), 0.15), FLOOR]
    checker = PathChecker(np.ones(5), (0.0, 0.0), obstacles, RADIUS, limits=joint_ranges(5))
    rng = np.random.default_rng(3)
    seen = {True: 0, False: 0, None: 0}
    for _ in range(400):
        base = rng.uniform(-1.2, 1.2, 5)
        if checker.clearance(base) < PLAN_MARGIN:
            continue
        new = base + rng.uniform(-0.5, 0.5, 5)
        before = checker.checks
        verdict = _probe(checker, base.tolist(), new.tolist(), PLAN_MARGIN)
        sampled = checker.checks - before  # the new end, the midpoint, maybe the quarters
        seen[verdict] += 1
        if verdict is True:
            assert dense_min(checker, base, new, 801) >= PLAN_MARGIN
            # certify's own proof, at most as deep as the probe sampled: no more evaluations
            # than the probe's and the base's.
            fresh = PathChecker(np.ones(5), (0.0, 0.0), obstacles, RADIUS, joint_ranges(5))
            assert fresh.certify(base, new, PLAN_MARGIN)
            assert fresh.checks <= 1 + sampled
        elif verdict is None:
            assert not checker.certify(base, new, PLAN_MARGIN)
    # Every answer was given often: proofs, refusals and edges left to certify later.
    assert min(seen.values()) >= 20, seen


def test_shortcuts_only_try_pairs_of_waypoints_that_would_skip_one():
    """A shortcut between neighbouring waypoints removes nothing: it is never certified (it
    would spend the plan's evaluations on an edge the path already has)."""
    from sim.pipeline.plan import _shortcut

    path = [[0.1 * k, -0.05 * k, 0.02 * k] for k in range(6)]
    tried = []

    class Refusing:  # every shortcut fails, so the path keeps its waypoints
        def certify(self, a, b, margin, budget):
            tried.append((path.index(a), path.index(b)))
            return False

    out = _shortcut(list(path), Refusing(), 0.01, np.random.default_rng(3), 200, 10**6)
    assert out == path
    assert tried and all(j - i >= 2 for i, j in tried)
    assert {(i, j) for i, j in tried} == {(i, j) for i in range(6) for j in range(i + 2, 6)}


def test_a_searched_path_reports_half_its_sampled_clearance_certified_when_that_holds(planned):
    """The searched path's certificate is raised from the margin to half its sampled clearance
    (what covers the servos' tracking error) exactly when every segment certifies it."""
    checker = two_link()
    half = 0.5 * planned.clearance
    segments = list(zip(planned.waypoints, planned.waypoints[1:], strict=False))
    assert half > PLAN_MARGIN and all(checker.certify(a, b, half) for a, b in segments)
    assert planned.certified == half
