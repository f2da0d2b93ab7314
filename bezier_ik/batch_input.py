"""A batch's input, validated: start pose(s), targets, obstacles; rows in chunks.

Validation happens once per batch, in numpy, chunk by chunk; a bad row is worded by the same
checks :func:`bezier_ik.solve` uses (so the error class and message are the same), with
``row i:`` in front and the row kept as the error's ``row`` attribute.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .chain import _MIN_LINK_FRACTION, as_point, chain_and_lengths
from .errors import BezierIKError, InvalidChainError, InvalidTargetError
from .obstacles import Obstacle
from .problem import make_problem

__all__ = ["BatchInput", "Chunk", "row_error", "validate_batch"]

_ONE_LINK = ((0.0, 0.0), (0.0, 1.0))  # a chain to check obstacles on when rows have their own


@dataclass(frozen=True)
class Chunk:
    """Validated rows ``start .. start + len - 1`` of a batch.

    Attributes:
        start: Index of the first row in the batch.
        joints: Start poses (k, m, 2) [link units] (a broadcast view when one pose is shared).
        targets: Targets (k, 2) [link units].
        shared: Whether every row starts from the same pose (``joints[0]``).
        lengths: Link lengths (k, m-1) [link units], or (m-1,) of the shared chain.
        obstacles: The batch's validated obstacles.
        link_radius: Link capsule radius [link units].
    """

    start: int
    joints: np.ndarray
    targets: np.ndarray
    shared: bool
    lengths: np.ndarray
    obstacles: tuple[Obstacle, ...]
    link_radius: float

    def __len__(self) -> int:
        return len(self.targets)


def row_error(exc: BezierIKError, row: int) -> BezierIKError:
    """The same error, its message prefixed with the batch row (kept as ``.row``)."""
    again = type(exc)(f"row {row}: {exc}", *(getattr(exc, f) for f in exc._fields))
    again.row = row  # type: ignore[attr-defined]
    return again


@dataclass(frozen=True)
class BatchInput:
    """A validated batch: start pose(s), targets, obstacles (see :func:`solve_batch`)."""

    joints: np.ndarray
    targets: np.ndarray
    shared: bool
    lengths: np.ndarray | None
    obstacles: tuple[Obstacle, ...]
    link_radius: float

    def __len__(self) -> int:
        return len(self.targets)

    @property
    def n_joints(self) -> int:
        """Joints per row (m)."""
        return self.joints.shape[-2]

    def chunk(self, start: int, stop: int) -> Chunk:
        """Rows ``start:stop`` as a :class:`Chunk`."""
        targets = self.targets[start:stop]
        if self.shared:
            joints = np.broadcast_to(self.joints, (len(targets), *self.joints.shape))
            lengths = self.lengths
        else:
            joints = self.joints[start:stop]
            lengths = np.hypot(*np.moveaxis(np.diff(joints, axis=1), -1, 0))
        return Chunk(start, joints, targets, self.shared, lengths, self.obstacles, self.link_radius)

    def chunks(self, size: int) -> Iterator[Chunk]:
        """The batch in order, in chunks of at most ``size`` rows."""
        for start in range(0, len(self), size):
            yield self.chunk(start, min(start + size, len(self)))


def _as_targets(targets: npt.ArrayLike) -> np.ndarray:
    try:
        array = np.asarray(targets, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidTargetError(
            f"targets: expected an (N, 2) array of numbers, got {type(targets).__name__} ({exc})",
            targets,
        ) from None
    if array.ndim != 2 or array.shape[1] != 2:
        raise InvalidTargetError(
            f"targets: expected shape (N, 2), one 2-D point per row, got shape {array.shape}"
            + (" (for one target use solve, or wrap it: [target])" if array.shape == (2,) else ""),
            targets,
        )
    return array


def _as_poses(joints: npt.ArrayLike, n: int) -> tuple[np.ndarray, bool]:
    try:
        array = np.asarray(joints, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidChainError(
            f"joints: expected an (m, 2) or (N, m, 2) array of numbers, got "
            f"{type(joints).__name__} ({exc})",
            joints,
        ) from None
    if array.ndim == 2:
        return chain_and_lengths(array)[0], True  # one pose: the same checks (and errors) as solve
    if array.ndim != 3 or array.shape[2] != 2 or array.shape[0] != n or array.shape[1] < 2:
        raise InvalidChainError(
            f"joints: expected shape (m, 2) (one start pose for every row) or ({n}, m, 2) with "
            f"m >= 2 (one per target row), got shape {array.shape}",
            joints,
        )
    return array, False


def _check_rows(batch: BatchInput, start: int, stop: int) -> None:
    """Find the first bad row of ``start:stop`` in numpy, then let solve's checks word it."""
    targets = batch.targets[start:stop]
    bad = ~np.isfinite(targets).all(axis=1)
    if not batch.shared:
        poses = batch.joints[start:stop]
        finite = np.isfinite(poses).all(axis=(1, 2))
        with np.errstate(invalid="ignore", over="ignore"):
            links = np.hypot(*np.moveaxis(np.diff(poses, axis=1), -1, 0))
            scale = np.maximum(np.abs(poses).max(axis=(1, 2)), links.sum(axis=1))
            scale = np.maximum(scale, 1.0)
            # A hair looser than chain_and_lengths: a row flagged here is re-checked by it.
            short = (links <= _MIN_LINK_FRACTION * scale[:, None] * (1 + 1e-9)).any(axis=1)
        bad |= ~finite | short
    for i in np.flatnonzero(bad).tolist():
        row = start + i
        try:  # in solve's order: the chain, then the target
            if not batch.shared:
                chain_and_lengths(batch.joints[row])
            as_point(batch.targets[row])
        except BezierIKError as exc:
            raise row_error(exc, row) from None


def validate_batch(
    joints: npt.ArrayLike,
    targets: npt.ArrayLike,
    obstacles: Iterable[object] | None,
    link_radius: float,
    *,
    chunk_size: int,
) -> BatchInput:
    """Check a batch's arrays, obstacles and radius, every row (chunk by chunk, in numpy).

    Raises:
        BezierIKError: The error :func:`bezier_ik.solve` raises for the same input; for a bad
            row, its message starts with ``row i:``.
    """
    points = _as_targets(targets)
    poses, shared = _as_poses(joints, len(points))
    # Obstacles and the link radius: make_problem's own checks, once for the whole batch (on
    # the shared pose, whose lengths it gives exactly as solve computes them).
    problem = make_problem(poses if shared else _ONE_LINK, (0.0, 0.0), obstacles, link_radius)
    lengths = problem.lengths if shared else None
    batch = BatchInput(poses, points, shared, lengths, problem.obstacles, problem.link_radius)
    for start in range(0, len(batch), chunk_size):
        _check_rows(batch, start, min(start + chunk_size, len(batch)))
    return batch
