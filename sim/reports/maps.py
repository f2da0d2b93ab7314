"""The workspace maps' report: ``map.png`` (panels per solver), ``map.npz``, ``.md``, ``.json``.

The data is what :func:`sim.studies.maps.run_maps` returns. ``map.png`` has one row per solver
and five panels side by side: the status of each cell (reached, and so collision-free, or why
not), the clearance, the curve family, the largest joint jump to a neighbouring cell and the
time per cell. ``map.npz`` holds every grid exactly (``<solver>/<grid>`` arrays, the axes, the
disc mask, the code tables); ``map.json`` the settings and summaries; ``map.md`` the summary
for people. No MuJoCo.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm, TwoSlopeNorm
from matplotlib.patches import Patch

from . import common as reporting
from .paper_draw import draw_obstacles

__all__ = ["FILES", "PANELS", "format_markdown", "write"]

FILES = ("map.md", "map.json", "map.npz", "map.png")
"""The files a map run writes."""

PANELS = ("status", "clearance", "curve", "jump", "time")
"""The panels of each solver's row in ``map.png``, left to right."""

STATUS_COLOURS = {
    "reached": "#4caf50",
    "unreachable": "#9e9e9e",
    "blocked": "#e53935",
    "not_converged": "#fb8c00",
}
"""Colour of each status in the status panel (other statuses: purple)."""

_CURVE_COLOURS = ("#bdbdbd", "#1e88e5", "#43a047", "#fdd835", "#8e24aa", "#6d4c41", "#00acc1")


def _extent(data: Mapping[str, Any]) -> list[float]:
    x, y = data["cells"]["x"], data["cells"]["y"]
    hx = 0.5 * (x[1] - x[0]) if len(x) > 1 else 0.5
    hy = 0.5 * (y[1] - y[0]) if len(y) > 1 else 0.5
    return [x[0] - hx, x[-1] + hx, y[0] - hy, y[-1] + hy]


def _categorical(
    ax: Any, codes: np.ndarray, names: Sequence[str], colours: Sequence[str], extent: list[float]
) -> None:
    """Cells by category code (-1: outside the disc, left blank), with a legend of those used."""
    masked = np.ma.masked_less(codes, 0)
    cmap = ListedColormap(list(colours))
    norm = BoundaryNorm(np.arange(len(colours) + 1) - 0.5, len(colours))
    ax.imshow(masked, origin="lower", extent=extent, cmap=cmap, norm=norm, interpolation="nearest")
    used = sorted(set(np.unique(codes[codes >= 0]).tolist()))
    handles = [Patch(color=colours[c], label=f"{names[c]} ({(codes == c).sum()})") for c in used]
    ax.legend(handles=handles, fontsize=6, loc="lower left", framealpha=0.8)


def _continuous(
    fig: Any, ax: Any, values: np.ndarray, norm: Any, cmap: str, label: str, extent: list[float]
) -> None:
    image = ax.imshow(
        np.ma.masked_invalid(values),
        origin="lower",
        extent=extent,
        cmap=cmap,
        norm=norm,
        interpolation="nearest",
    )
    bar = fig.colorbar(image, ax=ax, shrink=0.8)
    bar.set_label(label, fontsize=7)
    bar.ax.tick_params(labelsize=6)


def _positive_log(values: np.ndarray, floor: float) -> LogNorm:
    finite = values[np.isfinite(values) & (values > 0)]
    high = float(finite.max()) if finite.size else 1.0
    return LogNorm(vmin=max(floor, high * 1e-4), vmax=max(high, floor * 10))


def _panels(
    fig: Any, axes: Sequence[Any], name: str, entry: Mapping[str, Any], data: Mapping[str, Any]
) -> None:
    """Draw one solver's five panels."""
    grids, extent = entry["grids"], _extent(data)
    statuses = data["settings"]["statuses"]
    colours = [STATUS_COLOURS.get(s, "#7e57c2") for s in statuses]
    summary = entry["summary"]
    _categorical(axes[0], grids["status"], statuses, colours, extent)
    axes[0].set_title(f"{name}: status (reached {100 * summary['reached']:.1f} %)", fontsize=8)
    clearance = grids["clearance"]
    if np.isfinite(clearance).any():
        finite = clearance[np.isfinite(clearance)]
        low, high = min(float(finite.min()), -1e-3), max(float(finite.max()), 1e-3)
        # Zero in the middle of the scale: overlaps red, however shallow, free cells blue.
        norm = TwoSlopeNorm(0.0, low, high)
        _continuous(fig, axes[1], clearance, norm, "RdBu", "clearance [lu]", extent)
    else:
        axes[1].text(
            0.5,
            0.5,
            "no obstacles:\nclearance is inf",
            ha="center",
            va="center",
            transform=axes[1].transAxes,
            fontsize=8,
        )
    axes[1].set_title(
        f"clearance (min {reporting.fmt(summary['clearance_min'], '.3f')} lu)", fontsize=8
    )
    names = ["none" if n is None else n for n in entry["curve_names"]]
    curve_colours = [_CURVE_COLOURS[k % len(_CURVE_COLOURS)] for k in range(len(names))]
    _categorical(axes[2], grids["curve"], names, curve_colours, extent)
    axes[2].set_title("curve family", fontsize=8)
    jump = grids["jump"]
    _continuous(
        fig, axes[3], jump, _positive_log(jump, 1e-3), "magma", "largest jump [deg]", extent
    )
    axes[3].set_title(
        f"joint jump to a neighbour (> {data['settings']['jump_deg']:.3g} deg: "
        f"{100 * summary['jump_share']:.1f} %)",
        fontsize=8,
    )
    micro = 1e6 * grids["seconds"]
    _continuous(fig, axes[4], micro, _positive_log(micro, 1e-2), "viridis", "time [us]", extent)
    axes[4].set_title(f"time per cell ({summary['seconds']:.2f} s per map)", fontsize=8)
    for ax in axes:
        draw_obstacles(ax, data["scene"]["obstacles"])
        ax.plot(0.0, 0.0, "k+", markersize=6)
        ax.set_xlim(extent[0], extent[1])  # the same frame on every panel, drawn or blank
        ax.set_ylim(extent[2], extent[3])
        ax.set_aspect("equal")
        ax.tick_params(labelsize=6)
        ax.set_xlabel("x [lu]", fontsize=7)
        ax.set_ylabel("y [lu]", fontsize=7)


def _figure(data: Mapping[str, Any]) -> Any:
    solvers = list(data["maps"])
    fig = reporting.figure(figsize=(3.4 * len(PANELS), 3.1 * len(solvers)), layout="constrained")
    grid = np.atleast_2d(np.array(fig.subplots(len(solvers), len(PANELS)), dtype=object))
    for row, name in zip(grid, solvers, strict=True):
        _panels(fig, row, name, data["maps"][name], data)
    return fig


def _npz(data: Mapping[str, Any]) -> dict[str, np.ndarray]:
    arrays = {
        "x": data["cells"]["x"],
        "y": data["cells"]["y"],
        "inside": data["cells"]["inside"],
        "statuses": np.array(data["settings"]["statuses"]),
    }
    for name, entry in data["maps"].items():
        for key, grid in entry["grids"].items():
            arrays[f"{name}/{key}"] = grid
        arrays[f"{name}/curve_names"] = np.array(
            ["" if n is None else n for n in entry["curve_names"]]
        )
    return arrays


_HEADER = (
    "solver",
    "cells",
    "reached",
    "reached of free cells",
    "statuses",
    "curve families",
    "s per map",
    "us per cell",
    "cell us median",
    "cell us p99",
    "iter max",
    "jump max [deg]",
    "jump p99 [deg]",
    "cells with a jump",
)


def _counts(counts: Mapping[str, int]) -> str:
    return ", ".join(f"{k} {v}" for k, v in counts.items())


def format_markdown(data: Mapping[str, Any]) -> str:
    """The summary for people: settings, machine and one row per solver."""
    s, m = data["settings"], data["machine"]
    scene = data["scene"]
    rows = []
    for name, entry in data["maps"].items():
        t = entry["summary"]
        rows.append(
            [
                name,
                t["cells"],
                f"{100 * t['reached']:.2f} %",
                f"{100 * t['reached_of_free']:.2f} % of {t['free_cells']}",
                _counts(t["statuses"]),
                _counts(t["curves"]),
                f"{t['seconds']:.3g}",
                f"{t['us_per_cell']:.3g}",
                f"{t['cell_us_median']:.3g}",
                f"{t['cell_us_p99']:.3g}",
                t["iterations_max"],
                reporting.fmt(t["jump_max_deg"], ".3g"),
                reporting.fmt(t["jump_p99_deg"], ".3g"),
                f"{100 * t['jump_share']:.2f} %",
            ]
        )
    lines = [
        "# bezier-ik map: where each solver reaches",
        "",
        f"The {s['arm']}; a {s['grid']} x {s['grid']} grid over the square around its reachable "
        f"disc, every cell whose centre lies in the disc solved from the start pose, in one "
        f"batch per solver. Scene `{s['scene']}`: {len(scene['obstacles'])} obstacle(s), link "
        f"radius {scene['link_radius']:g}; options {s['options'] or 'defaults'}; seed "
        f"{s['seed']}.",
        "",
        "Reached = the solver's REACHED (tip and links within its tolerance, collision-free); "
        "free cells = those whose target lies farther from every obstacle than its radius plus "
        "the link radius (elsewhere every pose that reaches collides); "
        "s per map = wall time of the batch; us per cell = that over the cells; cell us = the "
        "time each cell took (row by row: measured per row; vectorised: each step shared among "
        "the rows still in it). Jump = the largest relative-joint change to one of the four "
        f"neighbours; cells with a jump above {s['jump_deg']:.3g} deg count as discontinuous.",
        "",
        f"Machine: {m['platform']}; CPU: {m['cpu']} ({m['cpu_count']} logical cores); Python "
        f"{m['python']}; numpy {m['numpy']}; bezier-ik {m['bezier_ik']}; {m['date']}.",
        "",
        *reporting.markdown_table(_HEADER, rows),
        "",
        reporting.link("map.png"),
        "",
        "Grids: `map.npz` (`<solver>/status`, `clearance`, `curve`, `jump`, `seconds`, "
        "`iterations`, `error`, `joints`; `x`, `y`, `inside`, `statuses`, "
        "`<solver>/curve_names`); summaries: `map.json`.",
    ]
    return "\n".join(lines) + "\n"


def write(data: Mapping[str, Any], out_dir: str | os.PathLike[str]) -> Path:
    """Write ``map.md``, ``map.json``, ``map.npz`` and ``map.png`` to ``out_dir`` together.

    Args:
        data: What :func:`sim.studies.maps.run_maps` returned.
        out_dir: Output folder, created if missing; the previous map run's files there are
            replaced (:class:`sim.reports.common.OutputSet`).

    Returns:
        The path of ``map.md``.
    """
    out = Path(out_dir)
    summary = {
        "settings": data["settings"],
        "machine": data["machine"],
        "scene": data["scene"],
        "maps": {
            k: {"summary": v["summary"], "curve_names": v["curve_names"]}
            for k, v in data["maps"].items()
        },
        "files": [str(out / name) for name in FILES],
    }
    with reporting.OutputSet(out, "map") as files:
        with files.stage("map.npz").open("wb") as handle:
            np.savez_compressed(handle, **_npz(data))
        reporting.save_figure(_figure(data), files.stage("map.png"))
        reporting.write_json(summary, files.stage("map.json"), indent=1)
        reporting.write_text(files.stage("map.md"), format_markdown(data))
    return out / "map.md"
