"""The result of many IK solves at once: one object holds the arrays, indexing gives one result.

Modelled on scipy's ``Rotation``: a :class:`BatchResult` holds N solves as arrays, ``len()``
is N, iterating yields one :class:`~bezier_ik.IKResult` per row, ``result[i]`` is row i's
``IKResult`` and ``result[a:b]`` (or a boolean mask, or an index array) is a smaller
``BatchResult``. Statuses and curve families are stored as small integer codes, so that a
million rows cost a few bytes each beyond the poses:

* ``status`` holds :data:`STATUS_CODES`: ``0`` REACHED, ``1`` UNREACHABLE, ``2`` BLOCKED,
  ``3`` NOT_CONVERGED (members added to :class:`~bezier_ik.Status` later take the next codes).
* ``curve_code`` indexes ``curve_names``: code ``0`` is ``None`` (no curve: a non-Bezier
  solver, or a family that could not hold the chain), then :data:`KNOWN_CURVES` in order, then
  any other family name in the order the rows first used it. ``curve`` decodes them.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .result import IKResult, Status

__all__ = ["KNOWN_CURVES", "STATUSES", "STATUS_CODES", "BatchArrays", "BatchResult", "CurveCodes"]

STATUSES: tuple[Status, ...] = (
    Status.REACHED,
    Status.UNREACHABLE,
    Status.BLOCKED,
    Status.NOT_CONVERGED,
    *(s for s in Status if s.name not in ("REACHED", "UNREACHABLE", "BLOCKED", "NOT_CONVERGED")),
)
"""Statuses by code: ``STATUSES[code]``; the first four codes are fixed (0-3)."""

STATUS_CODES: Mapping[Status, int] = {s: k for k, s in enumerate(STATUSES)}
"""Code of each status: ``STATUS_CODES[Status.REACHED] == 0``."""

KNOWN_CURVES: tuple[str, ...] = ("straight", "quadratic", "arc", "fold", "folded")
"""Curve families with fixed codes 1, 2, ... (code 0 is no curve); others are appended."""


_ARRAYS = ("joints", "status", "error", "link_error", "iterations", "clearance", "curve_code",
           "seconds", "control_points", "self_clearance")  # fmt: skip
# The per-row arrays, in the order of the attributes.


class CurveCodes:
    """Names to codes for one batch: ``None`` is 0, known families fixed, new ones appended."""

    def __init__(self) -> None:
        self.names: list[str | None] = [None, *KNOWN_CURVES]
        self._codes = {name: k for k, name in enumerate(self.names)}

    def code(self, name: str | None) -> int:
        """The code of ``name``, adding it if new."""
        found = self._codes.get(name)
        if found is None:
            if len(self.names) > np.iinfo(np.int8).max:
                raise RuntimeError(f"batch: more than 127 curve families, got {name!r}")
            found = self._codes[name] = len(self.names)
            self.names.append(name)
        return found


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Outcome of N IK solves, as arrays (read-only; indexing returns copies).

    Built by the batch solvers (:class:`BatchArrays`), which hand over their arrays: the
    constructor makes the arrays it is given read-only instead of copying them.

    Attributes:
        joints: New joint positions (N, m, 2) [link units]; ``joints[:, 0]`` is each base.
        status: Status codes (N,) int8, ``STATUSES[code]`` (see the module docstring).
        error: Tip-to-target distance (N,) [link units].
        link_error: Largest |link length - given length| per row (N,) [link units].
        iterations: Iterations per row (N,), counted as the solver documents.
        clearance: Smallest link-obstacle gap per row (N,) [link units]; ``inf`` without
            obstacles, negative on overlap.
        curve_code: Curve family codes (N,) int8 into ``curve_names``.
        curve_names: Family name of each code; ``curve_names[0]`` is ``None``.
        seconds: Wall time spent on each row (N,) [s]: measured per row by a row-by-row path;
            a vectorised path shares each step's time among the rows still active in it.
        control_points: The curve's control points (N, 3, 2) [link units], NaN where a row has
            none; ``None`` for solvers that have no curve.
        solver: Name of the solver, as ``IKResult.solver``.
        self_clearance: Smallest gap between non-adjacent link capsules per row (N,) [link
            units], as ``IKResult.self_clearance`` (``inf`` below three links); ``None`` only
            for results built without it.
    """

    joints: np.ndarray
    status: np.ndarray
    error: np.ndarray
    link_error: np.ndarray
    iterations: np.ndarray
    clearance: np.ndarray
    curve_code: np.ndarray
    curve_names: tuple[str | None, ...]
    seconds: np.ndarray
    control_points: np.ndarray | None = None
    solver: str = ""
    self_clearance: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.status)
        for name in _ARRAYS:
            value = getattr(self, name)
            if value is not None and len(value) != n:
                raise ValueError(
                    f"BatchResult.{name}: expected {n} rows (as status), got "
                    f"{len(getattr(self, name))}"
                )
        for name in _ARRAYS:
            value = getattr(self, name)
            if value is not None:
                value.setflags(write=False)  # taken over, not copied: N may be millions
        object.__setattr__(self, "curve_names", tuple(self.curve_names))

    # ------------------------------------------------------------------ derived arrays

    @property
    def reached(self) -> np.ndarray:
        """Whether each row is REACHED (N,) bool (a new array)."""
        return self.status == STATUS_CODES[Status.REACHED]

    @property
    def curve(self) -> np.ndarray:
        """Curve family name per row (N,) object array of ``str`` or ``None`` (a new array)."""
        return np.array(self.curve_names, dtype=object)[self.curve_code]

    @property
    def tips(self) -> np.ndarray:
        """End-effector positions (N, 2) [link units] (a copy)."""
        return self.joints[:, -1].copy()

    def statuses(self) -> list[Status]:
        """The statuses as :class:`~bezier_ik.Status` members, one per row."""
        return [STATUSES[code] for code in self.status.tolist()]

    def counts(self) -> dict[Status, int]:
        """How many rows ended with each status (statuses that occur)."""
        codes, counts = np.unique(self.status, return_counts=True)
        return {STATUSES[c]: int(k) for c, k in zip(codes.tolist(), counts.tolist(), strict=True)}

    def curve_counts(self) -> dict[str | None, int]:
        """How many rows each curve family placed (families that occur; ``None``: no curve)."""
        codes, counts = np.unique(self.curve_code, return_counts=True)
        return {
            self.curve_names[c]: int(k)
            for c, k in zip(codes.tolist(), counts.tolist(), strict=True)
        }

    # ------------------------------------------------------------------ container protocol

    def __len__(self) -> int:
        return len(self.status)

    def __iter__(self) -> Iterator[IKResult]:
        for i in range(len(self)):
            yield self[i]

    def __getitem__(self, index: int | slice | npt.ArrayLike) -> Any:
        """Row ``index`` as an :class:`~bezier_ik.IKResult`; a slice/mask/array as a batch.

        Raises:
            IndexError: An integer index out of range.
        """
        if isinstance(index, int | np.integer) and not isinstance(index, bool):
            return self._row(int(index))
        pick = index if isinstance(index, slice) else np.asarray(index)
        picked = {name: value[pick].copy() for name, value in self.arrays().items()}
        picked.setdefault("control_points", None)
        picked.setdefault("self_clearance", None)
        return BatchResult(**picked, curve_names=self.curve_names, solver=self.solver)

    def _row(self, i: int) -> IKResult:
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"BatchResult index: expected -{n} <= i < {n}, got {i}")
        points = None if self.control_points is None else self.control_points[i]
        if points is not None and np.isnan(points).any():
            points = None
        return IKResult(
            joints=self.joints[i],
            status=STATUSES[int(self.status[i])],
            error=float(self.error[i]),
            iterations=int(self.iterations[i]),
            link_error=float(self.link_error[i]),
            clearance=float(self.clearance[i]),
            control_points=points,
            curve=self.curve_names[int(self.curve_code[i])],
            solver=self.solver,
            self_clearance=math.inf if self.self_clearance is None else self.self_clearance[i],
        )

    def __repr__(self) -> str:
        counts = ", ".join(f"{s.value} {k}" for s, k in self.counts().items())
        return f"BatchResult(solver={self.solver!r}, n={len(self)}, {counts or 'empty'})"

    def arrays(self) -> dict[str, np.ndarray]:
        """Every per-row array by name (views; for ``np.savez`` and the like)."""
        return {name: getattr(self, name) for name in _ARRAYS if getattr(self, name) is not None}


class BatchArrays:
    """The writable arrays of N rows that a batch solver fills, then hands over as a result.

    Args:
        n: Rows.
        m: Joints per row.
        solver: Solver name for the result.
        control_points: Whether the solver has curves (else ``control_points`` is ``None``).
        curves: The name-to-code table; share one between the chunks of one batch so that their
            codes agree.
    """

    def __init__(
        self,
        n: int,
        m: int,
        *,
        solver: str,
        control_points: bool = True,
        curves: CurveCodes | None = None,
    ) -> None:
        self.solver = solver
        self.curves = CurveCodes() if curves is None else curves
        self.joints = np.full((n, m, 2), np.nan)
        self.status = np.full(n, -1, dtype=np.int8)
        self.error = np.full(n, np.nan)
        self.link_error = np.full(n, np.nan)
        self.iterations = np.zeros(n, dtype=np.int64)
        self.clearance = np.full(n, np.nan)
        self.curve_code = np.zeros(n, dtype=np.int8)
        self.seconds = np.zeros(n)
        self.control_points = np.full((n, 3, 2), np.nan) if control_points else None
        self.self_clearance = np.full(n, np.nan)

    def __len__(self) -> int:
        return len(self.status)

    def store(self, start: int, part: BatchArrays) -> None:
        """Copy the rows of ``part`` (same curve table) into rows ``start``, ``start + 1``, ..."""
        if part.curves is not self.curves:
            raise ValueError("BatchArrays.store: expected a part sharing this batch's curve table")
        rows = slice(start, start + len(part))
        self.solver = part.solver
        for name in _ARRAYS:
            target = getattr(self, name)
            if target is not None:
                target[rows] = getattr(part, name)

    def put(self, i: int, result: IKResult, seconds: float) -> None:
        """Store one solver result as row ``i``."""
        self.joints[i] = result.joints
        self.status[i] = STATUS_CODES[result.status]
        self.error[i] = result.error
        self.link_error[i] = result.link_error
        self.iterations[i] = result.iterations
        self.clearance[i] = result.clearance
        self.self_clearance[i] = result.self_clearance
        self.curve_code[i] = self.curves.code(result.curve)
        self.seconds[i] = seconds
        self.solver = result.solver or self.solver  # the solver's own name for itself
        if self.control_points is not None and result.control_points is not None:
            self.control_points[i] = result.control_points

    def result(self) -> BatchResult:
        """The filled rows as a read-only :class:`BatchResult` (these arrays, not copies).

        Raises:
            RuntimeError: A row was left unfilled (a solver bug, never bad input).
        """
        unfilled = np.flatnonzero(self.status < 0)
        if unfilled.size:
            raise RuntimeError(f"batch: rows {unfilled[:5].tolist()} were never solved")
        return BatchResult(
            joints=self.joints,
            status=self.status,
            error=self.error,
            link_error=self.link_error,
            iterations=self.iterations,
            clearance=self.clearance,
            curve_code=self.curve_code,
            curve_names=tuple(self.curves.names),
            seconds=self.seconds,
            control_points=self.control_points,
            solver=self.solver,
            self_clearance=self.self_clearance,
        )
