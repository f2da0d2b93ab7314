"""The result of an IK solve: plain data, with an explicit status."""

from __future__ import annotations

import enum
import types
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["IKResult", "Status"]


class Status(enum.Enum):
    """How a solve ended.

    Attributes:
        REACHED: The tip is on the target within the solver's tolerance, every link keeps its
            length, no two non-adjacent links overlap, every joint angle is within its
            ``joint_limits`` (when given) and, with obstacles, the pose keeps the required
            clearance from them (:mod:`bezier_ik.admissible`).
        UNREACHABLE: The target lies outside the chain's workspace (beyond its length, or inside
            the inner disc of a chain with a dominant link). The pose is the closest one.
        BLOCKED: The tip reaches, but no admissible pose was found (free of obstacles and of
            itself, within the joint limits); the pose is the least-violating one found and
            ``info["reason"]`` says why (a failed check starts "collision:",
            "self-collision:" or "joint limits:").
        NOT_CONVERGED: The iteration budget ran out before the tolerance was met.
    """

    REACHED = "reached"
    UNREACHABLE = "unreachable"
    BLOCKED = "blocked"
    NOT_CONVERGED = "not_converged"


def _frozen_array(value: Any, dtype: type = float) -> np.ndarray:
    array = np.array(value, dtype=dtype, copy=True)
    array.setflags(write=False)
    return array


_SCALARS = (float, int, str, bool, type(None))


def _freeze(value: Any) -> Any:
    """Read-only deep copy of solver extras: arrays, mappings and sequences inside ``info``."""
    kind = type(value)
    if kind in _SCALARS:
        return value
    # Exact types first: ``isinstance`` against the Mapping ABC costs a microsecond, and this
    # runs on every solve (a dict of scalars and short tuples of floats, as a rule).
    if kind is tuple:
        for v in value:
            if type(v) not in _SCALARS:
                break
        else:
            return value
    if kind is dict:
        return types.MappingProxyType(_frozen_items(value))
    if isinstance(value, np.ndarray):
        return _frozen_array(value, value.dtype.type)
    if isinstance(value, Mapping):
        # Scalars, the common values, are kept without a call (this runs on every solve).
        scalars = _SCALARS
        return types.MappingProxyType(
            {k: v if type(v) in scalars else _freeze(v) for k, v in value.items()}
        )
    if isinstance(value, list | tuple):
        if type(value) is tuple and all(type(v) in _SCALARS for v in value):
            return value  # already immutable all the way down (the common case: short tuples)
        return tuple([_freeze(v) for v in value])
    return value


def _frozen_items(value: dict[str, Any]) -> dict[str, Any]:
    """A dict's items frozen by :func:`_freeze`.

    Scalars and tuples of scalars (a solve's usual values) are kept without a call.
    """
    scalars = _SCALARS
    out = {}
    for k, v in value.items():
        kind = type(v)
        if kind in scalars:
            out[k] = v
        elif kind is tuple:
            for item in v:
                if type(item) not in scalars:
                    out[k] = _freeze(v)
                    break
            else:
                out[k] = v
        else:
            out[k] = _freeze(v)
    return out


def _thaw(value: Any) -> Any:
    """Plain (picklable) copy of a frozen value."""
    if isinstance(value, np.ndarray):
        return np.array(value)
    if isinstance(value, Mapping):
        return {k: _thaw(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return tuple(_thaw(v) for v in value)
    return value


_INF = float("inf")
_NO_INFO: Mapping[str, Any] = types.MappingProxyType({})
"""``info``'s default: frozen into a new empty mapping, as ``field(default_factory=dict)``."""


@dataclass(frozen=True, init=False)
class IKResult:
    """Outcome of one IK solve. Owns its arrays (read-only copies, never views of inputs).

    Attributes:
        joints: New joint positions, shape (m, 2) [link units]; row 0 is the base.
        status: How the solve ended.
        error: Distance from the tip to the target [link units].
        iterations: Iterations spent, counted the way each solver documents.
        link_error: Largest |link length - given length| of the returned pose [link units].
        clearance: Smallest gap between a link capsule and an obstacle [link units];
            negative when they overlap, ``inf`` without obstacles.
        control_points: Control points (3, 2) of the curve the joints lie on, for Bezier
            solvers; ``None`` otherwise.
        curve: Which curve family produced the pose (for example ``"quadratic"``, ``"arc"``,
            ``"fold"``), ``None`` for non-Bezier solvers.
        solver: Name of the solver that produced the result.
        info: Solver-specific extras (read-only mapping), such as search attempts, and
            ``"reason"`` for a ``BLOCKED`` status.
        self_clearance: Smallest gap between two non-adjacent link capsules [link units]
            (adjacent links share a joint and never count); 0 when two segments cross or
            touch (``link_radius`` 0), negative when capsules overlap, ``inf`` for chains of
            fewer than three links. Kept apart from ``clearance``, which stays the
            link-obstacle gap.
    """

    joints: np.ndarray
    status: Status
    error: float
    iterations: int
    link_error: float = 0.0
    clearance: float = float("inf")
    control_points: np.ndarray | None = None
    curve: str | None = None
    solver: str = ""
    info: Mapping[str, Any] = field(default_factory=dict)
    self_clearance: float = float("inf")

    def __init__(
        self,
        joints: np.ndarray,
        status: Status,
        error: float,
        iterations: int,
        link_error: float = 0.0,
        clearance: float = _INF,
        control_points: np.ndarray | None = None,
        curve: str | None = None,
        solver: str = "",
        info: Mapping[str, Any] = _NO_INFO,
        self_clearance: float = _INF,
    ) -> None:
        # Frozen: every field is set once, converted, in one update of the instance dict (the
        # generated __init__ would set each field apart first; every solve builds a result).
        self.__dict__.update(
            joints=_frozen_array(joints),
            status=status,
            error=float(error),
            iterations=int(iterations),
            link_error=float(link_error),
            clearance=float(clearance),
            control_points=None if control_points is None else _frozen_array(control_points),
            curve=curve,
            solver=solver,
            info=_freeze(info),
            self_clearance=float(self_clearance),
        )

    def __reduce__(self) -> tuple[Any, tuple[Any, ...]]:
        # The read-only info mapping does not pickle; rebuild from a plain dict (processes).
        return (
            IKResult,
            (
                np.array(self.joints),
                self.status,
                self.error,
                self.iterations,
                self.link_error,
                self.clearance,
                None if self.control_points is None else np.array(self.control_points),
                self.curve,
                self.solver,
                _thaw(self.info),
                self.self_clearance,
            ),
        )

    @property
    def reached(self) -> bool:
        """Whether the status is :attr:`Status.REACHED`."""
        return self.status is Status.REACHED

    @property
    def tip(self) -> np.ndarray:
        """The end-effector position (a copy) [link units]."""
        return self.joints[-1].copy()
