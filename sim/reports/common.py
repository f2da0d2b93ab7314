"""What every report of the harness shares: machine description, JSON, CSV, markdown, figures.

The trials, compare, bench and paper reports each write markdown for people, CSV/JSON for
programs and PNG figures; the writers here keep those formats the same across reports. No
MuJoCo (``bezier-ik bench`` uses it too).
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..records import jsonable

__all__ = ["figure", "fmt", "markdown_table", "write_csv", "write_json"]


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


def figure(**kwargs: Any) -> Any:
    """A matplotlib ``Figure`` on its own Agg canvas (``Figure(**kwargs)``).

    A bare Figure keeps pyplot's global state (and any GUI backend) out of the harness.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415
    from matplotlib.figure import Figure  # noqa: PLC0415

    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig
