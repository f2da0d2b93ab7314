"""Every solver in ``SOLVERS`` under one property: a REACHED result is honest.

REACHED promises the tip within the solver's tolerance, every link within it of its length and,
with obstacles, clearance >= ``min_clearance``. The figures are recomputed here from the joints
(tip, link lengths, and the clearance from the link-by-obstacle table, a code path apart from
``IKResult.clearance``), over random chains, reachable and unreachable targets, random capsules
and floors, and small iteration budgets, so that a solver reporting a wrong figure fails too.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import chains

from bezier_ik import SOLVERS, Capsule, Floor, Status
from bezier_ik.chain import forward_kinematics, link_lengths
from bezier_ik.obstacles import link_clearances
from bezier_ik.paper import _DEFAULT_TOL as PAPER_TOL
from bezier_ik.problem import BASELINE_TOL

# Paper modes at reduced n, k: the status rule is the same and the test stays fast.
PAPER_SMALL = {"n": 301, "k": 40}
TAKES_MIN_CLEARANCE = ("bezier", "bezier-paper-linear", "bezier-paper-binary")


def default_tol(name: str, total: float) -> float:
    """The tolerance REACHED is held to when ``tol`` is not given [link units]."""
    if name == "bezier":
        return 1e-12 * total
    if name.startswith("bezier-paper"):
        return PAPER_TOL * total
    default = inspect.signature(SOLVERS[name]).parameters["tol"].default
    return BASELINE_TOL * total if default is None else default


@st.composite
def scenes(draw):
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
    link_radius = draw(st.sampled_from([0.0, 0.05]))
    min_clearance = draw(st.sampled_from([0.0, 0.0, 0.05]))
    max_iter = draw(st.sampled_from([None, 1, 3, 30]))
    return start, target, obstacles, link_radius, min_clearance, max_iter


@given(scenes())
def test_no_solver_reports_reached_unless_tip_links_and_clearance_meet_their_bounds(scene):
    start, target, obstacles, link_radius, min_clearance, max_iter = scene
    lengths = link_lengths(start)
    total = float(lengths.sum())
    for name, solver in SOLVERS.items():
        options: dict[str, object] = {}
        if name.startswith("bezier-paper"):
            options.update(PAPER_SMALL)
        elif max_iter is not None:
            options["max_iter"] = max_iter
        bound = 0.0
        if name in TAKES_MIN_CLEARANCE and min_clearance:
            options["min_clearance"] = bound = min_clearance
        result = solver(start, target, obstacles=obstacles, link_radius=link_radius, **options)
        joints = result.joints
        # Whatever the status: a finite chain of the same shape, on the same base.
        assert joints.shape == start.shape, name
        assert np.isfinite(joints).all(), name
        np.testing.assert_array_equal(joints[0], start[0], err_msg=name)
        if result.status is not Status.REACHED:
            continue
        tol = default_tol(name, total)
        tip = float(np.hypot(*(joints[-1] - target)))
        drift = float(np.max(np.abs(link_lengths(joints) - lengths)))
        assert tip <= tol, (name, tip, tol)
        assert drift <= tol, (name, drift, tol)
        if obstacles:
            gap = float(link_clearances(joints, obstacles, link_radius).min())
            assert gap >= bound - 1e-12, (name, gap, bound)


@pytest.mark.parametrize("name", list(SOLVERS))
def test_every_solver_is_held_to_the_property(name):
    # The property above runs over SOLVERS; a solver whose default tolerance this file does
    # not know would make it vacuous or wrong.
    assert default_tol(name, 1.0) > 0.0


@pytest.mark.parametrize(("name", "options"), [("fabrik", {}), ("ccd", {"max_iter": 300})])
@settings(max_examples=40, deadline=None)
@given(
    lengths=st.lists(st.floats(0.2, 2.0), min_size=2, max_size=7),
    angles=st.lists(st.floats(-3.0, 3.0), min_size=7, max_size=7),
)
def test_baselines_keep_links_and_base_and_reach_exactly_when_within_tol(
    name, options, lengths, angles
):
    lengths = np.array(lengths)
    start = forward_kinematics((0.0, 0.0), lengths, np.zeros(len(lengths)))
    target = forward_kinematics((0.0, 0.0), lengths, angles[: len(lengths)])[-1]
    result = SOLVERS[name](start, target, **options)
    np.testing.assert_allclose(link_lengths(result.joints), lengths, atol=1e-9)
    np.testing.assert_array_equal(result.joints[0], start[0])
    if result.status is Status.UNREACHABLE:  # FK rounding can put the tip a hair beyond reach
        assert math.hypot(*target) > lengths.sum()
    else:
        close = result.error <= BASELINE_TOL * lengths.sum()
        assert result.reached == (close and result.self_clearance > 0.0)
