"""The kinematic benchmark's report: ``bench.md``, ``bench.csv``, ``bench.json``, PNG plots.

The data is the mapping :func:`sim.studies.bench.run_bench` returns. No MuJoCo.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..problems import BENCH_SETS as SETS
from ..studies.bench import BENCH_TOL
from . import bench_moving as sections
from . import common as reporting
from .bench_batch import UNITS as BATCH_UNITS
from .bench_batch import markdown_section

__all__ = ["format_markdown", "write"]

_STATIC_HEADER = (
    "solver", "set", "n", "success", "err med [lu]", "err max [lu]", "drift max [lu]",
    "t med [ms]", "t p95 [ms]", "t max [ms]", "t/ref", "iter med", "iter max",
    "bend max [deg]", "bend std [deg]", "displ. [deg]", "statuses",
)  # fmt: skip
_STATIC_KEYS = (
    "err_median", "err_max", "drift_max", "t_median_ms", "t_p95_ms", "t_max_ms", "t_ratio",
    "iter_median", "iter_max", "bend_max_deg", "bend_std_deg", "displacement_deg",
)  # fmt: skip

UNITS = {
    "n": "problems",
    "success": "fraction of n",
    "err_median": "link units",
    "err_max": "link units",
    "drift_max": "link units",
    "clearance_min": "link units",
    "t_median_ms": "ms",
    "t_p95_ms": "ms",
    "t_max_ms": "ms",
    "t_ratio": "ratio to the reference solver",
    "iter_median": "iterations",
    "iter_max": "iterations",
    "bend_max_deg": "deg",
    "bend_std_deg": "deg",
    "displacement_deg": "deg",
    "self_crossing": "fraction of successes",
    "self_touching": "fraction of successes",
    "reached": "fraction of n (the solver's REACHED)",
    "jump_worst_deg": "deg",
    "jump_inner_deg": "deg",
    "jump_p99_deg": "deg",
    "jump_median_deg": "deg",
    "samples.time": "s",
    "samples.error": "link units",
}
"""Unit of every numeric field of ``bench.csv`` and ``bench.json`` (``lu`` in the markdown).

``bench.csv`` holds one row per solver and static set, then per solver and chain of the moving
section (``set`` = ``moving:CHAIN``, ``n`` = frames) and per solver and in-limit set (``set`` =
``limits:SET``)."""

PLOTS = ("time.png", "error.png", sections.MOVING_PLOT)
"""The figures beside ``bench.md``."""


def _g(value: Any, digits: int = 2) -> str:
    """A table cell: ``-`` for a missing value, short general or scientific notation else."""
    if value is None:
        return "-"
    if isinstance(value, float):
        if value == 0.0:
            return "0"
        if abs(value) < 1e-3 or abs(value) >= 1e5:
            return f"{value:.{digits}e}"
        return f"{value:.{digits + 1}g}"
    return str(value)


def _statuses(row: Mapping[str, Any]) -> str:
    text = ", ".join(f"{k} {v}" for k, v in sorted(row.get("statuses", {}).items()))
    if row.get("raised"):
        text += f"{', ' if text else ''}raised {row['raised']}"
    return text


def format_markdown(report: Mapping[str, Any]) -> str:
    """The report as a markdown document: machine, settings, one table per test."""
    m, s = report["machine"], report["settings"]
    reference = report["rows"][0].get("t_reference", "-") if report["rows"] else "-"
    lines = [
        "# bezier-ik bench: kinematic comparison",
        "",
        f"Machine: {m['platform']}; CPU: {m['cpu']} ({m['cpu_count']} logical cores); "
        f"Python {m['python']}; numpy {m['numpy']}; bezier-ik {m['bezier_ik']}; {m['date']}.",
        "",
        f"Settings: seed {s['seed']}, {s['n_per_set']} problems per set"
        f"{' (--quick)' if s['quick'] else ''}; {s['arm']}; solvers at {s['solver_options']}. "
        f"Success: tip within {s['tol']:g} of the target, every link within {s['tol']:g} of "
        "its length, no overlap with obstacles; for unreachable targets the status "
        "UNREACHABLE with the tip as close as full stretch allows. Times are wall-clock per "
        "call (validation included); t/ref is the median time over the reference solver's "
        f"(`{reference}`) on the same set, this run. Angles: bend = relative angles of joints "
        "2..n (joint 1 turns the whole arm); displacement = largest joint change from the "
        "start pose; medians over the set. Units: lu = link units (the paper's links are "
        "1 lu long); bench.csv and bench.json give every number exactly, with the same units "
        "(the CSV header and the JSON's `units` name them).",
        "",
        "Sets: " + "; ".join(f"`{k}`: {v}" for k, v in s["sets"].items()) + ".",
    ]
    for name, why in report["skipped"].items():
        lines += ["", f"Skipped: `{name}`: {why}."]
    lines += ["", "## Static targets", ""]
    lines += reporting.markdown_table(
        _STATIC_HEADER,
        (
            [
                r["solver"],
                r["set"],
                r["n"],
                f"{100 * r['success']:.0f} %",
                *(_g(r.get(k)) for k in _STATIC_KEYS),
                _statuses(r),
            ]
            for r in report["rows"]
        ),
    )
    if report.get("moving"):
        lines += ["", *sections.moving_section(report["moving"])]
    if report.get("limits"):
        lines += ["", *sections.limits_section(report["limits"], report["rows"])]
    if report.get("batch"):
        lines += ["", *markdown_section(report["batch"])]
    if report["errors"]:
        lines += ["", "## Solver errors (first per solver and set)", ""]
        lines += [f"- `{k}`: {v}" for k, v in report["errors"].items()]
    lines += ["", "## Figures", ""]
    lines += [reporting.link(name) for name in _plots_of(report)]
    return "\n".join(lines) + "\n"


def _plots_of(report: Mapping[str, Any]) -> list[str]:
    """The figures this report has: the moving plot only with the moving section."""
    return [p for p in PLOTS if p != sections.MOVING_PLOT or report.get("moving")]


def write(report: Mapping[str, Any], out_dir: str | os.PathLike[str]) -> Path:
    """Write ``bench.md``, ``bench.csv``, ``bench.json`` and the PNG plots to ``out_dir``.

    The files land together (:class:`sim.reports.common.OutputSet`), replacing the previous
    bench report in that folder.

    Args:
        report: What :func:`sim.studies.bench.run_bench` returned.
        out_dir: Output folder, created if missing.

    Returns:
        The path of ``bench.md``.
    """
    out = Path(out_dir)
    names = ["bench.md", "bench.csv", "bench.json", *_plots_of(report)]
    units = {**UNITS, **BATCH_UNITS, **sections.UNITS}
    report = {**report, "units": units, "files": [str(out / name) for name in names]}
    rows = [dict(r) for r in report["rows"]]
    for r in rows:
        r["statuses"] = ";".join(f"{k}={v}" for k, v in sorted(r.get("statuses", {}).items()))
    rows += [
        {"solver": r["solver"], "set": f"moving:{r['chain']}", "n": r["frames"],
         "reached": r["reached"], "t_median_ms": r["t_median_ms"], "jump_worst_deg": r["worst"],
         "jump_inner_deg": r["inner"], "jump_p99_deg": r["p99"], "jump_median_deg": r["median"]}
        for r in report.get("moving", {}).get("rows", [])
    ]  # fmt: skip
    rows += [
        {"solver": r["solver"], "set": f"limits:{r['set']}", "n": r["n"], "success": r["success"],
         "reached": r["reached"], "t_median_ms": r["t_median_ms"]}
        for r in report.get("limits", {}).get("rows", [])
    ]  # fmt: skip
    with reporting.OutputSet(out, "bench") as files:
        _plots(report, files)
        reporting.write_csv(rows, files.stage("bench.csv"), units=UNITS)
        reporting.write_json(report, files.stage("bench.json"), indent=1)
        reporting.write_text(files.stage("bench.md"), format_markdown(report))
    return out / "bench.md"


_BOX_LEGEND = "median, box: quartiles, whiskers: 5-95 %"


def _boxes(
    samples: Mapping[str, Any],
    key: str,
    sets: Sequence[str],
    *,
    floor: float,
    ylabel: str,
    title: str,
) -> Any:
    """A figure of one box per solver: ``key`` samples pooled over ``sets``, log scale."""
    names = list(samples)
    fig = reporting.figure(figsize=(max(6.0, 1.1 * len(names)), 4.2), layout="constrained")
    ax = fig.add_subplot()
    data = [
        np.maximum([v for s in sets for v in samples[nm].get(s, {}).get(key, [])], floor)
        for nm in names
    ]
    boxes = ax.boxplot([d if len(d) else [np.nan] for d in data], whis=(5, 95))
    handles, labels = [boxes["medians"][0]], [_BOX_LEGEND]
    ax.set_xticks(range(1, len(names) + 1), names, rotation=30, ha="right")
    ax.set_yscale("log")
    if key == "error":
        handles.append(ax.axhline(BENCH_TOL, color="tab:red", lw=0.8, ls="--"))
        labels.append(f"success tolerance {BENCH_TOL:g} lu")
    ax.legend(handles, labels, fontsize=7, loc="upper left")
    ax.set_xlabel("solver")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, axis="y", alpha=0.3)
    return fig


def _plots(report: Mapping[str, Any], files: reporting.OutputSet) -> None:
    """Stage the PNG plots (:data:`PLOTS`): solve times, tip errors, angles along a sweep."""
    samples = report["samples"]
    time_fig = _boxes(
        samples,
        "time",
        SETS,
        floor=1e-7,
        ylabel="time per solve [s] (log)",
        title="Solve time, all static sets",
    )
    reporting.save_figure(time_fig, files.stage("time.png"))
    error_fig = _boxes(
        samples,
        "error",
        [s for s in SETS if s != "unreachable"],
        floor=1e-17,
        ylabel="tip error [link units] (log, floored at 1e-17)",
        title=f"Tip error, reachable sets (tol {BENCH_TOL:g})",
    )
    reporting.save_figure(error_fig, files.stage("error.png"))
    if report.get("moving"):
        fig = sections.moving_figure(report["moving"]["plot"])
        reporting.save_figure(fig, files.stage(sections.MOVING_PLOT))
