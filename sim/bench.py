"""Kinematic benchmark of every solver on the same seeded problem sets (no physics).

Every solver in :data:`bezier_ik.SOLVERS` (and ikpy, when it is installed) solves the same
seeded problems on the paper's arm, starting from its straight-up pose:

- ``random``: tips of forward kinematics of uniformly random joint angles (reachable);
- ``near-base``: targets closer than 1.5 to the base (uniform over that disc);
- ``near-boundary``: targets at 0.97-0.999 of full reach;
- ``unreachable``: targets at 1.05-2 times full reach;
- ``obstacles``: the paper's two obstacle scenes, then seeded random discs near the straight
  line from the base to the target (links of radius 0.05);
- ``moving``: the target walks in small steps around a circle through the workspace and
  each solve starts from the previous pose; the largest joint jump per step measures
  temporal coherence.

Success is measured here, not taken from the solver: tip within the stated tolerance, every
link within it of its length, and, with obstacles, no overlap; for unreachable targets, the
honest ``UNREACHABLE`` status with the tip as close as full stretch allows. Solvers run with
their default options. This module imports no MuJoCo (``bezier-ik bench`` stays light).
"""

from __future__ import annotations

import csv
import datetime
import json
import math
import os
import platform
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import bezier_ik
from bezier_ik.chain import forward_kinematics, max_link_error, relative_angles
from bezier_ik.obstacles import Capsule, clearance
from bezier_ik.result import IKResult, Status
from bezier_ik.scenes import PAPER_JOINTS, PAPER_LINK_RADIUS, PAPER_OBSTACLE_SCENES

__all__ = [
    "BENCH_TOL",
    "SETS",
    "Case",
    "format_markdown",
    "make_cases",
    "moving_path",
    "run_bench",
    "write_csv",
    "write_json",
    "write_markdown",
    "write_plots",
]

BENCH_TOL = 1e-6
"""Tolerance of the success criterion [link units] (tip error and link drift)."""

SETS = ("random", "near-base", "near-boundary", "unreachable", "obstacles")
"""The static problem sets, in table order."""

MOVING_CENTER = (0.0, 2.5)
MOVING_RADIUS = 2.0
"""The moving target's circle [link units]: from 0.5 above the base to 0.9 of full reach."""

FULL_N, QUICK_N = 200, 20
FULL_STEPS, QUICK_STEPS = 200, 60

_SET_NOTES = {
    "random": "FK of joint angles uniform in [-pi, pi)",
    "near-base": "distance < 1.5, uniform over the disc",
    "near-boundary": "distance in [0.97 L, 0.999 L]",
    "unreachable": "distance in [1.05 L, 2 L]",
    "obstacles": "paper Fig. 10 scenes + 1-2 random discs (r 0.1-0.25) near the base-target "
    "line, link radius 0.05",
}


@dataclass(frozen=True)
class Case:
    """One benchmark problem: start pose, target, obstacles, link radius."""

    set: str
    joints: np.ndarray
    target: np.ndarray
    obstacles: tuple[Capsule, ...] = ()
    link_radius: float = 0.0


def _polar(distance: np.ndarray, angle: np.ndarray) -> np.ndarray:
    return distance[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])


# Draws are made point by point (one row of two numbers each), so that the first k points of a
# set are the same whatever its size.


def _ring(rng: np.random.Generator, n: int, low: float, high: float) -> np.ndarray:
    """Points with distance uniform in [low, high) and direction uniform."""
    u = rng.uniform(0.0, 1.0, (n, 2))
    return _polar(low + (high - low) * u[:, 0], 2.0 * math.pi * u[:, 1])


def _disc(rng: np.random.Generator, n: int, radius: float) -> np.ndarray:
    """Points uniform over the disc of ``radius`` around the origin."""
    u = rng.uniform(0.0, 1.0, (n, 2))
    return _polar(radius * np.sqrt(u[:, 0]), 2.0 * math.pi * u[:, 1])


def _obstacle_cases(rng: np.random.Generator, n: int, total: float) -> list[Case]:
    cases = [
        Case("obstacles", s.joints, s.target, tuple(s.obstacles), s.link_radius)
        for s in PAPER_OBSTACLE_SCENES[:n]
    ]
    radius = PAPER_LINK_RADIUS
    while len(cases) < n:
        distance = rng.uniform(1.5, 0.95 * total)
        angle = rng.uniform(0.1 * math.pi, 0.9 * math.pi)
        direction = np.array([math.cos(angle), math.sin(angle)])
        target = distance * direction
        normal = np.array([-direction[1], direction[0]])
        discs = []
        for _ in range(int(rng.integers(1, 3))):
            center = rng.uniform(0.3, 0.9) * target + rng.normal(0.0, 0.3) * normal
            discs.append(Capsule.disc(center, rng.uniform(0.1, 0.25)))
        # The tip capsule must fit at the target, and the base must stand clear.
        fits = all(
            math.dist(target, d.a) > d.radius + radius + 0.05
            and math.hypot(*d.a) > d.radius + radius + 0.1
            for d in discs
        )
        if fits:
            cases.append(Case("obstacles", PAPER_JOINTS, target, tuple(discs), radius))
    return cases


def make_cases(seed: int, n: int) -> dict[str, list[Case]]:
    """The static problem sets, ``n`` problems each, reproducible from ``seed``.

    Each set draws from its own stream (seeded by ``seed`` and the set's index), so a set's
    problems do not depend on the others' sizes.
    """
    lengths = np.hypot(*np.diff(PAPER_JOINTS, axis=0).T)
    total = float(lengths.sum())
    base = PAPER_JOINTS[0]
    streams = {name: np.random.default_rng([seed, k]) for k, name in enumerate(SETS)}
    rng = streams["random"]
    random_targets = [
        forward_kinematics(base, lengths, rng.uniform(-math.pi, math.pi, len(lengths)))[-1]
        for _ in range(n)
    ]
    targets = {
        "random": np.array(random_targets),
        "near-base": _disc(streams["near-base"], n, 1.5),
        "near-boundary": _ring(streams["near-boundary"], n, 0.97 * total, 0.999 * total),
        "unreachable": _ring(streams["unreachable"], n, 1.05 * total, 2.0 * total),
    }
    cases = {
        name: [Case(name, PAPER_JOINTS, base + t) for t in points]
        for name, points in targets.items()
    }
    cases["obstacles"] = _obstacle_cases(streams["obstacles"], n, total)
    return cases


def moving_path(steps: int) -> np.ndarray:
    """Targets of the moving-target test: ``steps + 1`` points around the circle (closed)."""
    angle = np.linspace(0.0, 2.0 * math.pi, steps + 1)
    return np.asarray(MOVING_CENTER) + MOVING_RADIUS * np.column_stack(
        [np.cos(angle), np.sin(angle)]
    )


# ---------------------------------------------------------------------------- solvers


def _ikpy_solver() -> tuple[Callable[..., IKResult] | None, str]:
    """An adapter for ikpy's optimiser on the same planar chain, or why there is none."""
    try:
        from ikpy.chain import Chain  # noqa: PLC0415 (optional extra `compare`)
        from ikpy.link import OriginLink, URDFLink  # noqa: PLC0415
    except ImportError:
        return None, "not installed (optional extra: pip install 'bezier-ik[compare]')"
    from bezier_ik.problem import finish, make_problem  # noqa: PLC0415

    def solve(joints: Any, target: Any, *, obstacles: Any = (), link_radius: float = 0.0,
              tol: float = BENCH_TOL) -> IKResult:  # fmt: skip
        problem = make_problem(joints, target, obstacles, link_radius)
        # The paper plane as ikpy's x-y plane, hinges about z, zero angle = straight up (+y).
        offsets = [0.0, *problem.lengths[:-1]]
        links = [OriginLink()]
        for k, offset in enumerate(offsets):
            links.append(
                URDFLink(
                    name=f"joint{k + 1}",
                    origin_translation=[0.0, float(offset), 0.0],
                    origin_orientation=[0.0, 0.0, 0.0],
                    rotation=[0.0, 0.0, 1.0],
                )
            )
        links.append(
            URDFLink(
                name="tip",
                origin_translation=[0.0, float(problem.lengths[-1]), 0.0],
                origin_orientation=[0.0, 0.0, 0.0],
                joint_type="fixed",
            )
        )
        mask = [False] + [True] * problem.n_links + [False]
        chain = Chain(links, active_links_mask=mask)
        start = [0.0, *relative_angles(problem.joints), 0.0]
        goal = [*(problem.target - problem.base), 0.0]
        angles = chain.inverse_kinematics(goal, initial_position=start)
        pose = forward_kinematics(problem.base, problem.lengths, angles[1:-1])
        far = problem.distance > problem.total
        return finish(problem, pose, solver="ikpy", iterations=0, tol=tol, unreachable=far)

    return solve, "installed"


def _resolve(names: Sequence[str] | None) -> tuple[dict[str, Callable[..., IKResult]], dict]:
    registry = dict(bezier_ik.SOLVERS)
    ikpy, ikpy_note = _ikpy_solver()
    skipped: dict[str, str] = {}
    if names is None:
        names = list(registry) + ["ikpy"]
    chosen: dict[str, Callable[..., IKResult]] = {}
    for name in names:
        if name in registry:
            chosen[name] = registry[name]
        elif name == "ikpy":
            if ikpy is None:
                skipped["ikpy"] = ikpy_note
            else:
                chosen["ikpy"] = ikpy
        else:
            valid = ", ".join([*registry, "ikpy"])
            raise ValueError(f"unknown solver {name!r}; valid solvers: {valid}")
    if not chosen:
        raise ValueError(f"no solver to benchmark (given {list(names)!r})")
    return chosen, skipped


# ---------------------------------------------------------------------------- measuring


def _wrap(angles: np.ndarray) -> np.ndarray:
    return (angles + math.pi) % (2.0 * math.pi) - math.pi


def _measure(case: Case, result: IKResult, seconds: float) -> dict[str, Any]:
    joints = np.asarray(result.joints, dtype=float)
    lengths = np.hypot(*np.diff(case.joints, axis=0).T)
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
    return {
        "success": bool(ok),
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
    return out | {
        "success": float(col["success"].sum() / count),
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
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            for line in handle:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "platform": platform.platform(),
        "cpu": cpu,
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "bezier_ik": getattr(bezier_ik, "__version__", "?"),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
    }


def run_bench(
    solvers: Sequence[str] | None = None,
    *,
    n: int | None = None,
    seed: int = 0,
    quick: bool = False,
    out_dir: str | os.PathLike[str] | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Run every chosen solver on the same seeded sets and summarise.

    Args:
        solvers: Solver names (from ``bezier_ik.SOLVERS``, or ``"ikpy"``); ``None`` is all of
            them, with ikpy when it is installed.
        n: Problems per static set; default 200 (20 with ``quick``).
        seed: Seed of the problem sets.
        quick: Short run: 20 problems per set and 60 moving-target steps (200 otherwise).
        out_dir: Where to write ``bench.md``, ``bench.csv``, ``bench.json`` and the PNG plots;
            ``None`` writes nothing.
        progress: Show a progress bar on stderr.

    Returns:
        The report: ``machine``, ``settings``, ``skipped`` (solver -> why), ``errors``
        ((solver, set) -> first exception), ``rows`` (one summary per solver and static set),
        ``coherence`` (one per solver), ``samples`` (per-problem times, errors and jumps for
        the plots) and ``files`` (paths written).

    Raises:
        ValueError: Unknown solver name, or ``n`` < 1.
    """
    chosen, skipped = _resolve(solvers)
    n = (QUICK_N if quick else FULL_N) if n is None else n
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n: expected an integer >= 1 problems per set, got {n!r}")
    steps = QUICK_STEPS if quick else FULL_STEPS
    cases = make_cases(seed, n)
    path = moving_path(steps)
    total = len(chosen) * (sum(len(c) for c in cases.values()) + len(path))
    bar = _progress(total, progress)
    rows: list[dict[str, Any]] = []
    coherence: list[dict[str, Any]] = []
    errors: dict[str, str] = {}
    samples: dict[str, dict[str, dict[str, list[float]]]] = {}
    try:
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
            coh, jumps = _moving(name, solver, path, bar, errors)
            coherence.append(coh)
            samples[name]["moving"] = {"jump": jumps}
    finally:
        bar.close()
    _add_ratios(rows, list(chosen))
    report: dict[str, Any] = {
        "machine": _machine(),
        "settings": {
            "seed": seed,
            "quick": quick,
            "n_per_set": n,
            "tol": BENCH_TOL,
            "arm": "paper arm: 5 unit links, start straight up from (0, 0)",
            "solver_options": "defaults",
            "sets": {k: _SET_NOTES[k] for k in SETS},
            "moving": {
                "center": list(MOVING_CENTER),
                "radius": MOVING_RADIUS,
                "steps": steps,
                "step_length": 2.0 * math.pi * MOVING_RADIUS / steps,
            },
            "solvers": list(chosen),
        },
        "skipped": skipped,
        "errors": errors,
        "rows": rows,
        "coherence": coherence,
        "samples": samples,
        "files": [],
    }
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        files = [write_markdown(report, out / "bench.md"), write_csv(report, out / "bench.csv")]
        plots, note = write_plots(report, out)
        report["plots"] = note
        files += plots
        report["files"] = [str(f) for f in [*files, out / "bench.json"]]
        write_json(report, out / "bench.json")
    return report


def _moving(
    name: str,
    solver: Callable[..., IKResult],
    path: np.ndarray,
    bar: Any,
    errors: dict[str, str],
) -> tuple[dict[str, Any], list[float]]:
    joints = PAPER_JOINTS
    previous = relative_angles(joints)
    jumps: list[float] = []
    times: list[float] = []
    reached = 0
    for k, target in enumerate(path):
        case = Case("moving", joints, target)
        try:
            result, seconds = _call(solver, joints, case)
        except Exception as exc:  # noqa: BLE001 (a failing solver is a result)
            errors.setdefault(f"{name} / moving", f"{type(exc).__name__}: {exc}")
            bar.update(len(path) - k)
            break
        joints = np.array(result.joints, dtype=float)
        angles = relative_angles(joints)
        if k:  # the first solve moves from the start pose; coherence starts after it
            jumps.append(float(np.abs(_wrap(angles - previous)).max()))
            times.append(seconds)
            reached += math.dist(joints[-1], target) <= BENCH_TOL
        previous = angles
        bar.update(1)
    steps = len(path) - 1
    row: dict[str, Any] = {"solver": name, "steps": steps, "success": reached / steps}
    if jumps:
        deg = np.degrees(jumps)
        row |= {
            "jump_max_deg": float(deg.max()),
            "jump_p95_deg": float(np.percentile(deg, 95)),
            "jump_median_deg": float(np.median(deg)),
            "t_median_ms": 1e3 * float(np.median(times)),
        }
    return row, [math.degrees(j) for j in jumps]


def _add_ratios(rows: list[dict[str, Any]], names: list[str]) -> None:
    """Median time of each solver relative to the reference solver on the same set."""
    reference = "bezier" if "bezier" in names else names[0]
    ref = {r["set"]: r.get("t_median_ms") for r in rows if r["solver"] == reference}
    for row in rows:
        base = ref.get(row["set"])
        if base and "t_median_ms" in row:
            row["t_ratio"] = row["t_median_ms"] / base
        row["t_reference"] = reference


class _NoBar:
    def update(self, _: int) -> None:
        pass

    def close(self) -> None:
        pass


def _progress(total: int, enabled: bool) -> Any:
    if not enabled:
        return _NoBar()
    try:
        from tqdm import tqdm  # noqa: PLC0415 (a dependency, but the bench runs without it)
    except ImportError:
        return _NoBar()
    return tqdm(total=total, desc="bench", unit="solve", file=sys.stderr, leave=False)


# ---------------------------------------------------------------------------- output


def _g(value: Any, digits: int = 2) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        if value == 0.0:
            return "0"
        if abs(value) < 1e-3 or abs(value) >= 1e5:
            return f"{value:.{digits}e}"
        return f"{value:.{digits + 1}g}"
    return str(value)


def format_markdown(report: Mapping[str, Any]) -> str:
    """The report as a markdown document: machine, settings, one table per test."""
    m, s = report["machine"], report["settings"]
    mov = s["moving"]
    lines = [
        "# bezier-ik bench: kinematic comparison",
        "",
        f"Machine: {m['platform']}; CPU: {m['cpu']} ({m['cpu_count']} logical cores); "
        f"Python {m['python']}; numpy {m['numpy']}; bezier-ik {m['bezier_ik']}; {m['date']}.",
        "",
        f"Settings: seed {s['seed']}, {s['n_per_set']} problems per set"
        f"{' (--quick)' if s['quick'] else ''}; {s['arm']}; solvers at default options. "
        f"Success: tip within {s['tol']:g} of the target, every link within {s['tol']:g} of "
        "its length, no overlap with obstacles; for unreachable targets the status "
        "UNREACHABLE with the tip as close as full stretch allows. Times are wall-clock per "
        "call (validation included); t/ref is the median time over the reference solver's "
        f"(`{report['rows'][0].get('t_reference', '-') if report['rows'] else '-'}`) on the "
        "same set, this run. Angles: bend = relative angles of joints 2..n (joint 1 turns "
        "the whole arm); displacement = largest joint change from the start pose; medians "
        "over the set.",
        "",
        "Sets: " + "; ".join(f"`{k}`: {v}" for k, v in s["sets"].items()) + ".",
    ]
    for name, why in report["skipped"].items():
        lines += ["", f"Skipped: `{name}`: {why}."]
    head = (
        "| solver | set | n | success | err med | err max | drift max | t med [ms] | "
        "t p95 [ms] | t max [ms] | t/ref | iter med | iter max | bend max [deg] | "
        "bend std [deg] | displ. [deg] | statuses |"
    )
    lines += ["", "## Static targets", "", head, "|" + "---|" * (head.count("|") - 1)]
    for r in report["rows"]:
        statuses = ", ".join(f"{k} {v}" for k, v in sorted(r.get("statuses", {}).items()))
        if r.get("raised"):
            statuses += f"{', ' if statuses else ''}raised {r['raised']}"
        lines.append(
            "| "
            + " | ".join(
                [
                    r["solver"],
                    r["set"],
                    str(r["n"]),
                    f"{100 * r['success']:.0f} %",
                    *(_g(r.get(k)) for k in ("err_median", "err_max", "drift_max")),
                    *(_g(r.get(k)) for k in ("t_median_ms", "t_p95_ms", "t_max_ms", "t_ratio")),
                    _g(r.get("iter_median")),
                    _g(r.get("iter_max")),
                    *(_g(r.get(k)) for k in ("bend_max_deg", "bend_std_deg", "displacement_deg")),
                    statuses,
                ]
            )
            + " |"
        )
    lines += [
        "",
        "## Moving target (temporal coherence)",
        "",
        f"The target walks {mov['steps']} steps of {mov['step_length']:.3f} around the circle "
        f"centre {tuple(mov['center'])}, radius {mov['radius']}; each solve starts from the "
        "previous pose. Jump = largest relative-joint change in one step.",
        "",
        "| solver | steps | success | jump max [deg] | jump p95 [deg] | jump med [deg] | "
        "t med [ms] |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in report["coherence"]:
        lines.append(
            f"| {r['solver']} | {r['steps']} | {100 * r['success']:.0f} % | "
            + " | ".join(
                _g(r.get(k))
                for k in ("jump_max_deg", "jump_p95_deg", "jump_median_deg", "t_median_ms")
            )
            + " |"
        )
    if report["errors"]:
        lines += ["", "## Solver errors (first per solver and set)", ""]
        lines += [f"- `{k}`: {v}" for k, v in report["errors"].items()]
    if report.get("plots"):
        lines += ["", f"Plots: {report['plots']}"]
    return "\n".join(lines) + "\n"


def write_markdown(report: Mapping[str, Any], path: str | os.PathLike[str]) -> Path:
    """Write :func:`format_markdown` to ``path``."""
    path = Path(path)
    path.write_text(format_markdown(report), encoding="utf-8")
    return path


def write_csv(report: Mapping[str, Any], path: str | os.PathLike[str]) -> Path:
    """One CSV row per solver and set; the moving-target rows have ``set`` = ``moving``."""
    rows = [dict(r) for r in report["rows"]]
    for r in rows:
        r["statuses"] = ";".join(f"{k}={v}" for k, v in sorted(r.get("statuses", {}).items()))
    rows += [{"set": "moving", **r} for r in report["coherence"]]
    fields: list[str] = []
    for r in rows:
        fields += [k for k in r if k not in fields]
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    return path


def write_json(report: Mapping[str, Any], path: str | os.PathLike[str]) -> Path:
    """The whole report (samples included) as JSON; non-finite numbers become null."""

    def clean(value: Any) -> Any:
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, Mapping):
            return {str(k): clean(v) for k, v in value.items()}
        if isinstance(value, list | tuple):
            return [clean(v) for v in value]
        return value

    path = Path(path)
    path.write_text(json.dumps(clean(report), indent=1), encoding="utf-8")
    return path


def write_plots(report: Mapping[str, Any], out_dir: str | os.PathLike[str]) -> tuple[list, str]:
    """PNG plots: time distribution, tip error, coherence; skipped without matplotlib.

    Returns:
        ``(paths written, one-line note)``.
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415
        from matplotlib.figure import Figure  # noqa: PLC0415
    except ImportError:
        note = "skipped: matplotlib is not installed (optional extra: bezier-ik[plots])"
        print(f"bench: plots {note}", file=sys.stderr)
        return [], note
    out = Path(out_dir)
    samples = report["samples"]
    names = list(samples)
    written = []

    def boxes(
        key: str, sets: Sequence[str], *, floor: float, ylabel: str, title: str, file: str
    ) -> None:
        fig = Figure(figsize=(max(6.0, 1.1 * len(names)), 4.0), layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        data = [
            np.maximum([v for s in sets for v in samples[nm].get(s, {}).get(key, [])], floor)
            for nm in names
        ]
        ax.boxplot([d if len(d) else [np.nan] for d in data], whis=(5, 95))
        ax.set_xticks(range(1, len(names) + 1), names, rotation=30, ha="right")
        ax.set_yscale("log")
        if key == "error":
            ax.axhline(BENCH_TOL, color="tab:red", lw=0.8, ls="--", label=f"tol {BENCH_TOL:g}")
            ax.legend(fontsize=7)
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, axis="y", alpha=0.3)
        fig.savefig(out / file, dpi=110)
        written.append(out / file)

    boxes(
        "time",
        SETS,
        floor=1e-7,
        ylabel="time per solve [s]",
        title="Solve time, all static sets",
        file="time.png",
    )
    boxes(
        "error",
        ("random", "near-base", "near-boundary", "obstacles"),
        floor=1e-17,
        ylabel="tip error [link units] (floored at 1e-17)",
        title=f"Tip error, reachable sets (tol {BENCH_TOL:g})",
        file="error.png",
    )
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    styles = ("-", "--", ":", "-.")
    for k, nm in enumerate(names):
        jumps = samples[nm].get("moving", {}).get("jump", [])
        ax.plot(jumps, label=nm, lw=1.2, ls=styles[k % len(styles)])
    ax.set_xlabel("step along the circle")
    ax.set_ylabel("largest joint jump [deg]")
    ax.set_title("Moving target: joint jump per step (warm start)")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(True, alpha=0.3)
    fig.savefig(out / "coherence.png", dpi=110)
    written.append(out / "coherence.png")
    return written, ", ".join(p.name for p in written)
