"""The reach-trials report: ``report.md``, ``trials.csv``, ``trials.json`` and a figure per factor.

The data is any iterable of trial rows (:mod:`sim.sweeps.rows`, as a sweep's stream holds them)
or of :class:`~sim.pipeline.result.TrialResult` (turned into rows). It is read once, in order,
and only what the summary needs is kept (counts, reach errors, settle times, the first
:data:`TABLE_ROWS` rows of the table), so a report of 10,000 trials needs little memory.
Markdown rounds floats for people; CSV and JSON keep them exact (CSV headers carry the units).
A trial's verdict is its ``outcome``; the solver's own ``status`` (REACHED, ...) is shown apart
and never as the result. Every file is written under a temporary name and then renamed.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
import os
import platform
from collections import Counter, defaultdict
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

from ..pipeline.arm import COLLISION_DEPTH
from ..pipeline.result import OUTCOMES, REACH_TOLERANCE, TrialResult
from ..studies.paper import PAPER_MEAN_ERROR, PAPER_MEAN_TIME
from ..sweeps.rows import COLUMNS, ERROR, UNITS, trial_row
from ..sweeps.spec import FACTORS
from .common import figure, fmt, markdown_table

__all__ = ["TABLE_ROWS", "trial_row", "write"]

TABLE_ROWS = 500
"""Rows of the markdown table at most (``trials.csv`` and ``trials.json`` hold every trial)."""

_TABLE = (
    ("trial", "name"), ("outcome", "outcome"), ("target x", "target_x"), ("target y", "target_y"),
    ("obstacles", "obstacles"), ("solver", "solver"), ("motion", "motion"),
    ("options", "options"), ("IK status", "status"), ("IK error [link units]", "ik_error"),
    ("reach error [link units]", "reach_error"), ("settled", "settled"),
    ("settle time [s]", "settle_time"), ("collided", "collided"), ("contacts", "contacts"),
    ("near misses", "near_misses"), ("path", "path"),
    ("path clearance [link units]", "path_clearance"),
    ("certified [link units]", "path_certified"), ("tracking [link units]", "tracking_error"),
    ("out of range", "out_of_range"), ("IK time [ms]", "ik_time"),
    ("plan time [ms]", "plan_time"), ("error", "error"),
)  # fmt: skip
_ROUND = {
    "target_x": "g", "target_y": "g", "settle_time": ".3f", "path_clearance": ".3f",
    "path_certified": ".3f", "tracking_error": ".4f",
}  # fmt: skip


def _csv_header(key: str) -> str:
    return f"{key} [{UNITS[key]}]" if key in UNITS else key


def _csv_row(row: Mapping[str, Any]) -> dict[str, Any]:
    flat = dict(row)
    flat["obstacles"] = len(row.get("obstacles") or ())
    flat["contacts"] = len(row.get("contacts") or ())
    flat["out_of_range"] = " ".join(str(i) for i in row.get("out_of_range") or ())
    flat["setpoints"] = " ".join(repr(v) for v in row.get("setpoints") or ())
    return {_csv_header(k): ("" if flat.get(k) is None else flat.get(k)) for k in COLUMNS}


def _obstacle_text(obstacles: Iterable[Mapping[str, Any]]) -> str:
    def one(o: Mapping[str, Any]) -> str:
        a, b = o["a"], o["b"]
        text = f"({a[0]:g}, {a[1]:g})"
        return text if a == b else f"{text}-({b[0]:g}, {b[1]:g})"

    return "; ".join(f"{one(o)} r {o['radius']:g}" for o in obstacles) or "-"


def _cell(row: Mapping[str, Any], key: str) -> str:
    value = row.get(key)
    if key == "obstacles":
        return _obstacle_text(value or ())
    if key == "contacts":
        return str(len(value or ()))
    if key == "out_of_range":
        return " ".join(map(str, value or ())) or "-"
    if key in ("ik_time", "plan_time"):
        return fmt(None if value is None else 1e3 * value, ".3f")
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return fmt(value, _ROUND.get(key, ".2e"))
    return "-" if value is None else str(value).replace("|", "/")


@contextlib.contextmanager
def _atomic(path: Path, mode: str = "w") -> Iterator[IO[Any]]:
    """Write ``path`` under a temporary name in its folder, renamed into place when done."""
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        text = {} if "b" in mode else {"encoding": "utf-8", "newline": ""}
        with tmp.open(mode, **text) as handle:
            yield handle
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


class _Summary:
    """What the summary and the per-factor tables need, gathered row by row."""

    def __init__(self) -> None:
        self.n = 0
        self.outcomes: Counter[str] = Counter()
        self.status: Counter[str] = Counter()
        self.errors: Counter[str] = Counter()
        self.numbers: dict[str, list[float]] = defaultdict(list)
        self.groups: dict[str, dict[Any, dict[str, Any]]] = {f: {} for f in FACTORS}
        # Wall and plan time per set, for the tail of the time distribution.
        self.times: dict[str, dict[str, list[float]]] = {}

    def add(self, row: Mapping[str, Any]) -> None:
        self.n += 1
        outcome = str(row.get("outcome"))
        self.outcomes[outcome] += 1
        if outcome == ERROR:
            self.errors[str(row.get("error"))] += 1
        else:
            self.status[str(row.get("status"))] += 1
            solves = max(int(row.get("ik_solves") or 1), 1)
            for key, value in (
                ("ik_error", row.get("ik_error")),
                ("reach_error", row.get("reach_error")),
                ("ik_time", None if row.get("ik_time") is None else row["ik_time"] / solves),
                ("sim_time", row.get("sim_time")),
                ("wall_time", row.get("wall_time")),
            ):
                if value is not None:
                    self.numbers[key].append(float(value))
            times = self.times.setdefault(str(row.get("set")), {k: [] for k in _TIMES})
            for key, values in times.items():
                if row.get(key) is not None:
                    values.append(float(row[key]))
        for factor in FACTORS:
            group = self.groups[factor].setdefault(
                row.get(factor), {"n": 0, "success": 0, "collided": 0, "error": 0,
                                  "reach": [], "settle": []}
            )  # fmt: skip
            group["n"] += 1
            group["success"] += outcome == "success"
            group["collided"] += bool(row.get("collided"))
            group["error"] += outcome == ERROR
            if row.get("reach_error") is not None:
                group["reach"].append(float(row["reach_error"]))
            if row.get("settle_time") is not None:
                group["settle"].append(float(row["settle_time"]))


def _percentiles(values: list[float], qs: tuple[float, ...]) -> list[float | None]:
    return [float(np.percentile(values, q)) for q in qs] if values else [None] * len(qs)


def _factor_lines(s: _Summary, out: Path) -> list[str]:
    lines = ["", "## By factor", ""]
    header = (
        "value", "trials", "success", "collided", "errors", "reach error p50 [link units]",
        "p90", "max", "settle time median [s]", "p90",
    )  # fmt: skip
    for factor in FACTORS:
        groups = s.groups[factor]
        lines += [f"### {factor}", ""]
        rows = []
        for value, g in groups.items():
            reach = _percentiles(g["reach"], (50, 90, 100))
            settle = _percentiles(g["settle"], (50, 90))
            rows.append([
                "-" if value is None else value, g["n"], g["success"], g["collided"], g["error"],
                *(fmt(v) for v in reach), *(fmt(v, ".3f") for v in settle),
            ])  # fmt: skip
        lines += markdown_table(header, rows)
        if len(groups) > 1:
            name = _factor_figure(factor, groups, out)
            lines += ["", f"![{factor}]({name})"]
        else:
            lines += ["", "One value: no figure."]
        lines.append("")
    return lines


def _factor_figure(factor: str, groups: Mapping[Any, Mapping[str, Any]], out: Path) -> str:
    labels = ["-" if v is None else str(v) for v in groups]
    n = np.array([g["n"] for g in groups.values()], dtype=float)
    x = np.arange(len(labels))
    fig = figure(figsize=(max(6.0, 1.2 * len(labels) + 4), 3.8), layout="constrained")
    rates, errors = fig.subplots(1, 2)
    for shift, key, label in ((-0.2, "success", "success"), (0.2, "collided", "collided")):
        values = np.array([g[key] for g in groups.values()]) / n * 100
        rates.bar(x + shift, values, width=0.4, label=label)
    rates.set(ylabel="trials [%]", ylim=(0, 125), xlabel=factor, title=f"outcomes by {factor}")
    rates.set_xticks(x, labels, rotation=20, ha="right")
    rates.legend(loc="upper center", ncol=2)
    for q, marker in ((50, "o"), (90, "^"), (100, "v")):
        values = [_percentiles(g["reach"], (q,))[0] for g in groups.values()]
        shown = [(i, v) for i, v in zip(x, values, strict=True) if v is not None and v > 0]
        if shown:
            errors.plot(*zip(*shown, strict=True), marker, label=f"p{q}" if q < 100 else "max")
    errors.set(yscale="log", ylabel="reach error [link units]", xlabel=factor,
               title=f"reach error by {factor}")  # fmt: skip
    errors.set_xticks(x, labels, rotation=20, ha="right")
    errors.legend()
    name = f"by_{factor}.png"
    with _atomic(out / name, "wb") as handle:
        fig.savefig(handle, format="png", dpi=110)
    return name


_TIMES = ("wall_time", "cpu_time", "plan_time")
"""The times of the tail table, in its order."""


def _time_lines(s: _Summary) -> list[str]:
    """A table of wall, CPU and plan time per set and over all trials.

    Median, p95, max and p95/median of each (CPU: ``-`` for streams written before trials
    recorded it).
    """
    groups = dict(sorted(s.times.items()))
    if len(groups) > 1:
        groups["all trials"] = {
            key: [v for g in s.times.values() for v in g[key]] for key in _TIMES
        }
    rows = []
    for name, times in groups.items():
        cells: list[Any] = [name, len(times["wall_time"])]
        for key in _TIMES:
            median, p95, top = _percentiles(times[key], (50, 95, 100))
            ratio = None if median is None or median <= 0 else p95 / median
            cells += [*(fmt(None if v is None else 1e3 * v, ".3g") for v in (median, p95, top)),
                      fmt(ratio, ".2f")]  # fmt: skip
        rows.append(cells)
    header = (
        "set", "trials", "wall time median [ms]", "p95", "max", "p95/median",
        "CPU time median [ms]", "p95", "max", "p95/median",
        "plan time median [ms]", "p95", "max", "p95/median",
    )  # fmt: skip
    intro = (
        "Trial wall time (solve, plan, simulate, record), the trial process's CPU time over the "
        "same span (what the trial cost: on a shared machine wall time also counts other "
        "programs' turns) and plan time (the straight ramp's certificate, or the search) per "
        "set, and the tail as p95/median:"
    )
    return ["", intro, "", *markdown_table(header, rows)]


def _summary_lines(s: _Summary, planned: int | None, duplicates: int) -> list[str]:
    nums = {k: np.array(v) for k, v in s.numbers.items()}
    counts = ", ".join(
        f"{o} {s.outcomes[o]}" for o in (*OUTCOMES, ERROR) if s.outcomes[o] or o == "success"
    )
    lines = ["", "## Summary", ""]
    done = f"{s.n} of {planned} planned" if planned is not None and planned != s.n else str(s.n)
    lines.append(f"- trials: {done}; outcomes: {counts}")
    if duplicates:
        lines.append(f"- {duplicates} repeated rows of the same trial ignored (the first kept)")
    if s.status:
        lines.append(
            "- solver status (the IK's own verdict, not the trial's): "
            + ", ".join(f"{k} {v}" for k, v in sorted(s.status.items()))
        )
    for message, count in s.errors.most_common(3):
        lines.append(f"- failed ({count}): {message}")
    if "ik_time" in nums:
        t, e, r = nums["ik_time"], nums["ik_error"], nums["reach_error"]
        sim_t, wall_t = nums["sim_time"].sum(), nums["wall_time"].sum()
        lines += [
            f"- IK time per solve: median {np.median(t):.2e} s, mean {t.mean():.2e} s "
            f"(paper: {PAPER_MEAN_TIME} s average, its own machine)",
            f"- IK error: median {np.median(e):.2e}, mean {e.mean():.2e} link units "
            f"(paper: {PAPER_MEAN_ERROR:.4e} average)",
            f"- MuJoCo reach error: median {np.median(r):.2e}, max {r.max():.2e} link units",
            f"- simulated {sim_t:.2f} s in {wall_t:.2f} s of trial wall time (real-time factor "
            f"{sim_t / wall_t if wall_t > 0 else math.inf:.0f}, per worker); Python "
            f"{platform.python_version()}, {platform.machine()}",
        ]
    if any(t["wall_time"] for t in s.times.values()):
        lines += _time_lines(s)
    return lines


_INTRO = (
    "Each trial solves the IK problem, drives the arm's position servos to the solution and lets "
    "MuJoCo say where the tip ended up and what it touched. Outcome is the trial's verdict: "
    "success, or the first thing that failed (no valid pose from the solver, a setpoint out of "
    "the actuator's range, no collision-free path, a collision, no settling, or a reach error "
    f"above {REACH_TOLERANCE:g} link units), or error (the trial raised, or its worker died). "
    "IK status is the solver's own verdict on its pose. Reach error is the final tip-target "
    "distance measured in the simulation; a collision is a contact deeper than "
    f"{COLLISION_DEPTH:g} link units; settle time counts from the start of the trial. Path: the "
    "joint-space path to the solution, straight or planned around obstacles (when the straight "
    "one collides), with its smallest clearance from the solver library's geometry (obstacles, "
    "floor, the arm itself). Targets and lengths are in link units (the paper's unit links)."
)


def write(
    data: Iterable[Mapping[str, Any] | TrialResult],
    out_dir: str | Path,
    *,
    planned: int | None = None,
    duplicates: int = 0,
) -> Path:
    """Write ``report.md``, ``trials.csv``, ``trials.json`` and ``by_<factor>.png``.

    Args:
        data: Trial rows (or results), in the order to report them; read once.
        out_dir: Output folder, created if missing.
        planned: Trials the sweep has, when more than ``data`` holds (an unfinished sweep).
        duplicates: Repeated rows the caller skipped (said in the summary).

    Returns:
        Path of ``report.md``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary, table = _Summary(), []
    with (
        _atomic(out / "trials.json") as js,
        _atomic(out / "trials.csv") as cs,
    ):
        writer = csv.DictWriter(cs, fieldnames=[_csv_header(k) for k in COLUMNS])
        writer.writeheader()
        js.write("[")
        for k, item in enumerate(data):
            row = trial_row(item) if isinstance(item, TrialResult) else item
            js.write(("," if k else "") + "\n  " + json.dumps(row, allow_nan=False))
            writer.writerow(_csv_row(row))
            summary.add(row)
            if len(table) < TABLE_ROWS:
                table.append([_cell(row, key) for _, key in _TABLE])
        js.write("\n]\n" if summary.n else "]\n")
    lines = ["# Reach trials in MuJoCo", "", _INTRO, ""]
    if summary.n > len(table):
        lines += [f"The first {len(table)} of {summary.n} trials (all in trials.csv):", ""]
    lines += markdown_table([h for h, _ in _TABLE], table)
    if summary.n:
        lines += _summary_lines(summary, planned, duplicates)
        lines += _factor_lines(summary, out)
    path = out / "report.md"
    with _atomic(path) as handle:
        handle.write("\n".join(lines) + "\n")
    return path
