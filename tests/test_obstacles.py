"""Obstacles, exact segment distances and the clearance of a pose."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bezier_ik import BezierIKError, Capsule, Floor, InvalidObstacleError, clearance, solve
from bezier_ik.obstacles import (
    ClearanceFunction,
    as_obstacles,
    link_clearances,
    point_segment_distance,
    segment_distances,
)
from bezier_ik.scenes import PAPER_JOINTS

POINTS = st.tuples(st.floats(-3, 3), st.floats(-3, 3))


def _dense(p, q, n=401):
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    return p + np.linspace(0.0, 1.0, n)[:, None] * (q - p)


def _brute(p, q, a, b, n=401) -> float:
    s, t = _dense(p, q, n), _dense(a, b, n)
    return float(np.hypot(*(s[:, None, :] - t[None, :, :]).transpose(2, 0, 1)).min())


# --------------------------------------------------------------------------- Capsule and Floor


def test_capsule_keeps_read_only_copies_of_its_points():
    a = np.array([0.0, 1.0])
    cap = Capsule(a, (2.0, 1.0), 0.5)
    a[0] = 9.0
    assert cap.a.tolist() == [0.0, 1.0]
    assert not cap.a.flags.writeable and not cap.b.flags.writeable
    assert cap.radius == 0.5 and not cap.is_disc


def test_disc_is_a_capsule_with_equal_ends():
    disc = Capsule.disc((1.5, 3.9), 0.1)
    assert disc.is_disc
    assert disc == Capsule((1.5, 3.9), (1.5, 3.9), 0.1)
    assert hash(disc) == hash(Capsule((1.5, 3.9), (1.5, 3.9), 0.1))
    assert disc != Capsule.disc((1.5, 3.9), 0.2)
    assert "radius=0.1" in repr(disc)


@pytest.mark.parametrize(
    ("args", "what"),
    [
        (((0.0, math.nan), (1.0, 1.0), 0.1), "Capsule.a"),
        (((0.0, 0.0), (math.inf, 1.0), 0.1), "Capsule.b"),
        (((0.0, 0.0, 0.0), (1.0, 1.0), 0.1), "Capsule.a"),
        (((0.0,), (1.0, 1.0), 0.1), "Capsule.a"),
        ((((0.0, 0.0), (1.0, 1.0)), (1.0, 1.0), 0.1), "Capsule.a"),
        (("ab", (1.0, 1.0), 0.1), "Capsule.a"),
        (((0.0, 0.0), (1.0, 1.0), -0.1), "Capsule.radius"),
        (((0.0, 0.0), (1.0, 1.0), math.nan), "Capsule.radius"),
        (((0.0, 0.0), (1.0, 1.0), math.inf), "Capsule.radius"),
        (((0.0, 0.0), (1.0, 1.0), "big"), "Capsule.radius"),
        (((0.0, 0.0), (1.0, 1.0), None), "Capsule.radius"),
    ],
)
def test_malformed_capsules_raise_naming_what_was_expected(args, what):
    with pytest.raises(InvalidObstacleError) as info:
        Capsule(*args)
    assert isinstance(info.value, BezierIKError) and isinstance(info.value, ValueError)
    assert what in str(info.value) and "expected" in str(info.value)


@pytest.mark.parametrize("height", [math.nan, math.inf, "low", None])
def test_malformed_floors_raise_an_obstacle_error(height):
    with pytest.raises(InvalidObstacleError, match="Floor.height.*expected"):
        Floor(height)


@pytest.mark.parametrize(
    "obstacles",
    [
        [(1.0, 2.0)],
        [Capsule.disc((0.0, 0.0), 1.0), "disc"],
        [{"a": (0, 0), "b": (1, 1), "radius": 0.1}],
        [None],
        5,
        3.5,
    ],
    ids=["tuple", "string", "dict", "none-item", "int", "float"],
)
def test_non_obstacles_raise_naming_the_expected_types(obstacles):
    with pytest.raises(InvalidObstacleError, match="expected.*Capsule or Floor"):
        as_obstacles(obstacles)
    with pytest.raises(InvalidObstacleError, match="Capsule or Floor"):
        solve(PAPER_JOINTS, (3.0, 2.0), obstacles=obstacles)


@pytest.mark.parametrize("radius", [-0.1, math.nan, math.inf, "thick", None])
def test_bad_link_radius_raises(radius):
    with pytest.raises(InvalidObstacleError, match="link_radius.*expected"):
        solve(PAPER_JOINTS, (3.0, 2.0), link_radius=radius)


def test_as_obstacles_accepts_none_a_single_obstacle_and_iterables():
    disc = Capsule.disc((0.0, 0.0), 1.0)
    assert as_obstacles(None) == ()
    assert as_obstacles(disc) == (disc,)
    assert as_obstacles(Floor()) == (Floor(),)
    assert as_obstacles(iter([disc, Floor(1.0)])) == (disc, Floor(1.0))


# --------------------------------------------------------------------------- distances


@pytest.mark.parametrize(
    ("p", "q", "a", "b", "expected"),
    [
        ((0, 0), (2, 0), (1, -1), (1, 1), 0.0),  # crossing
        ((0, 0), (2, 0), (0, 1), (2, 1), 1.0),  # parallel
        ((0, 0), (2, 0), (3, 0), (5, 0), 1.0),  # collinear, apart
        ((0, 0), (2, 0), (1, 0), (3, 0), 0.0),  # collinear, overlapping
        ((0, 0), (2, 0), (1, 0.5), (1, 3), 0.5),  # T, endpoint above
        ((0, 0), (2, 0), (2, 0), (4, 4), 0.0),  # touching at an end
        ((0, 0), (0, 0), (3, 4), (3, 4), 5.0),  # two points
        ((0, 0), (2, 0), (1, 2), (1, 2), 2.0),  # segment and point
        ((0, 0), (1, 1), (3, 0), (4, -1), math.sqrt(5.0)),  # end (1, 1) to end (3, 0)
    ],
)
def test_segment_distances_on_known_configurations(p, q, a, b, expected):
    args = [np.asarray(v, dtype=float) for v in (p, q, a, b)]
    assert float(segment_distances(*args)) == pytest.approx(expected, abs=1e-15)
    swapped = [args[2], args[3], args[0], args[1]]
    assert float(segment_distances(*swapped)) == pytest.approx(expected, abs=1e-15)


@given(POINTS, POINTS, POINTS, POINTS)
def test_segment_distances_agree_with_dense_sampling(p, q, a, b):
    exact = float(segment_distances(*(np.asarray(v, dtype=float) for v in (p, q, a, b))))
    brute = _brute(p, q, a, b)
    spacing = max(np.hypot(*np.subtract(q, p)), np.hypot(*np.subtract(b, a))) / 400
    assert exact <= brute + 1e-12
    assert brute - exact <= spacing + 1e-12


@given(POINTS, POINTS, POINTS)
def test_point_segment_distance_agrees_with_dense_sampling(p, a, b):
    exact = float(
        point_segment_distance(np.asarray(p, float), np.asarray(a, float), np.asarray(b, float))
    )
    samples = _dense(a, b)
    brute = float(np.hypot(*(samples - np.asarray(p)).T).min())
    assert exact <= brute + 1e-12
    assert brute - exact <= np.hypot(*np.subtract(b, a)) / 400 + 1e-12


def test_segment_distances_broadcast_over_links_and_obstacles():
    p = np.array([[0.0, 0.0], [0.0, 1.0]])[:, None, :]
    q = np.array([[0.0, 1.0], [0.0, 2.0]])[:, None, :]
    a = np.array([[1.0, 0.5], [1.0, 1.5], [-3.0, 0.0]])[None]
    b = a.copy()
    out = segment_distances(p, q, a, b)
    assert out.shape == (2, 3)
    np.testing.assert_allclose(
        out, [[1.0, math.hypot(1, 0.5), 3.0], [math.hypot(1, 0.5), 1.0, math.hypot(3, 1)]]
    )


# --------------------------------------------------------------------------- clearance


def test_clearance_is_infinite_without_obstacles():
    assert math.isinf(clearance(PAPER_JOINTS, ()))
    assert math.isinf(ClearanceFunction((), 0.1)(PAPER_JOINTS))


def test_clearance_subtracts_both_radii_and_is_negative_on_overlap():
    disc = Capsule.disc((1.0, 2.5), 0.25)
    assert clearance(PAPER_JOINTS, [disc]) == pytest.approx(0.75)
    assert clearance(PAPER_JOINTS, [disc], 0.05) == pytest.approx(0.70)
    inside = Capsule((-1.0, 2.5), (1.0, 2.5), 0.1)
    assert clearance(PAPER_JOINTS, [inside], 0.05) == pytest.approx(-0.15)


def test_the_floor_ignores_the_base_but_not_the_other_joints():
    floor = Floor(0.0)
    assert clearance(PAPER_JOINTS, [floor]) == pytest.approx(1.0)
    assert clearance(PAPER_JOINTS, [floor], 0.05) == pytest.approx(0.95)
    hanging = PAPER_JOINTS * [1.0, -1.0]
    assert clearance(hanging, [floor]) == pytest.approx(-5.0)
    assert clearance(PAPER_JOINTS, [Floor(2.5)]) == pytest.approx(-1.5)
    gaps = link_clearances(PAPER_JOINTS, [floor])
    np.testing.assert_allclose(gaps[:, 0], [1.0, 1.0, 2.0, 3.0, 4.0])


def test_link_clearances_is_a_table_of_links_by_obstacles_whose_min_is_the_clearance():
    obstacles = [Capsule.disc((1.0, 2.5), 0.25), Capsule((-2, 0), (-2, 5), 0.5), Floor(-1.0)]
    table = link_clearances(PAPER_JOINTS, obstacles, 0.05)
    assert table.shape == (5, 3)
    assert float(table.min()) == pytest.approx(clearance(PAPER_JOINTS, obstacles, 0.05))
    np.testing.assert_allclose(table[:, 1], 2.0 - 0.5 - 0.05)


@given(
    st.lists(POINTS, min_size=2, max_size=7),
    st.lists(st.tuples(POINTS, POINTS, st.floats(0.0, 0.5)), min_size=1, max_size=5),
    st.floats(0.0, 0.2),
    st.booleans(),
)
def test_clearance_agrees_with_dense_sampling_of_links_and_capsules(joints, caps, radius, floor):
    joints = np.asarray(joints, dtype=float)
    # The floor, when present, is where the base stands (the documented setting).
    floor = float(joints[0, 1]) if floor else None
    capsules = [Capsule(a, b, r) for a, b, r in caps]
    obstacles = [*capsules, *([Floor(floor)] if floor is not None else [])]
    exact = clearance(joints, obstacles, radius)
    table = link_clearances(joints, obstacles, radius)
    assert exact == pytest.approx(float(table.min()), abs=1e-12)
    # Brute force over dense samples of every link and capsule axis.
    brute = math.inf
    spacing = 0.0
    for i in range(len(joints) - 1):
        link = _dense(joints[i], joints[i + 1], 151)
        spacing = max(spacing, float(np.hypot(*(joints[i + 1] - joints[i]))) / 150)
        for cap in capsules:
            axis = _dense(cap.a, cap.b, 151)
            spacing = max(spacing, float(np.hypot(*(cap.b - cap.a))) / 150)
            d = np.hypot(*(link[:, None, :] - axis[None, :, :]).transpose(2, 0, 1)).min()
            brute = min(brute, float(d) - cap.radius - radius)
        if floor is not None:
            # Documented: the first link's floor gap is its far end's (the base stands there).
            lowest = joints[1, 1] if i == 0 else link[:, 1].min()
            brute = min(brute, float(lowest) - radius - floor)
    assert exact <= brute + 1e-12
    assert brute - exact <= spacing + 1e-12


@pytest.mark.parametrize("bad", [object(), (1.0, 2.0), "floor"])
def test_clearance_rejects_items_that_are_not_obstacles(bad):
    # Silently skipping an unknown item would report a collision-free pose that is not.
    with pytest.raises(InvalidObstacleError, match="Capsule or Floor"):
        clearance(PAPER_JOINTS, [Capsule.disc((0.0, 2.5), 0.2), bad])


def test_the_highest_of_several_floors_decides_the_clearance():
    # Everything below either floor is solid, so the higher one is the one that counts.
    low, high = Floor(-1.0), Floor(0.5)
    assert clearance(PAPER_JOINTS, [low, high]) == pytest.approx(0.5)
    assert clearance(PAPER_JOINTS, [high, low]) == pytest.approx(0.5)


def test_clearance_of_a_large_problem_agrees_with_the_link_by_obstacle_table():
    # Many links times many capsules take the vectorised path; it must agree with the table,
    # link radius and floor included.
    rng = np.random.default_rng(7)
    joints = np.cumsum(rng.uniform(-0.3, 0.3, (31, 2)), axis=0)
    capsules = [
        Capsule(c, c + rng.uniform(-0.4, 0.4, 2), float(rng.uniform(0.0, 0.2)))
        for c in rng.uniform(-2.0, 2.0, (12, 2))
    ]
    for obstacles in (capsules, [*capsules, Floor(float(joints[0, 1]) - 3.0)]):
        for radius in (0.0, 0.05):
            table = link_clearances(joints, obstacles, radius)
            assert clearance(joints, obstacles, radius) == pytest.approx(
                float(table.min()), abs=1e-12
            )
            field = ClearanceFunction(obstacles, radius)
            gaps, _ = field.per_obstacle(joints)
            np.testing.assert_allclose(gaps, table[:, : len(capsules)].min(axis=0), atol=1e-12)


@pytest.mark.parametrize(
    ("joints", "radius"),
    [
        ([[0.0, 0.0], [math.nan, 1.0]], 0.0),
        ([0.0, 0.0, 1.0, 1.0], 0.0),
        ([[0.0, 0.0]], 0.0),
        (PAPER_JOINTS, -5.0),
        (PAPER_JOINTS, "x"),
    ],
)
def test_public_clearance_rejects_malformed_poses_and_radii(joints, radius):
    # NaN joints used to read as "no collision", and a negative radius as a larger gap.
    with pytest.raises(BezierIKError, match="expected"):
        clearance(joints, [Capsule.disc((1.0, 1.0), 0.1)], radius)


def test_capsules_beyond_double_precision_squares_are_rejected():
    # Squared distances of 1e200 overflow: such a capsule would read as far away.
    with pytest.raises(InvalidObstacleError, match="within"):
        Capsule((-1e200, 1.05), (1e200, 1.05), 0.1)
