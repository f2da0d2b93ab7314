"""What every report of the harness shares: machine description, JSON, CSV and markdown tables.

The trials, compare, bench and paper reports each write markdown for people and CSV/JSON for
programs; the writers here keep those formats the same across reports. numpy only (no MuJoCo):
``bezier-ik bench`` uses it too.
"""

from __future__ import annotations

import csv
import json
import math
import os
import platform
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bezier_ik.obstacles import Capsule

__all__ = [
    "PAPER_MEAN_ERROR",
    "PAPER_MEAN_TIME",
    "fmt",
    "jsonable",
    "machine_info",
    "markdown_table",
    "write_csv",
    "write_json",
]

PAPER_MEAN_TIME = 0.0019
"""The paper's average convergence time over its 100 tests [s] (abstract)."""
PAPER_MEAN_ERROR = 5.0180e-4
"""The paper's average end-effector to target distance over its 100 tests (abstract; it says
mm, for unit links) [link units]."""


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            for line in handle:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info(**extra: Any) -> dict[str, Any]:
    """Platform, CPU model and logical core count, Python and numpy versions.

    Args:
        **extra: More entries (library versions, the date) appended after those.

    Returns:
        A JSON-ready mapping: ``platform``, ``cpu``, ``cpu_count``, ``python``, ``numpy``, then
        ``extra``.
    """
    return {
        "platform": platform.platform(),
        "cpu": _cpu_model(),
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        **extra,
    }


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON data.

    Mappings become dicts with string keys, tuples and lists lists, arrays and numpy scalars
    Python numbers, capsules ``{"a", "b", "radius"}``, and non-finite floats ``None`` (JSON has
    no NaN or infinity).
    """
    if isinstance(value, Capsule):
        return {"a": value.a.tolist(), "b": value.b.tolist(), "radius": float(value.radius)}
    if isinstance(value, np.ndarray | np.generic):
        return jsonable(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    return value


def write_json(payload: Any, path: str | os.PathLike[str], *, indent: int = 2) -> Path:
    """Write :func:`jsonable` of ``payload`` to ``path`` (UTF-8, trailing newline)."""
    path = Path(path)
    path.write_text(json.dumps(jsonable(payload), indent=indent) + "\n", encoding="utf-8")
    return path


def write_csv(
    rows: Iterable[Mapping[str, Any]],
    path: str | os.PathLike[str],
    fields: Sequence[str] | None = None,
) -> Path:
    """Write one CSV row per mapping.

    Args:
        rows: The rows.
        path: Output file.
        fields: Columns, in order; keys outside them are left out. Default: every key of every
            row, in order of first appearance.

    Returns:
        ``path``.
    """
    rows = list(rows)
    if fields is None:
        fields = list(dict.fromkeys(key for row in rows for key in row))
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(fields), extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
    return path


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    """Lines of a markdown table: the header, the separator, one line per row of cells."""

    def line(cells: Sequence[Any]) -> str:
        return "| " + " | ".join(str(c) for c in cells) + " |"

    return [line(header), "|" + "---|" * len(header), *(line(row) for row in rows)]


def fmt(value: float | None, spec: str = ".2e") -> str:
    """``format(value, spec)``, or ``"-"`` for ``None``, NaN and infinity."""
    if value is None or not math.isfinite(value):
        return "-"
    return format(value, spec)
