"""The contract every solver in ``SOLVERS`` keeps, one parametrized suite for all of them.

DESIGN's promises: one signature, bad input raises a ``BezierIKError`` that says what was
expected and what was given, statuses are honest (REACHED means tip and links within
tolerance, clearance from obstacles, no two non-adjacent links overlapping), results are
frozen data that own their arrays, the base stays put and link lengths are kept. Figures are
recomputed here from the returned joints by code paths apart from the solvers' own (numpy
segment distances over every link pair, the link-by-obstacle table), so that a solver that
reports a wrong figure fails as surely as one that returns a wrong pose.

``CASES`` names every solver with the settings the suite runs it at; a solver missing from it
(or an entry whose solver is gone) fails the first test instead of being skipped.
"""

from __future__ import annotations

import inspect
import math
import pickle

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import chains, independent_self_gap, limited_chains, within_limits

import bezier_ik
from bezier_ik import SOLVERS, BezierIKError, Capsule, Floor, Status, get_solver
from bezier_ik.chain import forward_kinematics, link_lengths, stretched_pose
from bezier_ik.obstacles import link_clearances
from bezier_ik.paper import _DEFAULT_TOL as PAPER_TOL
from bezier_ik.problem import BASELINE_TOL
from bezier_ik.scenes import PAPER_JOINTS

DESIGNED = (
    "bezier",
    "bezier-paper-linear",
    "bezier-paper-binary",
    "fabrik",
    "ccd",
    "jacobian-transpose",
    "jacobian-pinv",
    "jacobian-dls",
)
"""The names DESIGN.md promises."""

# name: (options the suite passes, relative default tolerance, takes max_iter / min_clearance)
PAPER_SMALL = {"n": 301, "k": 40}  # the paper's rule at reduced n, k: fast, same statuses
CASES = {
    "bezier": ({}, 1e-12, True, True),
    "bezier-paper-linear": (PAPER_SMALL, PAPER_TOL, False, True),
    "bezier-paper-binary": (PAPER_SMALL, PAPER_TOL, False, True),
    "fabrik": ({}, BASELINE_TOL, True, False),
    "fabrik-obstacles": ({}, BASELINE_TOL, True, False),
    "ccd": ({}, BASELINE_TOL, True, False),
    "jacobian-transpose": ({}, BASELINE_TOL, True, False),
    "jacobian-pinv": ({}, BASELINE_TOL, True, False),
    "jacobian-dls": ({}, BASELINE_TOL, True, False),
}
NAMES = list(CASES)
LENGTHS = link_lengths(PAPER_JOINTS)
BENT = forward_kinematics((0.0, 0.0), np.ones(5), [0.3, -0.2, 0.4, 0.1, -0.3])


def run(name: str, joints, target, **kwargs):
    options, *_ = CASES[name]
    return SOLVERS[name](joints, target, **{**options, **kwargs})


def tolerance(name: str, total: float) -> float:
    """The tolerance REACHED is held to when ``tol`` is not given [link units]."""
    return CASES[name][1] * total


# --------------------------------------------------------------------------- registry, signature


def test_every_registered_solver_is_held_to_this_contract_and_none_is_missing():
    assert set(CASES) == set(SOLVERS)
    assert set(DESIGNED) <= set(SOLVERS)


@pytest.mark.parametrize("name", NAMES)
def test_get_solver_returns_the_registered_solver(name):
    assert get_solver(name) is SOLVERS[name]


def test_an_unknown_solver_name_raises_listing_the_valid_ones():
    with pytest.raises(BezierIKError, match="valid solvers: bezier"):
        get_solver("newton")


def test_the_registry_is_read_only():
    with pytest.raises(TypeError):
        SOLVERS["mine"] = SOLVERS["bezier"]  # type: ignore[index]


@pytest.mark.parametrize("name", NAMES)
def test_every_solver_has_the_shared_signature(name):
    params = inspect.signature(SOLVERS[name]).parameters
    joints, target, *rest = params.values()
    assert (joints.name, target.name) == ("joints", "target")
    assert joints.kind is target.kind is inspect.Parameter.POSITIONAL_OR_KEYWORD
    assert params["obstacles"].kind is inspect.Parameter.KEYWORD_ONLY
    assert params["link_radius"].kind is inspect.Parameter.KEYWORD_ONLY
    assert params["link_radius"].default == 0.0
    assert any(p.kind is inspect.Parameter.VAR_KEYWORD for p in rest)


@pytest.mark.parametrize("name", NAMES)
def test_every_solver_takes_joint_limits_and_a_base_angle(name):
    limits = [(-math.pi, math.pi)] * 5
    result = run(name, PAPER_JOINTS, (3.0, 2.0), joint_limits=limits, base_angle=math.pi / 2)
    assert result.status is run(name, PAPER_JOINTS, (3.0, 2.0)).status


@pytest.mark.parametrize("name", NAMES)
def test_the_public_module_exports_every_solver_by_its_function(name):
    assert SOLVERS[name].__name__ in bezier_ik.__all__


# --------------------------------------------------------------------------- bad input

BAD_INPUTS = {
    "joints-shape": ((np.zeros((3, 3)), (1.0, 1.0)), {}),
    "joints-one-row": (([(0.0, 0.0)], (1.0, 1.0)), {}),
    "joints-nan": (([(0.0, 0.0), (math.nan, 1.0)], (1.0, 1.0)), {}),
    "joints-zero-link": (([(0.0, 0.0), (0.0, 1.0), (0.0, 1.0)], (1.0, 1.0)), {}),
    "target-shape": ((PAPER_JOINTS, (1.0, 2.0, 3.0)), {}),
    "target-inf": ((PAPER_JOINTS, (math.inf, 1.0)), {}),
    "obstacle-type": ((PAPER_JOINTS, (3.0, 2.0)), {"obstacles": ["disc"]}),
    "link-radius-negative": ((PAPER_JOINTS, (3.0, 2.0)), {"link_radius": -0.1}),
    "link-radius-nan": ((PAPER_JOINTS, (3.0, 2.0)), {"link_radius": math.nan}),
    "option-unknown": ((PAPER_JOINTS, (3.0, 2.0)), {"tolerance": 1e-3}),
    "option-tol-negative": ((PAPER_JOINTS, (3.0, 2.0)), {"tol": -1.0}),
    "option-tol-text": ((PAPER_JOINTS, (3.0, 2.0)), {"tol": "tight"}),
    "limits-count": ((PAPER_JOINTS, (3.0, 2.0)), {"joint_limits": [(-1.0, 1.0)] * 4}),
    "limits-too-many": ((PAPER_JOINTS, (3.0, 2.0)), {"joint_limits": [(-1.0, 1.0)] * 6}),
    "limits-low-above-high": (
        (PAPER_JOINTS, (3.0, 2.0)),
        {"joint_limits": [(-1.0, 1.0)] * 4 + [(0.5, -0.5)]},
    ),
    "limits-nan": ((PAPER_JOINTS, (3.0, 2.0)), {"joint_limits": [(math.nan, 1.0)] * 5}),
    "limits-beyond-pi": ((PAPER_JOINTS, (3.0, 2.0)), {"joint_limits": [(-4.0, 4.0)] * 5}),
    "limits-not-pairs": ((PAPER_JOINTS, (3.0, 2.0)), {"joint_limits": [1.0] * 5}),
    "limits-not-a-list": ((PAPER_JOINTS, (3.0, 2.0)), {"joint_limits": 1.0}),
    "limits-start-outside": (
        (PAPER_JOINTS, (3.0, 2.0)),
        {"joint_limits": [(0.1, 1.0)] + [(-1.0, 1.0)] * 4},  # the start's angle 0 is below
    ),
    "base-angle-nan": ((PAPER_JOINTS, (3.0, 2.0)), {"base_angle": math.nan}),
    "base-angle-text": ((PAPER_JOINTS, (3.0, 2.0)), {"base_angle": "up"}),
}


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("case", BAD_INPUTS)
def test_bad_input_raises_a_bezier_ik_error_saying_what_was_expected_and_given(name, case):
    args, kwargs = BAD_INPUTS[case]
    with pytest.raises(BezierIKError) as info:
        run(name, *args, **kwargs)
    assert isinstance(info.value, ValueError)
    message = str(info.value)
    assert "expected" in message or "valid options" in message, message
    assert "got" in message or "unknown option" in message, message


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("case", [c for c in BAD_INPUTS if c.startswith(("limits", "base"))])
def test_bad_limits_are_refused_naming_the_option_and_the_joint(name, case):
    args, kwargs = BAD_INPUTS[case]
    with pytest.raises(BezierIKError) as info:
        run(name, *args, **kwargs)
    option = next(iter(kwargs))
    assert info.value.name == option and option in str(info.value)
    if case in ("limits-low-above-high", "limits-start-outside"):
        assert ("joint_limits[4]" if case == "limits-low-above-high" else "joint 0") in str(
            info.value
        )


@pytest.mark.parametrize("name", [n for n in NAMES if CASES[n][2]])
@pytest.mark.parametrize("bad", [0, -1, 2.5, True, "10"])
def test_a_bad_iteration_budget_is_refused_by_name(name, bad):
    with pytest.raises(BezierIKError, match="max_iter"):
        run(name, PAPER_JOINTS, (3.0, 2.0), max_iter=bad)


# --------------------------------------------------------------------------- honest statuses


@st.composite
def scenes(draw):
    """A random chain, a target near or beyond its reach, capsules near its start pose."""
    start = draw(chains(max_links=7))
    lengths = link_lengths(start)
    total = float(lengths.sum())
    phi = draw(st.floats(-math.pi, math.pi))
    radius = draw(st.floats(0.0, 1.2)) * total
    target = start[0] + radius * np.array([math.cos(phi), math.sin(phi)])
    obstacles: list[object] = []
    for _ in range(draw(st.integers(0, 3))):
        # Capsules near the start pose, so that collisions actually happen.
        k = draw(st.integers(0, len(lengths) - 1))
        centre = start[k] + draw(st.floats(0, 1)) * (start[k + 1] - start[k])
        half = draw(st.floats(0.0, 0.5)) * np.array([1.0, draw(st.floats(-1, 1))])
        obstacles.append(Capsule(centre - half, centre + half, draw(st.floats(0.0, 0.3))))
    if draw(st.booleans()):
        obstacles.append(Floor(float(start[0, 1]) - draw(st.floats(0.0, 0.5))))
    link_radius = draw(st.sampled_from([0.0, 0.0, 0.05]))
    min_clearance = draw(st.sampled_from([0.0, 0.0, 0.05]))
    max_iter = draw(st.sampled_from([None, 1, 3, 30]))
    return start, target, obstacles, link_radius, min_clearance, max_iter


def assert_honest(name, result, start, target, obstacles, link_radius, bound):
    """Whatever the status, the pose is a chain on the base; REACHED keeps every promise."""
    joints = result.joints
    lengths = link_lengths(start)
    assert joints.shape == start.shape, name
    assert np.isfinite(joints).all(), name
    np.testing.assert_array_equal(joints[0], start[0], err_msg=name)
    gap = independent_self_gap(joints, link_radius)
    # The reported self-clearance is the measured one (inf below three links).
    assert result.self_clearance == pytest.approx(gap, abs=1e-9), name
    if obstacles:
        assert result.clearance == pytest.approx(
            float(link_clearances(joints, obstacles, link_radius).min()), abs=1e-9
        ), name
    if result.status is Status.BLOCKED:
        assert result.info.get("reason"), (name, "a BLOCKED result says why")
    if result.status is not Status.REACHED:
        return
    tol = tolerance(name, float(lengths.sum()))
    tip = float(np.hypot(*(joints[-1] - target)))
    drift = float(np.max(np.abs(link_lengths(joints) - lengths)))
    assert tip <= tol, (name, tip, tol)
    assert drift <= tol, (name, drift, tol)
    assert gap > 0.0, (name, "REACHED with non-adjacent links overlapping", gap)
    if obstacles:
        clear = float(link_clearances(joints, obstacles, link_radius).min())
        assert clear >= bound - 1e-12, (name, clear, bound)


@pytest.mark.parametrize("name", NAMES)
@given(case=limited_chains(), radius=st.floats(0.0, 1.1), phi=st.floats(-math.pi, math.pi))
def test_reached_means_within_the_joint_limits(name, case, radius, phi):
    start, limits = case
    total = float(link_lengths(start).sum())
    target = start[0] + radius * total * np.array([math.cos(phi), math.sin(phi)])
    result = run(name, start, target, joint_limits=limits.tolist())
    assert_honest(name, result, start, target, (), 0.0, 0.0)
    if result.status is Status.REACHED:
        assert within_limits(result.joints, limits), name


CLAMPED = ("fabrik", "ccd", "jacobian-transpose", "jacobian-pinv", "jacobian-dls")


@pytest.mark.parametrize("name", CLAMPED)
@given(case=limited_chains(), radius=st.floats(0.0, 1.1), phi=st.floats(-math.pi, math.pi))
def test_clamped_baselines_never_leave_the_limits_whatever_the_status(name, case, radius, phi):
    # Clamped CCD and FABRIK and the clamping loop of the Jacobian methods keep every pose
    # they visit within the limits, so even an unreached result is an in-limit pose.
    start, limits = case
    total = float(link_lengths(start).sum())
    target = start[0] + radius * total * np.array([math.cos(phi), math.sin(phi)])
    result = run(name, start, target, joint_limits=limits.tolist(), max_iter=50)
    if result.iterations:  # the stretched pose at or beyond full reach is no iterate
        assert within_limits(result.joints, limits), (name, result.status)


# Measured with scripts/bench_limits.py on 400 targets: +-60 degrees on every joint, clamped
# FABRIK, CCD, transpose and DLS reached all, the pseudo-inverse 92.5 %.
CLAMPED_REACH = {"fabrik": 29, "ccd": 29, "jacobian-transpose": 29, "jacobian-pinv": 24,
                 "jacobian-dls": 29}  # fmt: skip


@pytest.mark.parametrize("name", CLAMPED)
def test_clamped_baselines_converge_on_targets_that_have_an_in_limit_pose(name):
    # A clamp that pushes the wrong way still returns in-limit poses; it stops converging.
    limits = np.radians([[-60.0, 60.0]] * 5)
    rng = np.random.default_rng(12)
    reached = 0
    for angles in rng.uniform(limits[:, 0], limits[:, 1], (30, 5)):
        target = forward_kinematics((0.0, 0.0), LENGTHS, angles)[-1]
        result = run(name, PAPER_JOINTS, target, joint_limits=limits.tolist())
        reached += result.status is Status.REACHED
    assert reached >= CLAMPED_REACH[name]


@pytest.mark.parametrize("name", CLAMPED)
def test_clamped_baselines_measure_limits_from_the_base_angle(name):
    # The arm lying along +x with base_angle 0 has all angles 0: limits near 0 fit it.
    start = forward_kinematics((0.0, 0.0), np.ones(4), np.zeros(4), base_angle=0.0)
    limits = [(-0.1, 0.6)] * 4
    result = run(name, start, (2.5, 1.5), joint_limits=limits, base_angle=0.0, max_iter=200)
    assert within_limits(result.joints, np.array(limits), base_angle=0.0)
    with pytest.raises(BezierIKError, match="start pose"):
        run(name, start, (2.5, 1.5), joint_limits=limits)  # from pi/2 the start is outside


@pytest.mark.parametrize("name", NAMES)
@given(scene=scenes())
def test_reached_means_tip_links_obstacle_clearance_and_no_self_collision(name, scene):
    start, target, obstacles, link_radius, min_clearance, max_iter = scene
    options: dict[str, object] = {}
    if max_iter is not None and CASES[name][2]:
        options["max_iter"] = max_iter
    bound = 0.0
    if min_clearance and CASES[name][3]:
        options["min_clearance"] = bound = min_clearance
    result = run(name, start, target, obstacles=obstacles, link_radius=link_radius, **options)
    assert_honest(name, result, start, target, obstacles, link_radius, bound)


def _random_targets(seed: int, count: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.array(
        [
            forward_kinematics((0, 0), LENGTHS, rng.uniform(-np.pi, np.pi, 5))[-1]
            for _ in range(count)
        ]
    )


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("link_radius", [0.0, 0.05])
def test_a_reaching_pose_that_overlaps_itself_is_blocked_with_the_reason(name, link_radius):
    # Random targets from the paper's arm, no obstacles: the only thing that can stop a
    # reaching pose from being REACHED is self-collision, and then it must say so.
    for target in _random_targets(seed=3, count=25):
        result = run(name, PAPER_JOINTS, target, link_radius=link_radius)
        assert_honest(name, result, PAPER_JOINTS, target, (), link_radius, 0.0)
        tol = tolerance(name, 5.0)
        reaching = result.error <= tol and result.link_error <= tol
        if reaching and independent_self_gap(result.joints, link_radius) <= 0.0:
            assert result.status is Status.BLOCKED
            assert "self-collision" in result.info["reason"]


@pytest.mark.parametrize("name", NAMES)
def test_a_target_beyond_reach_is_unreachable_with_the_arm_stretched_toward_it(name):
    target = np.array([6.0, 8.0])
    result = run(name, PAPER_JOINTS, target)
    assert result.status is Status.UNREACHABLE
    np.testing.assert_allclose(
        result.joints, stretched_pose(np.zeros(2), LENGTHS, target / 10.0), atol=1e-12
    )
    assert result.error == pytest.approx(5.0)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize(
    ("joints", "target"),
    [
        ([(0.0, 0.0), (0.0, 3.0), (0.0, 4.0)], (0.5, 0.2)),  # links 3, 1: tips 2..4 away
        ([(0.0, 0.0), (0.0, 1.0), (0.0, 4.0)], (0.5, 0.5)),  # links 1, 3: a curve still fits
    ],
)
def test_a_target_inside_a_dominant_links_inner_disc_is_unreachable(name, joints, target):
    result = run(name, joints, target)
    assert result.status is Status.UNREACHABLE
    assert result.error >= 2.0 - math.hypot(*target) - 1e-9


@pytest.mark.parametrize("name", NAMES)
def test_a_target_within_two_link_radii_of_the_base_is_never_reached(name):
    # The first link holds the base and the last the tip: closer than two radii they overlap.
    result = run(name, PAPER_JOINTS, (0.06, 0.02), link_radius=0.05)
    assert result.status is not Status.REACHED


@pytest.mark.parametrize("name", NAMES)
def test_a_pose_through_an_obstacle_is_not_reached(name):
    # A wall across the whole workspace below the target: no pose reaches without crossing it.
    wall = Capsule((-6.0, 1.5), (6.0, 1.5), 0.1)
    result = run(name, PAPER_JOINTS, (2.0, 2.0), obstacles=[wall], link_radius=0.05)
    assert result.status is not Status.REACHED
    if result.error <= tolerance(name, 5.0):  # on the target, then through the wall
        assert result.clearance < 0.0 and result.status is Status.BLOCKED


# --------------------------------------------------------------------------- frozen data


@pytest.mark.parametrize("name", NAMES)
def test_results_own_read_only_arrays_and_leave_the_inputs_alone(name):
    start = np.array(BENT)
    target = np.array([3.0, 2.0])
    result = run(name, start, target, obstacles=[Floor(-1.0)])
    np.testing.assert_array_equal(start, BENT)
    np.testing.assert_array_equal(target, (3.0, 2.0))
    assert not np.shares_memory(result.joints, start)
    assert not result.joints.flags.writeable
    with pytest.raises(ValueError):
        result.joints[1, 0] = 9.0
    with pytest.raises(AttributeError):
        result.status = Status.BLOCKED  # type: ignore[misc]
    with pytest.raises(TypeError):
        result.info["extra"] = 1  # type: ignore[index]
    if result.control_points is not None:
        assert not result.control_points.flags.writeable


@pytest.mark.parametrize("name", NAMES)
def test_results_pickle_with_every_field(name):
    result = run(name, BENT, (3.0, 2.0), obstacles=[Floor(-1.0)])
    again = pickle.loads(pickle.dumps(result))
    np.testing.assert_array_equal(again.joints, result.joints)
    for field in ("status", "error", "iterations", "link_error", "clearance", "self_clearance"):
        assert getattr(again, field) == getattr(result, field), field
    assert again.solver == result.solver == name


@pytest.mark.parametrize("name", NAMES)
def test_the_same_input_gives_the_same_result(name):
    a = run(name, BENT, (2.5, 1.0))
    b = run(name, BENT, (2.5, 1.0))
    np.testing.assert_array_equal(a.joints, b.joints)
    assert (a.status, a.iterations) == (b.status, b.iterations)


# --------------------------------------------------------------------------- base and links


@pytest.mark.parametrize("name", NAMES)
@given(
    lengths=st.lists(st.floats(0.2, 2.0), min_size=2, max_size=7),
    angles=st.lists(st.floats(-3.0, 3.0), min_size=7, max_size=7),
)
def test_the_base_stays_put_and_links_keep_their_lengths(name, lengths, angles):
    lengths = np.array(lengths)
    start = forward_kinematics((0.5, -0.25), lengths, np.zeros(len(lengths)))
    target = forward_kinematics((0.5, -0.25), lengths, angles[: len(lengths)])[-1]
    result = run(name, start, target)
    np.testing.assert_array_equal(result.joints[0], start[0])
    drift = np.abs(link_lengths(result.joints) - lengths)
    # Reported honestly: link_error is the measured drift, and exact solvers keep it at
    # rounding (the paper modes place joints on curve samples, so theirs is a sample spacing).
    assert result.link_error == pytest.approx(float(drift.max()), abs=1e-12)
    if not name.startswith("bezier-paper"):
        assert drift.max() <= 1e-9 * lengths.sum()
    if result.status is Status.UNREACHABLE:  # FK rounding can put the tip a hair beyond reach
        assert math.hypot(*(target - start[0])) > lengths.sum() * (1 - 1e-12)
    else:
        tol = tolerance(name, float(lengths.sum()))
        free = independent_self_gap(result.joints, 0.0) > 0.0
        assert result.reached == (result.error <= tol and result.link_error <= tol and free)
