"""The batch section of the bench report: one table of solves per second per batch size.

The data is ``report["batch"]``, what :func:`sim.studies.bench_batch.run_batch_bench` returns;
``bench.json`` keeps every number exactly. No MuJoCo.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from . import common as reporting

__all__ = ["UNITS", "markdown_section"]

UNITS = {
    "batch.n": "rows",
    "batch.seconds": "s",
    "batch.rate": "solves/s",
    "batch.cpu_seconds": "s (CPU time of the process)",
    "batch.cpu_rate": "solves/s (per CPU second)",
    "batch.reached": "fraction of n",
    "batch.iterations_mean": "iterations",
    "batch.iterations_max": "iterations",
    "batch.ratios": "ratio of rates",
}
"""Units of the batch section's numbers in ``bench.json`` (under ``batch.sizes[].rows``)."""

_HEADER = (
    "N",
    "solve_batch [solves/s]",
    "loop [solves/s]",
    "fabrik_batch 1e-6 [solves/s]",
    "fabrik_batch 5e-12 [solves/s]",
    "batch / loop",
    "batch / fabrik 1e-6",
    "batch / fabrik 5e-12",
    "reached: batch, loop, fabrik 1e-6, fabrik 5e-12",
    "batch rows vectorised",
    "solve_batch CPU [solves/s]",
    "batch / loop (CPU)",
)


def _rate(value: float) -> str:
    return f"{value:.3g}"


def markdown_section(batch: Mapping[str, Any]) -> list[str]:
    """Lines of the section: what was measured, then the table."""
    s = batch["settings"]
    rows = []
    for entry in batch["sizes"]:
        order = entry["rows"]  # solve_batch, loop, fabrik_batch 1e-6, fabrik_batch 5e-12
        ratio = entry["ratios"]
        rows.append(
            [
                entry["n"],
                *(_rate(r["rate"]) for r in order),
                f"{ratio['batch_over_loop']:.2f}",
                f"{ratio['batch_over_fabrik_default']:.2f}",
                f"{ratio['batch_over_fabrik_same_tol']:.2f}",
                ", ".join(f"{100 * r['reached']:.1f} %" for r in order),
                f"{100 * order[0].get('vectorised', 0.0):.1f} %",
                _rate(order[0]["cpu_rate"]),
                f"{ratio['batch_over_loop_cpu']:.2f}",
            ]
        )
    loop_rows = s["loop_rows"]
    return [
        "## Batch solving (many targets at once)",
        "",
        f"Targets {s['targets']} (seed {s['seed']}); one wall-clock measurement per call, "
        f"validation and result included. `solve_batch`: `bezier_ik.solve_batch` on N rows "
        f"(backends: {', '.join(s['bezier_backends'])}, then the reference path, `solve` row by "
        "row, for the rows they leave: blends, bridge folds, rows near a status threshold); "
        "loop: `bezier_ik.solve` called per "
        f"target, timed on min(N, {loop_rows}) rows; `fabrik_batch`: the numpy batch FABRIK at "
        "its default tolerance (1e-6) and at the Bezier solver's (5e-12). Ratios are rates "
        "measured in this run; the CPU columns divide by the process's CPU time instead (one "
        "thread: the rate on a core of its own, steadier on a shared machine).",
        "",
        *reporting.markdown_table(_HEADER, rows),
    ]
