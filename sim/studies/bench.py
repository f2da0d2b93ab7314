"""Kinematic benchmark of every solver on the same seeded problem sets (no physics).

Every solver in :data:`bezier_ik.SOLVERS` (and the external baselines mink and ikpy,
:mod:`sim.external`, when they are installed: with the arm model's joint ranges) solves the same
seeded problems on the paper's arm (:func:`sim.problems.bench_sets`), starting from its straight-up
pose. Sections:

- **static sets**: success, errors, times, bends; on every set also how many successful poses
  cross themselves (two non-adjacent links meet) or touch themselves (capsules of radius
  :data:`SELF_RADIUS` overlap);
- **moving target** (:mod:`sim.studies.bench_moving`): radial and circular sweeps on six chains,
  each solve warm-started from the previous pose: worst / p99 / median joint jump per step;
- **in-limit targets** (:mod:`sim.studies.bench_limits`): targets with a pose within the joint
  limits by construction, every solver given the limits;
- **batch** (:mod:`sim.studies.bench_batch`): solves per second of the batch solvers.

Success is measured here, not taken from the solver: tip within :data:`BENCH_TOL`, every link
within it of its length, and, with obstacles, no overlap; for unreachable targets, the honest
``UNREACHABLE`` status with the tip as close as full stretch allows. Solvers run with their
default options. The report is written by :mod:`sim.reports.bench`. This module imports no
MuJoCo (``bezier-ik bench`` stays light); mink and ikpy load it when they run.
"""

from __future__ import annotations

import datetime
import math
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from tqdm import tqdm

import bezier_ik
from bezier_ik.chain import link_lengths, max_link_error, relative_angles
from bezier_ik.obstacles import clearance
from bezier_ik.result import IKResult, Status
from bezier_ik.self_collision import closest_pair

from ..external import EXTERNAL, find, solver_names
from ..problems import BENCH_SET_NOTES, BENCH_SETS, Case, bench_sets
from ..records import machine_info
from .bench_batch import run_batch_bench
from .bench_limits import run_limits_bench
from .bench_moving import frames_of, run_moving_bench

__all__ = ["BENCH_TOL", "FULL_N", "QUICK_N", "SELF_RADIUS", "run_bench"]

BENCH_TOL = 1e-6
"""Tolerance of the success criterion [link units] (tip error and link drift)."""

FULL_N, QUICK_N = 200, 20
"""Problems per static and per in-limit set: full run, ``quick`` run."""

SELF_RADIUS = 0.05
"""Link radius at which a pose *touches* itself [link units]: the harness's links
(:data:`sim.pipeline.params.LINK_RADIUS`), whatever radius the set gives the solver."""


# ---------------------------------------------------------------------------- solvers


def _resolve(names: Sequence[str] | None) -> tuple[dict[str, Callable[..., IKResult]], dict]:
    """The chosen solvers by name, and the external ones skipped (not installed) with why."""
    registry = dict(bezier_ik.SOLVERS)
    skipped: dict[str, str] = {}
    if names is None:
        names = list(solver_names())
    chosen: dict[str, Callable[..., IKResult]] = {}
    for name in names:
        if name in registry:
            chosen[name] = registry[name]
        elif name in EXTERNAL:
            solver, why = find(name)
            if solver is None:
                skipped[name] = why
            else:
                chosen[name] = solver
        else:
            valid = ", ".join(solver_names())
            raise ValueError(f"unknown solver {name!r}; valid solvers: {valid}")
    if not chosen:
        raise ValueError(f"no solver to benchmark (given {list(names)!r})")
    return chosen, skipped


# ---------------------------------------------------------------------------- measuring


def _wrap(angles: np.ndarray) -> np.ndarray:
    return (angles + math.pi) % (2.0 * math.pi) - math.pi


def _measure(case: Case, result: IKResult, seconds: float) -> dict[str, Any]:
    joints = np.asarray(result.joints, dtype=float)
    lengths = link_lengths(case.joints)
    error = math.dist(joints[-1], case.target)
    drift = max_link_error(joints, lengths)
    gap = clearance(joints, case.obstacles, case.link_radius)
    distance = math.dist(case.target, case.joints[0])
    if case.set == "unreachable":
        best = distance - float(lengths.sum())
        ok = result.status is Status.UNREACHABLE and error <= best + BENCH_TOL
    else:
        ok = error <= BENCH_TOL and gap >= 0.0
    ok = ok and drift <= BENCH_TOL
    angles = relative_angles(joints)
    bend = np.abs(angles[1:])
    self_gap = closest_pair(joints.tolist())[0]
    return {
        "success": bool(ok),
        "self_crossing": bool(ok and self_gap == 0.0),
        "self_touching": bool(ok and self_gap < 2.0 * SELF_RADIUS),
        "status": result.status.value,
        "error": error,
        "drift": drift,
        "clearance": gap,
        "time": seconds,
        "iterations": int(result.iterations),
        "bend_max": float(bend.max()) if bend.size else 0.0,
        "bend_std": float(np.std(angles[1:])) if bend.size else 0.0,
        "displacement": float(np.abs(_wrap(angles - relative_angles(case.joints))).max()),
    }


def _call(solver: Callable[..., IKResult], joints: Any, case: Case) -> tuple[Any, float]:
    start = time.perf_counter()
    result = solver(joints, case.target, obstacles=case.obstacles, link_radius=case.link_radius)
    return result, time.perf_counter() - start


def _summary(samples: list[dict[str, Any]], failures: int) -> dict[str, Any]:
    count = len(samples) + failures
    out: dict[str, Any] = {"n": count, "raised": failures}
    if not samples:
        return out | {"success": 0.0}
    col = {k: np.array([s[k] for s in samples], dtype=float) for k in samples[0] if k != "status"}
    statuses: dict[str, int] = {}
    for s in samples:
        statuses[s["status"]] = statuses.get(s["status"], 0) + 1
    deg = math.degrees
    successes = max(1.0, float(col["success"].sum()))
    return out | {
        "success": float(col["success"].sum() / count),
        "self_crossing": float(col["self_crossing"].sum() / successes),
        "self_touching": float(col["self_touching"].sum() / successes),
        "err_median": float(np.median(col["error"])),
        "err_max": float(col["error"].max()),
        "drift_max": float(col["drift"].max()),
        "clearance_min": float(col["clearance"].min()),
        "t_median_ms": 1e3 * float(np.median(col["time"])),
        "t_p95_ms": 1e3 * float(np.percentile(col["time"], 95)),
        "t_max_ms": 1e3 * float(col["time"].max()),
        "iter_median": float(np.median(col["iterations"])),
        "iter_max": int(col["iterations"].max()),
        "bend_max_deg": deg(float(np.median(col["bend_max"]))),
        "bend_std_deg": deg(float(np.median(col["bend_std"]))),
        "displacement_deg": deg(float(np.median(col["displacement"]))),
        "statuses": statuses,
    }


def _machine() -> dict[str, Any]:
    return machine_info(
        bezier_ik=getattr(bezier_ik, "__version__", "?"),
        date=datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    )


def run_bench(
    solvers: Sequence[str] | None = None,
    *,
    n: int | None = None,
    seed: int = 0,
    quick: bool = False,
    progress: bool = True,
    batch: bool | None = None,
    moving: bool = True,
    limits: bool = True,
) -> dict[str, Any]:
    """Run every chosen solver on the same seeded sets and summarise.

    Args:
        solvers: Solver names (from ``bezier_ik.SOLVERS``, or ``"mink"``, ``"ikpy"``);
            ``None`` is all of them, with mink and ikpy when they are installed.
        n: Problems per static and per in-limit set; default 200 (20 with ``quick``).
        seed: Seed of the problem sets and the sweeps.
        quick: Short run: 20 problems per set, the short sweeps of
            :data:`sim.studies.bench_moving.PLANS`, the batch section to 1e4 rows.
        progress: Show a progress bar on stderr.
        batch: Run the batch section (:mod:`sim.studies.bench_batch`); default: when
            ``bezier`` is among the solvers.
        moving: Run the moving-target section (:mod:`sim.studies.bench_moving`).
        limits: Run the in-limit section (:mod:`sim.studies.bench_limits`).

    Returns:
        The report: ``machine``, ``settings``, ``skipped`` (solver -> why), ``errors``
        ((solver, section or set) -> first exception), ``rows`` (one summary per solver and
        static set), ``samples`` (per-problem times and errors for the plots), and per section
        run ``moving``, ``limits`` and ``batch``.

    Raises:
        ValueError: Unknown solver name, or ``n`` < 1.
    """
    chosen, skipped = _resolve(solvers)
    n = (QUICK_N if quick else FULL_N) if n is None else n
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n: expected an integer >= 1 problems per set, got {n!r}")
    cases = bench_sets(seed, n)
    total = len(chosen) * sum(len(c) for c in cases.values())
    total += frames_of(list(chosen), quick, seed) if moving else 0
    total += 2 * n * len(chosen) if limits else 0
    bar = tqdm(total=total, desc="bench", unit="solve", disable=not progress, leave=False)
    errors: dict[str, str] = {}
    report: dict[str, Any] = {"machine": _machine()}
    try:
        rows, samples = _static(chosen, cases, bar, errors)
        if moving:
            report["moving"] = run_moving_bench(
                chosen, quick=quick, seed=seed, tick=bar.update, errors=errors
            )
        if limits:
            report["limits"] = run_limits_bench(
                chosen, n, seed=seed, tol=BENCH_TOL, tick=bar.update, errors=errors
            )
    finally:
        bar.close()
    _add_ratios(rows, list(chosen))
    report |= {
        "settings": {
            "seed": seed,
            "quick": quick,
            "n_per_set": n,
            "tol": BENCH_TOL,
            "self_radius": SELF_RADIUS,
            "arm": "paper arm: 5 unit links, start straight up from (0, 0)",
            "solver_options": "default options (mink and ikpy: within the arm model's joint "
            "ranges, base +-100 deg, others +-170 deg; the library's solvers: no limits; "
            "the in-limit section gives every solver its set's limits)",
            "sets": {k: BENCH_SET_NOTES[k] for k in BENCH_SETS},
            "solvers": list(chosen),
        },
        "skipped": skipped,
        "errors": errors,
        "rows": rows,
        "samples": samples,
    }
    if ("bezier" in chosen) if batch is None else batch:
        note = (lambda text: tqdm.write(f"bench: {text}", file=sys.stderr)) if progress else None
        report["batch"] = run_batch_bench(quick=quick, seed=seed, progress=note)
    return report


def _static(
    chosen: dict[str, Callable[..., IKResult]],
    cases: dict[str, list[Case]],
    bar: Any,
    errors: dict[str, str],
) -> tuple[list[dict[str, Any]], dict[str, dict[str, dict[str, list[float]]]]]:
    """Every solver on every static set: one summary row each, and the samples of the plots."""
    rows: list[dict[str, Any]] = []
    samples: dict[str, dict[str, dict[str, list[float]]]] = {}
    for name, solver in chosen.items():
        samples[name] = {}
        for set_name, items in cases.items():
            measured, raised = [], 0
            for case in items:
                try:
                    result, seconds = _call(solver, case.joints, case)
                    measured.append(_measure(case, result, seconds))
                except Exception as exc:  # noqa: BLE001 (a failing solver is a result)
                    raised += 1
                    errors.setdefault(f"{name} / {set_name}", f"{type(exc).__name__}: {exc}")
                bar.update(1)
            rows.append({"solver": name, "set": set_name} | _summary(measured, raised))
            samples[name][set_name] = {
                "time": [m["time"] for m in measured],
                "error": [m["error"] for m in measured],
            }
    return rows, samples


def _add_ratios(rows: list[dict[str, Any]], names: list[str]) -> None:
    """Median time of each solver relative to the reference solver on the same set."""
    reference = "bezier" if "bezier" in names else names[0]
    ref = {r["set"]: r.get("t_median_ms") for r in rows if r["solver"] == reference}
    for row in rows:
        base = ref.get(row["set"])
        if base and "t_median_ms" in row:
            row["t_ratio"] = row["t_median_ms"] / base
        row["t_reference"] = reference
