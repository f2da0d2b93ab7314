"""Shared test settings: a deterministic Hypothesis profile, and ``sim`` imported first.

The ``ci`` profile is loaded by default, so that every run draws the same examples;
``HYPOTHESIS_PROFILE=dev`` draws many more. Strategies live in ``strategies.py``. Importing
``sim`` here, before any test module imports ``mujoco``, lets it choose the headless OpenGL
backend (``MUJOCO_GL``), which MuJoCo reads once, at its own import.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

import sim  # noqa: F401

settings.register_profile(
    "ci",
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    print_blob=True,
)
settings.register_profile("dev", max_examples=1000, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture
def tiny_sweeps(monkeypatch):
    """Every plan of the bench's moving-target section shrunk to the paper arm, 2 radial lines
    and 1 circle at step 0.5 (30 frames): enough to list each solver, a fraction of a second."""
    from sim.studies import bench_moving  # noqa: PLC0415

    tiny = bench_moving.SweepPlan(("paper",), 0.5, 2, (0.15,))
    monkeypatch.setattr(bench_moving, "PLANS", dict.fromkeys(bench_moving.PLANS, tiny))
    return tiny
