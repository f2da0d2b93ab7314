"""The bench report's moving-target and in-limit sections: tables, the self-crossing table, a plot.

The data is ``report["moving"]`` (:func:`sim.studies.bench_moving.run_moving_bench`),
``report["limits"]`` (:func:`sim.studies.bench_limits.run_limits_bench`) and the static rows of
the ``random`` set; ``bench.json`` keeps every number exactly. No MuJoCo.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from . import common as reporting

__all__ = ["MOVING_PLOT", "UNITS", "limits_section", "moving_figure", "moving_section"]

MOVING_PLOT = "moving.png"
"""The joint angles along the plotted sweep."""

UNITS = {
    "moving.frames": "frames",
    "moving.step": "link units",
    "moving.worst": "deg",
    "moving.inner": "deg",
    "moving.p99": "deg",
    "moving.median": "deg",
    "moving.tip": "fraction of the chain length",
    "moving.link": "fraction of the chain length",
    "moving.reached": "fraction of frames",
    "moving.t_median_ms": "ms",
    "moving.worst_at.distance": "link units",
    "moving.plot.distance": "link units",
    "moving.plot.angles": "deg",
    "limits.success": "fraction of n",
    "limits.reached": "fraction of n",
    "limits.within": "fraction of n",
    "limits.false_reached": "fraction of n",
    "limits.excess_max_deg": "deg",
    "limits.t_median_ms": "ms",
    "self_crossing": "fraction of successes",
    "self_touching": "fraction of successes",
}
"""Units of the two sections' numbers in ``bench.json`` (and of the static rows' self-crossing
columns in ``bench.csv``)."""

_MOVING_HEADER = (
    "solver", "chain", "step [lu]", "frames", "worst jump [deg]", "worst off the edges [deg]",
    "p99 [deg]", "median [deg]", "worst at", "worst tip / L", "worst link / L", "reached",
    "t med [ms]", "families (frames)",
)  # fmt: skip
_LIMITS_HEADER = (
    "solver", "set", "n", "success", "REACHED", "within limits", "false REACHED",
    "worst excess [deg]", "t med [ms]", "statuses",
)  # fmt: skip


def _pct(value: float) -> str:
    return f"{100 * value:.3g} %"


def _families(curves: Mapping[str, int]) -> str:
    named = {k: v for k, v in curves.items() if k != "None"}
    return ", ".join(f"{k} {v}" for k, v in sorted(named.items())) or "-"


def moving_section(moving: Mapping[str, Any]) -> list[str]:
    """Lines of the moving-target section: what was measured, then one row per solver/chain."""
    s = moving["settings"]
    plans = "; ".join(
        f"`{key}` ({', '.join(p['solvers'])}): chains {', '.join(p['chains'])}, step "
        f"{p['step']:g}, {p['radials']} radial lines, circles at "
        f"{', '.join(f'{c:g}' for c in p['circles']) or 'none'}"
        for key, p in s["plans"].items()
    )
    slow = "".join(f" `{k}` sweeps less: {v}." for k, v in s["reduced"].items())
    lines = [
        "## Moving target (continuity)",
        "",
        "The target walks radial lines (half outward from the inner radius, half inward from "
        "full reach, seeded directions) and circles about the base (radii as fractions from the "
        "inner to the outer radius); every solve starts from the previous pose, default "
        "options. Jump = the largest change of any relative joint angle between consecutive "
        "frames; off the edges = steps not within 1.5 steps of full reach or of a dominant "
        "link's inner radius, where any exact pose moves like a square root. Tip and link "
        "errors relative to the chain's length L, measured from the poses; reached = share of "
        f"frames REACHED. Plans: {plans}.{slow}",
        "",
    ]
    rows = []
    for r in moving["rows"]:
        at = r["worst_at"]
        rows.append(
            [
                r["solver"], r["chain"], f"{r['step']:g}", r["frames"], f"{r['worst']:.3g}",
                f"{r['inner']:.3g}", f"{r['p99']:.3g}", f"{r['median']:.3g}",
                f"{at['path']} D={at['distance']:.3f}" if at["path"] else "-",
                f"{r['tip']:.1e}", f"{r['link']:.1e}", _pct(r["reached"]),
                f"{r['t_median_ms']:.3g}", _families(r["curves"]),
            ]
        )  # fmt: skip
    lines += reporting.markdown_table(_MOVING_HEADER, rows)
    return [*lines, "", reporting.link(MOVING_PLOT)]


def limits_section(
    limits: Mapping[str, Any], static_rows: Sequence[Mapping[str, Any]]
) -> list[str]:
    """Lines of the in-limit section, then the self-crossing shares on the ``random`` set."""
    s = limits["settings"]
    sets = "; ".join(f"`{k}`: {v['note']}" for k, v in s["sets"].items())
    lines = [
        "## Targets with an in-limit pose (joint limits)",
        "",
        f"{s['n_per_set']} targets per set, each the tip of forward kinematics of random angles "
        f"within the limits (a pose within them exists by construction): {sets}. Every solver "
        "is given the set's limits (`joint_limits`); success = REACHED, tip and links within "
        "the bench's tolerance and every relative angle within its limits (to "
        f"{s['limit_tol_rad']:g} rad), measured here from the pose; false REACHED = REACHED "
        "but not a success; worst excess = the largest amount any returned angle leaves its "
        "limits (negative: all strictly inside).",
        "",
    ]
    lines += reporting.markdown_table(
        _LIMITS_HEADER,
        (
            [
                r["solver"], r["set"], r["n"], _pct(r["success"]), _pct(r["reached"]),
                _pct(r["within"]), _pct(r["false_reached"]),
                reporting.fmt(r["excess_max_deg"], ".3g"), reporting.fmt(r["t_median_ms"], ".3g"),
                ", ".join([f"{k} {v}" for k, v in sorted(r["statuses"].items())]
                          + ([f"raised {r['raised']}"] if r["raised"] else [])),
            ]
            for r in limits["rows"]
        ),
    )  # fmt: skip
    random_rows = [r for r in static_rows if r["set"] == "random" and "self_crossing" in r]
    if random_rows:
        lines += [
            "",
            "Self-crossing on the `random` static set (no limits): of the successful poses, "
            "the share in which two non-adjacent links cross, and in which their capsules of "
            "the harness's link radius touch.",
            "",
        ]
        lines += reporting.markdown_table(
            ("solver", "successes", "crossing", "touching"),
            (
                [r["solver"], _pct(r["success"]),
                 _pct(r["self_crossing"]) if r["success"] else "-",
                 _pct(r["self_touching"]) if r["success"] else "-"]
                for r in random_rows
            ),
        )  # fmt: skip
    return lines


def moving_figure(plot: Mapping[str, Any]) -> Any:
    """Relative joint angles along the plotted sweep, one panel per solver, shared axes."""
    names = list(plot["angles"])
    cols = max(1, min(3, len(names)))
    rows = max(1, math.ceil(len(names) / cols))
    fig = reporting.figure(figsize=(4.4 * cols, 3.4 * rows), layout="constrained")
    grid = fig.subplots(rows, cols, sharex=True, sharey=True, squeeze=False)
    axes = grid.ravel()
    for ax in axes[len(names) :]:
        ax.set_visible(False)
    for ax, name in zip(axes, names, strict=False):
        series = list(zip(*plot["angles"][name], strict=True))
        for j, values in enumerate(series):
            ax.plot(plot["distance"], values, lw=1.1, label=f"joint {j + 1}")
        ax.set_title(f"{name}: {plot['chain']} arm, {plot['path']}", fontsize=9)
        ax.xaxis.set_tick_params(labelbottom=True)
        ax.set_xlabel("base-target distance [link units]")
        ax.grid(True, alpha=0.3)
    for ax in grid[:, 0]:
        ax.set_ylabel("relative joint angle [deg]")
    axes[0].legend(fontsize=7, title="warm-started track", title_fontsize=7)
    return fig
