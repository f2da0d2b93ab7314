"""Synthetic trial results with chosen values, for tests of what reads them (outcome, reports).

Imported by name (``from fake_results import trial_result``). No physics: every number is the
one the test asked for, so a report or verdict can be checked value by value.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from bezier_ik.result import IKResult, Status
from bezier_ik.scenes import PAPER_JOINTS
from sim.pipeline.contacts import Contact
from sim.pipeline.result import TrialResult


def ik_result(status: Status = Status.REACHED, error: float = 1e-12, **fields: Any) -> IKResult:
    """An IKResult on the paper's arm (straight up) with the given status and error."""
    return IKResult(joints=np.array(PAPER_JOINTS, dtype=float), status=status, error=error,
                    iterations=1, **fields)  # fmt: skip


def contact(kind: str = "obstacle", depth: float = 0.02, time: float = 0.1) -> Contact:
    """A contact event of link 3 with obstacle 0 (or the floor)."""
    other = "floor" if kind == "floor" else ("link1" if kind == "self" else "obstacle0")
    return Contact(time=time, kind=kind, geoms=("link3", other), depth=depth, duration=0.05)


def trial_result(**overrides: Any) -> TrialResult:
    """A successful trial on the paper's arm, with ``overrides`` replacing its fields.

    ``ik_error=``, ``status=`` and ``ik_clearance=`` set the IK result's fields.
    """
    ik = ik_result(
        status=overrides.pop("status", Status.REACHED),
        error=overrides.pop("ik_error", 1e-12),
        clearance=overrides.pop("ik_clearance", math.inf),
    )
    times = np.array([0.0, 0.1, 0.2, 0.3])
    base = TrialResult(
        name="t",
        target=np.array([3.0, 2.0]),
        obstacles=(),
        start=np.array(PAPER_JOINTS, dtype=float),
        link_radius=0.05,
        solver="fake",
        motion="interpolate",
        ik=ik,
        setpoints=np.zeros(5),
        reach_error=2e-7,
        collided=False,
        contacts=(),
        near_misses=(),
        settled=True,
        settle_time=0.25,
        motion_time=0.2,
        out_of_range=(),
        sim_time=0.3,
        wall_time=0.01,
        ik_time=2e-4,
        ik_solves=1,
        times=times,
        qpos=np.zeros((len(times), 5)),
        ik_frames=(ik,),
        path=np.zeros((2, 5)),
        planned=False,
        path_clearance=0.5,
        path_certified=0.01,
        tracking_error=0.001,
    )
    return dataclasses.replace(base, **overrides)
