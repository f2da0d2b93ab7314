"""The reach-trials report: ``report.md`` (table and summary), ``trials.csv``, ``trials.json``.

The data is a sequence of :class:`sim.pipeline.result.TrialResult`.
"""

from __future__ import annotations

import math
import platform
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bezier_ik.obstacles import Capsule

from ..pipeline.arm import COLLISION_DEPTH
from ..pipeline.result import OUTCOMES, REACH_TOLERANCE, TrialResult
from ..records import jsonable
from ..studies.paper import PAPER_MEAN_ERROR, PAPER_MEAN_TIME
from .common import fmt, markdown_table, write_csv, write_json

__all__ = ["trial_row", "write"]

_CSV_COLUMNS = (
    "name", "outcome", "target", "obstacles", "solver", "motion", "status", "ik_error",
    "reach_error",
    "settled", "settle_time", "collided", "contacts", "near_misses", "out_of_range", "ik_time",
    "ik_solves", "sim_time", "wall_time", "clearance", "planned", "path_clearance",
)  # fmt: skip
_TABLE_HEADER = (
    "trial", "outcome", "target", "obstacles", "solver", "motion", "IK status", "IK error",
    "reach error",
    "settled", "settle time [s]", "collided", "contacts", "near misses", "path",
    "path clearance", "out of range", "IK time [ms]",
)  # fmt: skip


def trial_row(result: TrialResult) -> dict[str, Any]:
    """One trial's row of ``trials.json``, before :func:`sim.reports.common.jsonable`."""
    return {
        "name": result.name,
        "outcome": result.outcome,
        "target": result.target.tolist(),
        "obstacles": list(result.obstacles),
        "solver": result.solver,
        "motion": result.motion,
        "status": result.status,
        "ik_error": result.ik.error,
        "reach_error": result.reach_error,
        "settled": result.settled,
        "settle_time": result.settle_time,
        "collided": result.collided,
        "contacts": [
            {
                "time": c.time,
                "kind": c.kind,
                "geoms": list(c.geoms),
                "depth": c.depth,
                "duration": c.duration,
            }
            for c in result.contacts
        ],
        "near_misses": len(result.near_misses),
        "out_of_range": list(result.out_of_range),
        "ik_time": result.ik_time,
        "ik_solves": result.ik_solves,
        "sim_time": result.sim_time,
        "wall_time": result.wall_time,
        "clearance": result.ik.clearance,
        "planned": result.planned,
        "path_clearance": result.path_clearance,
        "setpoints": result.setpoints.tolist(),
    }


def _csv_row(row: dict[str, Any]) -> dict[str, Any]:
    return row | {
        "target": " ".join(f"{v:g}" for v in row["target"]),
        "obstacles": len(row["obstacles"]),
        "contacts": len(row["contacts"]),
        "out_of_range": " ".join(str(i) for i in row["out_of_range"]),
    }


def _obstacle_text(obstacles: Sequence[Capsule]) -> str:
    def one(o: Capsule) -> str:
        a = f"({o.a[0]:g}, {o.a[1]:g})"
        return a if o.is_disc else f"{a}-({o.b[0]:g}, {o.b[1]:g})"

    return "; ".join(f"{one(o)} r {o.radius:g}" for o in obstacles) or "-"


def _table_row(r: TrialResult) -> list[str]:
    return [
        r.name or "-",
        r.outcome,
        "(" + ", ".join(f"{v:g}" for v in r.target) + ")",
        _obstacle_text(r.obstacles),
        r.solver,
        r.motion,
        r.status,
        fmt(r.ik.error),
        fmt(r.reach_error),
        "yes" if r.settled else "no",
        fmt(r.settle_time, ".3f"),
        "yes" if r.collided else "no",
        str(len(r.contacts)),
        str(len(r.near_misses)),
        "planned" if r.planned else ("straight" if r.path.size else "-"),
        fmt(r.path_clearance, ".3f"),
        " ".join(map(str, r.out_of_range)) or "-",
        f"{r.ik_time * 1e3:.3f}",
    ]


def _summary(results: Sequence[TrialResult]) -> list[str]:
    ik_times = np.array([r.ik_time / max(r.ik_solves, 1) for r in results])
    ik_errors = np.array([r.ik.error for r in results])
    reach = np.array([r.reach_error for r in results])
    sim_t = sum(r.sim_time for r in results)
    wall_t = sum(r.wall_time for r in results)
    counts = {o: sum(r.outcome == o for r in results) for o in OUTCOMES}
    return [
        "",
        "## Summary",
        "",
        f"- trials: {len(results)}; outcomes: "
        + ", ".join(f"{o} {n}" for o, n in counts.items() if n or o == "success"),
        f"- solver status REACHED: {sum(r.ik.reached for r in results)}; settled: "
        f"{sum(r.settled for r in results)}; collided: {sum(r.collided for r in results)}; "
        f"with out-of-range setpoints: {sum(bool(r.out_of_range) for r in results)}",
        f"- IK time per solve: median {np.median(ik_times):.2e} s, mean "
        f"{ik_times.mean():.2e} s (paper: {PAPER_MEAN_TIME} s average, its own machine)",
        f"- IK error: median {np.median(ik_errors):.2e}, mean {ik_errors.mean():.2e} "
        f"(paper: {PAPER_MEAN_ERROR:.4e} average)",
        f"- MuJoCo reach error: median {np.median(reach):.2e}, max {reach.max():.2e} link units",
        f"- simulated {sim_t:.2f} s in {wall_t:.2f} s of wall time "
        f"(real-time factor {sim_t / wall_t if wall_t > 0 else math.inf:.0f}); "
        f"Python {platform.python_version()}, {platform.machine()}",
    ]


def write(results: Sequence[TrialResult], out_dir: str | Path) -> Path:
    """Write ``report.md`` (table and summary), ``trials.csv`` and ``trials.json``.

    Args:
        results: Trial results.
        out_dir: Output folder, created if missing.

    Returns:
        Path of ``report.md``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = [jsonable(trial_row(r)) for r in results]
    write_json(rows, out / "trials.json")
    write_csv((_csv_row(row) for row in rows), out / "trials.csv", _CSV_COLUMNS)
    lines = [
        "# Reach trials in MuJoCo",
        "",
        "Each trial solves the IK problem, drives the arm's position servos to the solution and "
        "lets MuJoCo say where the tip ended up and what it touched. Outcome is the trial's "
        "verdict: success, or the first thing that failed (no valid pose from the solver, a "
        "setpoint out of the actuator's range, no collision-free path, a collision, no "
        f"settling, or a reach error above {REACH_TOLERANCE:g}). Reach error is the final "
        "tip-target distance measured in the simulation; a collision is a contact deeper than "
        f"{COLLISION_DEPTH:g} link units; settle time counts from the start of the trial. Path: "
        "the joint-space path to the solution, straight or planned around obstacles (when the "
        "straight one collides), with its smallest clearance from the solver library's geometry "
        "(obstacles, floor, the arm itself) [link units].",
        "",
        *markdown_table(_TABLE_HEADER, (_table_row(r) for r in results)),
    ]
    if results:
        lines += _summary(results)
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
