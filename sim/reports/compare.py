"""The comparison report: ``compare.md``, ``compare.csv``, ``compare.json`` and two PNG plots.

The data is the :class:`sim.studies.compare.Comparison` that ``run_comparison`` returns. The
markdown rounds for people; the CSV and JSON keep every number exactly, in the units that
:data:`UNITS` names (the CSV header and the JSON's ``units`` carry them).
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..studies.compare import SCENARIOS, Comparison, EpisodeResult
from . import common as reporting

__all__ = ["PLOTS", "UNITS", "write"]

UNITS = {
    "episode": "index",
    "final_error": "link units",
    "steps": "steps",
    "steps_to_reach": "steps",
    "ik_time": "s",
    "solves": "calls",
    "tip_path": "link units",
    "out_of_range": "steps",
    "episodes": "episodes",
    "success_rate": "fraction",
    "median_error": "link units",
    "max_error": "link units",
    "collision_rate": "fraction",
    "mean_steps_to_reach": "steps",
    "ik_time_per_solve": "s",
    "mean_tip_path": "link units",
}
"""Unit of every numeric field of ``compare.csv`` (episode results) and ``compare.json``."""

PLOTS = ("compare.png", "compare_errors.png")
"""The figures beside ``compare.md`` (written when some solver ran)."""


def _markdown(comparison: Comparison) -> str:
    s, m = comparison.settings, comparison.machine
    lines = [
        "# Solver comparison in physics (gymnasium `BezierIK/PlanarArmReach-v0`)",
        "",
        f"{s['episodes']} seeded episodes (seed {s['seed']}) per scenario; `free`: the episode's "
        f"target only; `obstacles`: the same target with 1..{s['obstacle_slots']} obstacles. "
        f"Policy mode `{s['mode']}`; at most {s['max_steps']} steps of {s['dt']} s "
        f"({s['frame_skip']} physics steps each). Success: the tip settled within "
        f"{s['reach_tolerance']} of the target with no collision.",
        "",
        f"Machine: {m['cpu']} ({m['cpu_count']} CPUs), {m['platform']}; Python {m['python']}, "
        f"numpy {m['numpy']}, MuJoCo {m['mujoco']}, gymnasium {m['gymnasium']}.",
        "",
    ]
    if s["env_kwargs"]:
        lines += [f"Environment settings: `{json.dumps(s['env_kwargs'])}`", ""]
    header = (
        "solver", "success", "median error [lu]", "max error [lu]", "collisions",
        "steps to reach", "IK time / solve [ms]", "tip path [lu]",
    )  # fmt: skip
    for scenario in SCENARIOS:
        rows = [x for x in comparison.summaries if x.scenario == scenario]
        if not rows:
            continue
        lines += [f"## {scenario}", ""]
        lines += reporting.markdown_table(
            header,
            (
                [
                    x.solver,
                    f"{x.success_rate:.0%}",
                    f"{x.median_error:.2e}",
                    f"{x.max_error:.2e}",
                    f"{x.collision_rate:.0%}",
                    reporting.fmt(x.mean_steps_to_reach, ".1f"),
                    reporting.fmt(x.ik_time_per_solve * 1e3, ".3f"),
                    f"{x.mean_tip_path:.2f}",
                ]
                for x in rows
            ),
        )
        lines.append("")
    if comparison.skipped:
        lines += ["## Skipped", ""]
        lines += [f"- `{name}`: {why}" for name, why in comparison.skipped.items()]
        lines.append("")
    lines += [
        "Units: lu = link units (the paper's links are 1 lu long); steps to reach is the mean "
        f"over successful episodes, in env steps of {s['dt']} s; IK time is wall time per "
        "solver call. compare.csv (one row per episode) and compare.json keep every number "
        "exactly.",
        "",
    ]
    if comparison.summaries:
        lines += ["## Figures", "", *(reporting.link(name) for name in PLOTS), ""]
    return "\n".join(lines)


def _plot(comparison: Comparison) -> Any:
    solvers = list(dict.fromkeys(x.solver for x in comparison.summaries))
    fig = reporting.figure(figsize=(11, 8))
    axes = fig.subplots(2, 2)
    width = 0.8 / len(SCENARIOS)
    x = np.arange(len(solvers))
    panels = [
        (axes[0, 0], "success_rate", "success rate [% of episodes]", 100.0, False),
        (axes[0, 1], "collision_rate", "collision rate [% of episodes]", 100.0, False),
        (axes[1, 0], "ik_time_per_solve", "IK time per solve [ms] (log)", 1e3, True),
        (axes[1, 1], "mean_tip_path", "mean tip path [link units]", 1.0, False),
    ]
    for ax, attr, label, scale, log in panels:
        for k, scenario in enumerate(SCENARIOS):
            by = {s.solver: s for s in comparison.summaries if s.scenario == scenario}
            values = [scale * getattr(by[n], attr) if n in by else np.nan for n in solvers]
            ax.bar(x + (k - 0.5) * width, values, width, label=f"scenario {scenario}")
        ax.set_xticks(x, solvers, rotation=20)
        ax.set_xlabel("solver")
        ax.set_ylabel(label)
        if log:
            ax.set_yscale("log")
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    s = comparison.settings
    fig.suptitle(
        f"{s['episodes']} episodes per scenario, seed {s['seed']}, mode {s['mode']}", fontsize=11
    )
    fig.tight_layout()
    return fig


def _plot_errors(comparison: Comparison) -> Any:
    solvers = list(dict.fromkeys(x.solver for x in comparison.summaries))
    fig = reporting.figure(figsize=(11, 4.4))
    axes = fig.subplots(1, len(SCENARIOS), sharey=True)
    tolerance = comparison.settings["reach_tolerance"]
    for ax, scenario in zip(axes, SCENARIOS, strict=True):
        data = [
            [
                max(r.final_error, 1e-9)
                for r in comparison.results
                if r.solver == n and r.scenario == scenario
            ]
            for n in solvers
        ]
        boxes = ax.boxplot([d or [np.nan] for d in data], tick_labels=solvers)
        ax.set_yscale("log")
        ax.set_title(f"scenario {scenario}")
        line = ax.axhline(tolerance, color="grey", ls="--", lw=1)
        ax.tick_params(axis="x", rotation=20)
        ax.set_xlabel("solver")
        ax.legend(
            [boxes["medians"][0], line],
            ["median, box: quartiles, whiskers: 1.5 IQR", f"reach tolerance {tolerance:g} lu"],
            fontsize=8,
        )
    axes[0].set_ylabel("final reach error [link units] (log, floored at 1e-9)")
    fig.tight_layout()
    return fig


def write(comparison: Comparison, out_dir: str | os.PathLike[str]) -> Path:
    """Write ``compare.md``, ``compare.csv``, ``compare.json`` and two PNG plots to ``out_dir``.

    The files land together (:class:`sim.reports.common.OutputSet`), replacing the previous
    comparison in that folder.

    Returns:
        The path of ``compare.md``.
    """
    folder = Path(out_dir)
    payload = {
        "settings": comparison.settings,
        "machine": comparison.machine,
        "units": UNITS,
        "skipped": comparison.skipped,
        "episodes": [dataclasses.asdict(e) for e in comparison.episodes],
        "summaries": [dataclasses.asdict(x) for x in comparison.summaries],
        "results": [dataclasses.asdict(r) for r in comparison.results],
    }
    with reporting.OutputSet(folder, "compare") as files:
        reporting.write_text(files.stage("compare.md"), _markdown(comparison))
        reporting.write_csv(
            (dataclasses.asdict(r) for r in comparison.results),
            files.stage("compare.csv"),
            [f.name for f in dataclasses.fields(EpisodeResult)],
            units=UNITS,
        )
        reporting.write_json(payload, files.stage("compare.json"))
        if comparison.summaries:
            reporting.save_figure(_plot(comparison), files.stage("compare.png"), dpi=100)
            reporting.save_figure(
                _plot_errors(comparison), files.stage("compare_errors.png"), dpi=100
            )
    return folder / "compare.md"
