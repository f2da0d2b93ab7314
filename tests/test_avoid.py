"""Obstacle avoidance in the exact Bezier solver (issue 3): honest, exact, verified clearance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bezier_ik import Capsule, Floor, Status, clearance, self_clearance, solve
from bezier_ik.avoid import ANCHOR_STEP, MAX_SHIFT, SHIFT_STEP
from bezier_ik.chain import forward_kinematics, link_lengths
from bezier_ik.obstacles import point_segment_distance
from bezier_ik.problem import make_problem
from bezier_ik.scenes import PAPER_JOINTS, PAPER_OBSTACLE_SCENES, Scene

REL = 1e-12
SEEDS = range(40)


def _exact(start, target, joints) -> None:
    start = np.asarray(start, dtype=float)
    total = float(link_lengths(start).sum())
    np.testing.assert_array_equal(joints[0], start[0])
    assert np.max(np.abs(link_lengths(joints) - link_lengths(start))) <= REL * total
    assert float(np.hypot(*(np.asarray(joints)[-1] - target))) <= REL * total


def random_scene(seed: int) -> Scene:
    """1-5 capsules (discs and segments, radius 0.05-0.3) around the unobstructed pose.

    The chain is 3-7 links of 0.5-1.5 from a random start; the target is reachable; no capsule
    covers the base or the target (so a collision-free pose may exist, but need not).
    """
    rng = np.random.default_rng(seed)
    m = int(rng.integers(3, 8))
    lengths = rng.uniform(0.5, 1.5, m)
    base = rng.uniform(-2.0, 2.0, 2)
    start = forward_kinematics(base, lengths, rng.uniform(-0.8, 0.8, m))
    total = float(lengths.sum())
    angle = rng.uniform(-math.pi, math.pi)
    target = base + rng.uniform(0.25, 0.95) * total * np.array([math.cos(angle), math.sin(angle)])
    link_radius = float(rng.choice([0.0, 0.05]))
    default = solve(start, target).joints
    obstacles: list[Capsule] = []
    want = int(rng.integers(1, 6))
    while len(obstacles) < want:
        k = int(rng.integers(0, m))
        point = default[k] + rng.uniform(0.2, 0.8) * (default[k + 1] - default[k])
        point = point + rng.uniform(-0.3, 0.3, 2)
        radius = float(rng.uniform(0.05, 0.3))
        if rng.random() < 0.5:
            a = b = point
        else:
            phi = rng.uniform(-math.pi, math.pi)
            half = rng.uniform(0.05, 0.5) * np.array([math.cos(phi), math.sin(phi)])
            a, b = point - half, point + half
        margin = radius + link_radius + 0.05
        if all(point_segment_distance(p, a, b) > margin for p in (base, target)):
            obstacles.append(Capsule(a, b, radius))
    return Scene(f"random-{seed}", start, target, tuple(obstacles), link_radius)


def _solve(scene: Scene, **options):
    return solve(
        scene.joints,
        scene.target,
        obstacles=scene.obstacles,
        link_radius=scene.link_radius,
        **options,
    )


@pytest.fixture(scope="module")
def random_results():
    return {seed: (random_scene(seed), _solve(random_scene(seed))) for seed in SEEDS}


# --------------------------------------------------------------------------- the paper's scenes


@pytest.mark.parametrize("scene", PAPER_OBSTACLE_SCENES, ids=lambda s: s.name)
def test_paper_scenes_are_solved_collision_free_after_the_default_pose_collides(scene):
    default = solve(scene.joints, scene.target)
    assert clearance(default.joints, scene.obstacles, scene.link_radius) < 0.0
    result = _solve(scene)
    assert result.status is Status.REACHED
    assert result.clearance >= 0.0
    assert result.clearance == pytest.approx(
        clearance(result.joints, scene.obstacles, scene.link_radius), abs=1e-15
    )
    _exact(scene.joints, scene.target, result.joints)
    assert result.info["default_free"] is False
    attempts = result.info["attempts"]
    assert len(attempts) >= 1
    np.testing.assert_allclose(attempts[0]["joints"], default.joints, atol=1e-12)
    for attempt in attempts:
        joints = np.asarray(attempt["joints"])
        assert joints.shape == scene.joints.shape
        assert attempt["control_points"] is None or np.shape(attempt["control_points"]) == (3, 2)
        assert isinstance(attempt["clearance"], float)
        assert attempt["clearance"] < 0.0
        assert attempt["clearance"] == pytest.approx(
            clearance(joints, scene.obstacles, scene.link_radius), abs=1e-12
        )
        _exact(scene.joints, scene.target, joints)


def test_paper_scene_a_default_pose_is_the_unobstructed_one_when_search_is_off():
    scene = PAPER_OBSTACLE_SCENES[0]
    result = _solve(scene, search=False)
    assert result.status is Status.BLOCKED
    assert result.clearance < 0
    np.testing.assert_array_equal(result.joints, solve(scene.joints, scene.target).joints)


@pytest.mark.parametrize("scene", PAPER_OBSTACLE_SCENES, ids=lambda s: s.name)
def test_the_chosen_pose_is_the_smallest_free_shift_of_p1(scene):
    result = _solve(scene)
    along = result.info["p1_along"]
    side = result.info["side"]
    shift = abs(along - 0.5)
    assert shift > 0  # the default (no shift) collides
    name = "left" if side > 0 else "right"
    # Every smaller shift, in either direction, collides (or has no quadratic pose).
    for j in range(1, int(round(shift / SHIFT_STEP))):
        for sign in (1.0, -1.0):
            probe = _solve(scene, p1_along=0.5 + sign * j * SHIFT_STEP, side=name, search=False)
            assert probe.status is not Status.REACHED, (j, sign)
    # At the chosen size the other direction is not freer.
    other = _solve(scene, p1_along=0.5 - (along - 0.5), side=name, search=False)
    assert other.status is not Status.REACHED or other.clearance <= result.clearance


@pytest.mark.parametrize("scene", PAPER_OBSTACLE_SCENES, ids=lambda s: s.name)
def test_a_requested_min_clearance_is_met_or_reported_blocked(scene):
    for min_clearance in (0.02, 0.1, 5.0):
        result = _solve(scene, min_clearance=min_clearance)
        if result.status is Status.REACHED:
            assert result.clearance >= min_clearance
        else:
            assert result.status is Status.BLOCKED
            assert result.clearance < min_clearance
    assert _solve(scene, min_clearance=5.0).status is Status.BLOCKED


# --------------------------------------------------------------------------- random scenes


@pytest.mark.parametrize("seed", SEEDS)
def test_random_scenes_are_never_reached_with_negative_clearance(random_results, seed):
    scene, result = random_results[seed]
    assert result.status in (Status.REACHED, Status.BLOCKED)
    measured = clearance(result.joints, scene.obstacles, scene.link_radius)
    assert result.clearance == pytest.approx(measured, abs=1e-15)
    _exact(scene.joints, scene.target, result.joints)  # reached or blocked, the pose is exact
    if result.status is Status.REACHED:
        assert measured >= 0.0
    else:
        assert measured < 0.0


@pytest.mark.parametrize("seed", SEEDS)
def test_blocked_results_carry_the_least_penetrating_pose_found(random_results, seed):
    scene, result = random_results[seed]
    attempts = result.info.get("attempts", ())
    for attempt in attempts:
        assert attempt["clearance"] == pytest.approx(
            clearance(attempt["joints"], scene.obstacles, scene.link_radius), abs=1e-12
        )
    if result.status is Status.BLOCKED:
        assert attempts, "a blocked search records what it tried"
        assert result.clearance >= max(a["clearance"] for a in attempts)
        assert "reason" in result.info


@pytest.mark.parametrize("seed", range(0, 40, 4))
def test_random_scenes_with_a_min_clearance_never_reach_below_it(seed):
    scene = random_scene(seed)
    result = _solve(scene, min_clearance=0.05)
    if result.status is Status.REACHED:
        assert result.clearance >= 0.05
    else:
        assert result.status is Status.BLOCKED and result.clearance < 0.05


def test_random_scenes_exercise_the_search(random_results):
    # The generator is only useful if it produces scenes that need the search and that the
    # search solves; otherwise the properties above would hold vacuously.
    needed = [s for s, (sc, r) in random_results.items() if not r.info.get("default_free", True)]
    solved = [s for s in needed if random_results[s][1].status is Status.REACHED]
    assert len(needed) >= 10
    assert len(solved) >= 5


@pytest.mark.parametrize("seed", range(0, 40, 5))
def test_a_free_default_pose_is_returned_unchanged(seed):
    # The random scenes crowd the default pose (only one of 40 leaves it free), so the same
    # scenes are used with their obstacles moved far away: the default pose is then free.
    scene = random_scene(seed)
    far = tuple(Capsule(c.a + 100.0, c.b + 100.0, c.radius) for c in scene.obstacles)
    scene = Scene(scene.name, scene.joints, scene.target, far, scene.link_radius)
    result = _solve(scene)
    assert result.info["default_free"] is True
    assert result.status is Status.REACHED
    assert result.info["attempts"] == ()
    np.testing.assert_array_equal(result.joints, solve(scene.joints, scene.target).joints)


@pytest.mark.parametrize("seed", range(0, 40, 8))
def test_obstacle_search_is_deterministic(random_results, seed):
    scene, result = random_results[seed]
    again = _solve(scene)
    np.testing.assert_array_equal(result.joints, again.joints)
    assert result.status is again.status and result.iterations == again.iterations


def test_search_work_is_bounded_by_its_documented_candidate_count():
    scene = Scene(
        "walled",
        PAPER_JOINTS,
        np.array([2.0, 2.0]),
        (Capsule((-3.0, 1.5), (3.0, 1.5), 0.1),),  # a wall across the whole workspace
        0.05,
    )
    result = _solve(scene, max_iter=20)
    assert result.status is Status.BLOCKED
    shifts = 2 * int(round(MAX_SHIFT / SHIFT_STEP))
    # Per side: the default or reflected quadratic, every shift, the arc and the fold.
    assert len(result.info["attempts"]) <= 2 * (1 + shifts + 2)


# --------------------------------------------------------------------------- brute-force clearance


def _outline(p, q, spacing):
    n = max(2, int(math.ceil(float(np.hypot(*(q - p))) / spacing)) + 1)
    return p + np.linspace(0.0, 1.0, n)[:, None] * (q - p)


def brute_clearance(joints, capsules, link_radius, spacing=2e-3) -> float:
    """Min distance between densely sampled link and capsule axes, minus the radii."""
    joints = np.asarray(joints, dtype=float)
    links = np.vstack([_outline(joints[i], joints[i + 1], spacing) for i in range(len(joints) - 1)])
    best = math.inf
    for cap in capsules:
        axis = _outline(cap.a, cap.b, spacing)
        d = np.hypot(*(links[:, None, :] - axis[None, :, :]).transpose(2, 0, 1)).min()
        best = min(best, float(d) - cap.radius - link_radius)
    return best


@pytest.mark.parametrize("seed", range(0, 40, 2))
def test_clearance_of_results_agrees_with_dense_sampling(random_results, seed):
    scene, result = random_results[seed]
    spacing = 2e-3
    brute = brute_clearance(result.joints, scene.obstacles, scene.link_radius, spacing)
    # Sampling can only overestimate a distance, by at most one sample spacing.
    assert result.clearance <= brute + 1e-12
    assert brute - result.clearance <= spacing


# --------------------------------------------------------------------------- blocked at once, floor


def test_a_target_inside_an_obstacle_is_blocked_at_once_with_the_reason():
    disc = Capsule.disc((3.0, 2.0), 0.3)
    result = solve(PAPER_JOINTS, (3.0, 2.0), obstacles=[disc])
    assert result.status is Status.BLOCKED
    assert "target" in result.info["reason"]
    assert len(result.info["attempts"]) <= 1
    assert result.iterations <= solve(PAPER_JOINTS, (3.0, 2.0)).iterations


def test_a_base_inside_an_obstacle_is_blocked_at_once_with_the_reason():
    result = solve(PAPER_JOINTS, (3.0, 2.0), obstacles=[Capsule((-0.5, 0.0), (0.5, 0.0), 0.2)])
    assert result.status is Status.BLOCKED
    assert "base" in result.info["reason"]
    assert len(result.info["attempts"]) <= 1


def test_a_target_within_link_radius_of_an_obstacle_is_blocked():
    disc = Capsule.disc((3.0, 2.25), 0.2)  # gap 0.05 to the target, less than the link radius
    result = solve(PAPER_JOINTS, (3.0, 2.0), obstacles=[disc], link_radius=0.1)
    assert result.status is Status.BLOCKED and "target" in result.info["reason"]


BENT_DOWN = forward_kinematics((0.0, 0.0), [1.0] * 5, [-1.2, -0.6, -0.5, -0.3, -0.2])


@pytest.mark.parametrize("target", [(3.0, 1.0), (2.5, 0.2), (4.0, 0.5)])
def test_the_floor_counts_as_an_obstacle(target):
    default = solve(BENT_DOWN, target)
    assert default.joints[1:, 1].min() < 0.0  # the unobstructed pose dips below the floor
    result = solve(BENT_DOWN, target, obstacles=[Floor()])
    assert result.status is Status.REACHED
    assert result.joints[1:, 1].min() >= 0.0
    assert result.clearance == pytest.approx(result.joints[1:, 1].min())
    _exact(BENT_DOWN, target, result.joints)
    blocked = solve(BENT_DOWN, target, obstacles=[Floor()], search=False)
    assert blocked.status is Status.BLOCKED and blocked.clearance < 0


@pytest.mark.parametrize("target", [(0.06, 0.02), (0.0, 0.099)])
def test_a_target_within_two_link_radii_of_the_base_is_blocked_at_once_with_the_reason(target):
    result = solve(PAPER_JOINTS, target, link_radius=0.05)
    assert result.status is Status.BLOCKED
    assert "two link radii" in result.info["reason"]
    assert len(result.info["attempts"]) <= 1


def test_a_target_just_beyond_two_link_radii_is_searched_not_refused():
    result = solve(PAPER_JOINTS, (0.0, 0.15), link_radius=0.05)
    assert "two link radii" not in result.info.get("reason", "")


def test_a_target_below_the_floor_is_blocked():
    result = solve(PAPER_JOINTS, (3.0, -0.5), obstacles=[Floor()])
    assert result.status is Status.BLOCKED
    assert "floor" in result.info["reason"]


def test_obstacles_do_not_change_the_result_of_a_free_default_pose():
    far = Capsule.disc((-4.0, -4.0), 0.2)
    a = solve(PAPER_JOINTS, (3.0, 2.0))
    b = solve(PAPER_JOINTS, (3.0, 2.0), obstacles=[far])
    np.testing.assert_array_equal(a.joints, b.joints)
    assert b.status is Status.REACHED and b.clearance > 0
    assert math.isinf(a.clearance)


def test_attempt_arrays_are_read_only():
    result = _solve(PAPER_OBSTACLE_SCENES[1])
    for attempt in result.info["attempts"]:
        assert not np.asarray(attempt["joints"]).flags.writeable
        if attempt["control_points"] is not None:
            assert not np.asarray(attempt["control_points"]).flags.writeable


def test_obstacle_problems_still_validate_the_radius():
    problem = make_problem(PAPER_JOINTS, (3.0, 2.0), [Floor()], 0.05)
    assert problem.link_radius == 0.05 and isinstance(problem.obstacles[0], Floor)


@pytest.mark.parametrize(("link", "fraction"), [(1, 0.3), (3, 0.3)])
def test_when_both_directions_of_the_deciding_shift_are_free_the_freer_one_wins(link, fraction):
    # A small disc on the default pose of target (4, 0): shifting P1 either way by one step
    # clears it; the documented rule picks the pose with the larger clearance.
    target = (4.0, 0.0)
    default = solve(PAPER_JOINTS, target).joints
    centre = default[link] + fraction * (default[link + 1] - default[link])
    result = solve(PAPER_JOINTS, target, obstacles=[Capsule.disc(centre, 0.02)])
    assert result.status is Status.REACHED
    assert abs(result.info["p1_along"] - 0.5) == pytest.approx(SHIFT_STEP)
    free = [a for a in result.info["attempts"] if a["clearance"] >= 0.0]
    assert free, "the other direction was free too: the rule had a choice to make"
    assert all(a["clearance"] <= result.clearance for a in free)


# --------------------------------------------------------------------------- near the base, floor

HARNESS_FLOOR = Floor(-0.1)  # the harness's floor under the paper's arm, link radius 0.05


def _free_of_floor_and_itself(joints, link_radius=0.05) -> bool:
    joints = np.asarray(joints)
    floor_gap = float(joints[1:, 1].min()) - link_radius - HARNESS_FLOOR.height
    return floor_gap >= 0.0 and self_clearance(joints, link_radius) > 0.0


@pytest.mark.parametrize(
    "target", [(0.0, 0.8), (0.05, 0.5), (0.3, 0.0), (-0.6, -0.02), (0.0, 0.15)]
)
def test_near_base_targets_over_the_floor_are_reached_clear_of_floor_and_itself(target):
    # The arc and the fold through base and target dip under the floor or cross themselves
    # here; the anchored stage stands the first link clear and curls the rest beyond it.
    result = solve(PAPER_JOINTS, target, obstacles=[HARNESS_FLOOR], link_radius=0.05)
    assert result.status is Status.REACHED, result.info.get("reason")
    assert _free_of_floor_and_itself(result.joints)
    _exact(PAPER_JOINTS, target, result.joints)


def test_the_anchored_pose_is_named_and_its_curve_holds_the_rest_of_the_chain():
    result = solve(PAPER_JOINTS, (0.0, 0.8), obstacles=[HARNESS_FLOOR], link_radius=0.05)
    assert result.info["chosen"].startswith("anchored")
    anchor = result.info["anchor"]
    first = result.joints[1] - result.joints[0]
    assert math.atan2(first[1], first[0]) == pytest.approx(anchor["angle"])
    assert result.curve == anchor["curve"] in ("quadratic", "arc", "fold")
    if result.control_points is not None:  # the curve starts at joint 1, not at the base
        np.testing.assert_allclose(result.control_points[0], result.joints[1], atol=1e-12)


def test_seeded_near_base_targets_over_the_floor_are_reached_unless_within_two_radii():
    rng = np.random.default_rng(7)
    reached = 0
    count = 0
    while count < 60:
        target = rng.uniform(-1.0, 1.0, 2)
        if math.hypot(*target) > 1.0 or target[1] - 0.05 <= HARNESS_FLOOR.height:
            continue
        count += 1
        result = solve(PAPER_JOINTS, target, obstacles=[HARNESS_FLOOR], link_radius=0.05)
        if result.status is Status.REACHED:
            reached += 1
            assert _free_of_floor_and_itself(result.joints)
        else:  # honest: only where no pose can exist
            assert result.status is Status.BLOCKED and math.hypot(*target) <= 0.1
    assert reached >= 58


def test_near_base_search_work_is_bounded():
    # A tight ring of discs around the base: nothing fits; every stage runs to its end.
    ring = [
        Capsule.disc((0.9 * math.cos(a), 0.9 * math.sin(a)), 0.2) for a in np.linspace(0, 6.2, 24)
    ]
    result = solve(PAPER_JOINTS, (0.0, 0.5), obstacles=ring, link_radius=0.05)
    assert result.status is Status.BLOCKED
    shifts = 2 * int(round(MAX_SHIFT / SHIFT_STEP))
    directions = int(round(2 * math.pi / ANCHOR_STEP))
    assert result.info["rejected"] <= 2 * (2 + shifts + 2) + 2 * directions


def test_without_the_floor_the_near_base_pose_is_the_unobstructed_arc():
    free = solve(PAPER_JOINTS, (0.0, 0.8))
    assert free.curve == "arc" and free.status is Status.REACHED
    far = solve(PAPER_JOINTS, (0.0, 0.8), obstacles=[Floor(-5.0)], link_radius=0.05)
    assert far.info["default_free"]
    np.testing.assert_array_equal(far.joints, free.joints)
