"""A trial's row: what the stream holds for one finished trial, and what the report reads.

A row is flat JSON data: the trial's ``id``, its label and factors, the problem (target as
``target_x``, ``target_y``), the verdict (``outcome``) apart from the solver's ``status``, what
MuJoCo measured, and the timings. A trial that raised has ``outcome`` ``"error"`` and its
``error`` message, with ``None`` for what it never measured. Units are in :data:`UNITS`;
floats are exact (JSON's shortest round-trip form), non-finite ones ``None``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from ..records import jsonable
from .spec import FACTORS, Trial, trial_id

if TYPE_CHECKING:  # the rows of a stream are read without MuJoCo
    from ..pipeline.result import TrialResult

__all__ = [
    "COLUMNS",
    "ERROR",
    "UNITS",
    "TIMINGS",
    "error_row",
    "result_row",
    "trajectory_row",
    "trial_row",
]

ERROR = "error"
"""The outcome of a trial that raised (a bad option, a MuJoCo warning, a solver bug) or whose
worker died twice."""

COLUMNS = (
    "id", "name", *FACTORS, "target_x", "target_y", "obstacles", "link_radius", "outcome",
    "status", "ik_reason", "error", "reach_error", "ik_error", "settled", "settle_time",
    "motion_time", "collided", "contacts", "near_misses", "out_of_range", "path", "path_clearance",
    "path_certified", "tracking_error", "plan_checks", "plan_time", "plan_reason",
    "clearance", "ik_time", "ik_solves", "sim_time", "wall_time", "cpu_time", "setpoints",
)  # fmt: skip
"""Every key of a row, in order."""

TIMINGS = ("wall_time", "cpu_time", "ik_time", "plan_time")
"""The row keys that are measured times: the only ones that differ between two runs of the
same trial (physics and plans are deterministic)."""

UNITS = {
    "target_x": "link units",
    "target_y": "link units",
    "link_radius": "link units",
    "reach_error": "link units",
    "ik_error": "link units",
    "settle_time": "s",
    "motion_time": "s",
    "path_clearance": "link units",
    "path_certified": "link units",
    "tracking_error": "link units",
    "plan_time": "s",
    "clearance": "link units",
    "ik_time": "s",
    "sim_time": "s",
    "wall_time": "s",
    "cpu_time": "s",
    "setpoints": "rad",
}
"""The unit of every row key that has one (contacts: time [s], depth [link units])."""


def _path(result: TrialResult) -> str:
    if result.planned:
        return "planned"
    return "straight" if result.path.size else "-"


def trial_row(result: TrialResult, trial: Trial | None = None) -> dict[str, Any]:
    """A finished trial's row.

    Args:
        result: The trial's result.
        trial: The sweep's trial (id, name, factors); without it the id comes from the
            result's own problem, solver and motion, and the set, options and seed are unknown.
    """
    if trial is None:
        spec = {
            "target": result.target,
            "joints": result.start,
            "obstacles": result.obstacles,
            "link_radius": result.link_radius,
            "solver": result.solver,
            "motion": result.motion,
        }
        factors: Mapping[str, Any] = {
            "solver": result.solver,
            "set": "-",
            "motion": result.motion,
            "options": "-",
            "seed": None,
        }
        tid, name = trial_id(spec, None), result.name
    else:
        tid, name, factors = trial.id, trial.name, trial.factors
    row = {
        "id": tid,
        "name": name,
        **{k: factors[k] for k in FACTORS},
        "target_x": float(result.target[0]),
        "target_y": float(result.target[1]),
        "obstacles": list(result.obstacles),
        "link_radius": result.link_radius,
        "outcome": result.outcome,
        "status": result.status,
        "ik_reason": str(result.ik.info.get("reason", "")),  # why the pose is not REACHED
        "error": None,
        "reach_error": result.reach_error,
        "ik_error": result.ik.error,
        "settled": result.settled,
        "settle_time": result.settle_time,
        "motion_time": result.motion_time,
        "collided": result.collided,
        "contacts": [
            {"time": c.time, "kind": c.kind, "geoms": list(c.geoms), "depth": c.depth,
             "duration": c.duration}
            for c in result.contacts
        ],  # fmt: skip
        "near_misses": len(result.near_misses),
        "out_of_range": list(result.out_of_range),
        "path": _path(result),
        "path_clearance": result.path_clearance,
        "path_certified": result.path_certified,
        "tracking_error": result.tracking_error,
        "plan_checks": result.plan_checks,
        "plan_time": result.plan_time,
        "plan_reason": result.plan_reason,
        "clearance": result.ik.clearance,
        "ik_time": result.ik_time,
        "ik_solves": result.ik_solves,
        "sim_time": result.sim_time,
        "wall_time": result.wall_time,
        "cpu_time": result.cpu_time,
        "setpoints": result.setpoints.tolist(),
    }
    return jsonable(row)


result_row = trial_row


def error_row(trial: Trial, message: str) -> dict[str, Any]:
    """The row of a trial that failed: outcome ``"error"``, ``message``, nothing measured."""
    target = trial.spec["target"]
    row = dict.fromkeys(COLUMNS)
    row.update(
        id=trial.id,
        name=trial.name,
        **{k: trial.factors[k] for k in FACTORS},
        target_x=float(target[0]),
        target_y=float(target[1]),
        obstacles=list(trial.spec.get("obstacles", ())),
        link_radius=trial.spec.get("link_radius"),
        outcome=ERROR,
        error=message,
        contacts=[],
        out_of_range=[],
    )
    return jsonable(row)


def trajectory_row(trial_id_: str, result: TrialResult) -> dict[str, Any]:
    """The recorded trajectory of a trial: ``id``, ``times`` [s], ``qpos`` [rad] per frame."""
    return {"id": trial_id_, "times": result.times.tolist(), "qpos": result.qpos.tolist()}
