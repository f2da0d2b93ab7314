"""What every record of the harness carries: the machine it ran on, and JSON-ready data.

Studies put :func:`machine_info` into their results; reports and streams write
:func:`jsonable` data. numpy only.
"""

from __future__ import annotations

import math
import os
import platform
from collections.abc import Mapping
from typing import Any

import numpy as np

from bezier_ik.obstacles import Capsule

__all__ = ["jsonable", "machine_info"]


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
