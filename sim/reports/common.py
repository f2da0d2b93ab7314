"""What every report of the harness shares: machine description, JSON, CSV, markdown, figures.

The trials, compare, bench and paper reports each write markdown for people, CSV/JSON for
programs and PNG figures; the writers here keep those formats the same across reports. Every
file is written atomically (:func:`atomic_path`: a temporary name in the same folder, then one
rename), and a report's files land together through an :class:`OutputSet`, which also removes
the files of the previous report of its kind in that folder (the rule is in :mod:`sim._files`).
No MuJoCo (``bezier-ik bench`` uses it too).
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from .._files import OutputSet, atomic_path, write_text
from ..records import jsonable

__all__ = [
    "OutputSet",
    "atomic_path",
    "figure",
    "fmt",
    "link",
    "markdown_table",
    "save_figure",
    "write_csv",
    "write_json",
    "write_text",
]



def write_json(payload: Any, path: str | os.PathLike[str], *, indent: int = 2) -> Path:
    """Write :func:`jsonable` of ``payload`` to ``path`` atomically (UTF-8, trailing newline)."""
    return write_text(path, json.dumps(jsonable(payload), indent=indent) + "\n")


def write_csv(
    rows: Iterable[Mapping[str, Any]],
    path: str | os.PathLike[str],
    fields: Sequence[str] | None = None,
    *,
    units: Mapping[str, str] | None = None,
) -> Path:
    """Write one CSV row per mapping, atomically; numbers are written exactly (``repr``).

    Args:
        rows: The rows.
        path: Output file.
        fields: Columns, in order; keys outside them are left out. Default: every key of every
            row, in order of first appearance.
        units: Unit per field: its header cell reads ``field [unit]``.

    Returns:
        ``path``.
    """
    rows = list(rows)
    if fields is None:
        fields = list(dict.fromkeys(key for row in rows for key in row))
    units = units or {}
    header = [f"{f} [{units[f]}]" if f in units else f for f in fields]
    with atomic_path(path) as temporary, temporary.open("w", newline="", encoding="utf-8") as out:
        writer = csv.writer(out)
        writer.writerow(header)
        writer.writerows([row.get(f, "") for f in fields] for row in rows)
    return Path(path)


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


def save_figure(fig: Any, path: str | os.PathLike[str], *, dpi: float = 110) -> Path:
    """Save a matplotlib figure to ``path`` atomically (format from the suffix); returns it."""
    with atomic_path(path) as temporary:
        fig.savefig(temporary, dpi=dpi)
    return Path(path)


def link(relative: str, text: str | None = None) -> str:
    """Markdown for a file, by its path relative to the report: images embedded, others linked."""
    label = text or relative
    image = relative.lower().endswith((".png", ".gif"))
    return f"![{label}]({relative})" if image else f"[{label}]({relative})"
