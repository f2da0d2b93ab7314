"""The comparison report: ``compare.md``, ``compare.csv``, ``compare.json`` and two PNG plots.

The data is the :class:`sim.studies.compare.Comparison` that ``run_comparison`` returns.
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import numpy as np

from ..studies.compare import SCENARIOS, Comparison, EpisodeResult
from . import common as reporting

__all__ = ["write"]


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
        "solver", "success", "median error", "max error", "collisions", "steps to reach",
        "IK time / solve [ms]", "tip path",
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
        "Errors and path lengths in link units (the paper's links are 1 long); steps to reach "
        "is the mean over successful episodes; IK time is wall time per solver call.",
        "",
    ]
    return "\n".join(lines)


def _plot(comparison: Comparison, path: Path) -> Path:
    solvers = list(dict.fromkeys(x.solver for x in comparison.summaries))
    fig = reporting.figure(figsize=(11, 8))
    axes = fig.subplots(2, 2)
    width = 0.8 / len(SCENARIOS)
    x = np.arange(len(solvers))
    panels = [
        (axes[0, 0], "success_rate", "success rate", False),
        (axes[0, 1], "collision_rate", "collision rate", False),
        (axes[1, 0], "ik_time_per_solve", "IK time per solve [s]", True),
        (axes[1, 1], "mean_tip_path", "mean tip path [link units]", False),
    ]
    for ax, attr, label, log in panels:
        for k, scenario in enumerate(SCENARIOS):
            by = {s.solver: s for s in comparison.summaries if s.scenario == scenario}
            values = [getattr(by[n], attr) if n in by else np.nan for n in solvers]
            ax.bar(x + (k - 0.5) * width, values, width, label=scenario)
        ax.set_xticks(x, solvers, rotation=20)
        ax.set_ylabel(label)
        if log:
            ax.set_yscale("log")
        ax.grid(axis="y", alpha=0.3)
    axes[0, 0].legend()
    s = comparison.settings
    fig.suptitle(
        f"{s['episodes']} episodes per scenario, seed {s['seed']}, mode {s['mode']}", fontsize=11
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return path


def _plot_errors(comparison: Comparison, path: Path) -> Path:
    solvers = list(dict.fromkeys(x.solver for x in comparison.summaries))
    fig = reporting.figure(figsize=(11, 4))
    axes = fig.subplots(1, len(SCENARIOS), sharey=True)
    for ax, scenario in zip(axes, SCENARIOS, strict=True):
        data = [
            [
                max(r.final_error, 1e-9)
                for r in comparison.results
                if r.solver == n and r.scenario == scenario
            ]
            for n in solvers
        ]
        ax.boxplot(data, tick_labels=solvers)
        ax.set_yscale("log")
        ax.set_title(scenario)
        ax.axhline(comparison.settings["reach_tolerance"], color="grey", ls="--", lw=1)
        ax.tick_params(axis="x", rotation=20)
    axes[0].set_ylabel("final reach error [link units]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    return path


def write(comparison: Comparison, out_dir: str | os.PathLike[str]) -> Path:
    """Write ``compare.md``, ``compare.csv``, ``compare.json`` and two PNG plots to ``out_dir``.

    Returns:
        The path of ``compare.md``.
    """
    out = out_dir
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    paths = {
        "markdown": folder / "compare.md",
        "csv": folder / "compare.csv",
        "json": folder / "compare.json",
    }
    paths["markdown"].write_text(_markdown(comparison), encoding="utf-8")
    reporting.write_csv(
        (dataclasses.asdict(r) for r in comparison.results),
        paths["csv"],
        [f.name for f in dataclasses.fields(EpisodeResult)],
    )
    payload = {
        "settings": comparison.settings,
        "machine": comparison.machine,
        "skipped": comparison.skipped,
        "episodes": [dataclasses.asdict(e) for e in comparison.episodes],
        "summaries": [dataclasses.asdict(x) for x in comparison.summaries],
        "results": [dataclasses.asdict(r) for r in comparison.results],
    }
    reporting.write_json(payload, paths["json"])
    if comparison.summaries:
        _plot(comparison, folder / "compare.png")
        _plot_errors(comparison, folder / "compare_errors.png")
    return paths["markdown"]
