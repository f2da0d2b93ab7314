"""FABRIK over many rows at once in numpy: the fair peer of the batch Bezier solver.

The same iteration as :func:`bezier_ik.fabrik` (a forward pass from the tip pinned on the
target, a backward pass from the pinned base, each link kept at its length), the same
tolerance (default 2e-7 of the chain's length), the same stopping rules (tolerance met,
``max_iter`` spent, or a stall: an iteration that changes the error by less than 1e-13 of the
chain's length) and the same statuses, vectorised over rows: each numpy operation moves one
joint of every row still iterating. Rows leave the working arrays as soon as they stop, so the
rows that need 1,000 iterations near full reach do not drag the converged ones along.

Targets at or beyond full reach get the stretched pose without iterating, as in ``fabrik``.
Obstacles are not avoided, only measured (a reached pose that collides is BLOCKED). Row by
row the answers agree with ``fabrik``'s to rounding (numpy's ``hypot`` for Python's); rows
within 1e-9 of full reach take their distance and length from ``fabrik``'s own validation, so
that the stretched-or-iterate decision is the same.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from .batch import DEFAULT_CHUNK_SIZE, solve_with
from .batch_input import Chunk
from .batch_measure import measure, self_clearances, status_codes
from .batch_result import BatchArrays, BatchResult
from .fabrik import _STALL_FRACTION, fabrik
from .problem import BASELINE_TOL, make_problem

__all__ = ["fabrik_batch", "fabrik_rows"]


class _Rows:
    """The working state of the rows still iterating: joint columns (m, a) and per-row values."""

    def __init__(self, xs: np.ndarray, ys: np.ndarray, values: dict[str, Any]) -> None:
        self.xs, self.ys = xs, ys
        self.values = values  # arrays of length a (per row) or scalars (shared)

    def __len__(self) -> int:
        return self.xs.shape[1]

    def keep(self, mask: np.ndarray) -> None:
        """Drop the rows where ``mask`` is False."""
        self.xs, self.ys = self.xs[:, mask], self.ys[:, mask]
        for name, value in self.values.items():
            if isinstance(value, np.ndarray) and value.ndim and value.shape[-1] == len(mask):
                self.values[name] = value[..., mask]


def _pass(
    xs: np.ndarray,
    ys: np.ndarray,
    order: range,
    step: int,
    lengths: Any,
    px: np.ndarray,
    py: np.ndarray,
    buf: tuple[np.ndarray, ...],
) -> None:
    """One FABRIK pass: joint ``i`` moves onto the line to the joint just placed, a link away.

    ``step`` is -1 for the forward pass (joint i follows joint i+1, link i) and +1 for the
    backward one (joint i+1 follows joint i, link i); ``order`` lists the moving joints.
    """
    dx, dy, r, t = buf
    for j in order:
        link = j if step < 0 else j - 1
        length = lengths[link]
        np.subtract(xs[j], px, out=dx)
        np.subtract(ys[j], py, out=dy)
        # sqrt(dx^2 + dy^2) rather than np.hypot, which is ~8x slower on long arrays here; the
        # overflow hypot guards against cannot happen (coordinates stay within the chain's reach).
        np.multiply(dx, dx, out=r)
        np.multiply(dy, dy, out=t)
        np.add(r, t, out=r)
        np.sqrt(r, out=r)
        zero = None
        if not r.all():  # coincident joints: fabrik steps up by the link length
            zero = r == 0.0
            r[zero] = 1.0
        np.divide(length, r, out=r)
        np.multiply(dx, r, out=dx)
        np.multiply(dy, r, out=dy)
        np.add(px, dx, out=xs[j])
        np.add(py, dy, out=ys[j])
        if zero is not None:
            ys[j][zero] += length[zero] if isinstance(length, np.ndarray) else length
        px, py = xs[j], ys[j]


def _iterate(rows: _Rows, max_iter: int, done: Any) -> None:
    """Iterate every row until it stops; ``done(rows, finished, iterations)`` takes them out."""
    v = rows.values
    n = rows.xs.shape[0] - 1
    v["error"] = np.hypot(rows.xs[n] - v["tx"], rows.ys[n] - v["ty"])
    finished = v["error"] <= v["tol"]
    clock = time.perf_counter
    scratch = np.empty((4, len(rows)))
    for iteration in range(max_iter + 1):
        if iteration == max_iter:
            finished[:] = True  # the budget is spent: every row left stops here
        if finished.any():
            done(rows, finished, iteration)
            rows.keep(~finished)
            if not len(rows):
                return
        began = clock()
        v = rows.values
        a = len(rows)
        buf = tuple(scratch[:, :a])
        xs, ys = rows.xs, rows.ys
        xs[n], ys[n] = v["tx"], v["ty"]
        _pass(xs, ys, range(n - 1, -1, -1), -1, v["lengths"], xs[n], ys[n], buf)
        xs[0], ys[0] = v["bx"], v["by"]
        _pass(xs, ys, range(1, n + 1), +1, v["lengths"], xs[0], ys[0], buf)
        new = np.hypot(xs[n] - v["tx"], ys[n] - v["ty"])
        stalled = (new > v["tol"]) & (np.abs(new - v["error"]) <= v["stall"])
        v["error"] = new
        finished = (new <= v["tol"]) | stalled
        v["seconds"] += (clock() - began) / a


def _geometry(chunk: Chunk, rows: np.ndarray) -> dict[str, Any]:
    """Per-row distance, chain length, inner radius and tolerance inputs of the rows."""
    targets = chunk.targets[rows]
    base = chunk.joints[rows, 0] if not chunk.shared else chunk.joints[0, 0]
    offset = targets - base
    distance = np.hypot(offset[:, 0], offset[:, 1])
    if chunk.shared:
        values = chunk.lengths.tolist()
        total = np.full(len(rows), math.fsum(values))  # make_problem's own sum
        r_min = np.full(len(rows), max(0.0, 2.0 * max(values) - total[0]))
        lengths: Any = values
    else:
        lengths = chunk.lengths[rows].T  # (n, a)
        total = lengths.sum(axis=0)
        r_min = np.maximum(0.0, 2.0 * lengths.max(axis=0) - total)
    # On the stretched-or-iterate edge, one ulp decides: take fabrik's own numbers there.
    for i in np.flatnonzero(np.abs(distance - total) <= 1e-9 * total).tolist():
        problem = make_problem(chunk.joints[rows[i]], targets[i])
        distance[i], total[i], r_min[i] = problem.distance, problem.total, problem.r_min
    return {
        "targets": targets,
        "distance": distance,
        "total": total,
        "r_min": r_min,
        "lengths": lengths,
        "offset": offset,
    }


def fabrik_rows(
    chunk: Chunk, rows: np.ndarray, out: BatchArrays, options: Mapping[str, Any]
) -> np.ndarray:
    """The vectorised FABRIK backend: solves every row given (see :data:`bezier_ik.batch.Backend`).

    Returns:
        ``rows``: all of them are solved.
    """
    began = time.perf_counter()
    tol_option = options.get("tol")
    max_iter = int(options.get("max_iter", 2000))
    g = _geometry(chunk, rows)
    total, distance = g["total"], g["distance"]
    tol = BASELINE_TOL * total if tol_option is None else np.full(len(rows), float(tol_option))
    joints = np.array(chunk.joints[rows], dtype=float)  # (k, m, 2), writable
    iterations = np.zeros(len(rows), dtype=np.int64)
    seconds = np.zeros(len(rows))
    error = np.zeros(len(rows))
    far = distance >= total
    if far.any():  # the stretched pose, toward the target: exact, no iteration
        direction = g["offset"][far] / distance[far, None]
        given = _given_lengths(chunk, rows)
        reach = np.cumsum(given if chunk.shared else given[far], axis=-1)
        joints[far, 1:] = joints[far, :1] + reach[..., None] * direction[:, None]
    inner = np.flatnonzero(~far)
    if inner.size:
        _solve_inner(chunk, joints, inner, g, tol, max_iter, iterations, seconds, error)
    err, drift, gap = measure(
        joints, g["targets"], _given_lengths(chunk, rows), chunk.obstacles, chunk.link_radius
    )
    unreachable = np.where(far, distance - total > tol, g["r_min"] - distance > tol)
    converged = far | (error <= tol)
    out.joints[rows] = joints
    # The acceptance rule's self checks (bezier_ik.admissible): no two non-adjacent links
    # touch, and on chains of three or more links the target is not within two link radii of
    # the base (the first and last links would touch whatever the pose).
    self_gap = self_clearances(joints, chunk.link_radius)
    touching = (joints.shape[1] >= 4) & (distance <= 2.0 * chunk.link_radius)
    out.status[rows] = status_codes(
        err, drift, gap, tol, unreachable=unreachable, converged=converged,
        self_gap=self_gap, touching=touching,
    )  # fmt: skip
    out.error[rows], out.link_error[rows], out.clearance[rows] = err, drift, gap
    out.self_clearance[rows] = self_gap
    out.iterations[rows] = iterations
    out.curve_code[rows] = out.curves.code(None)
    share = (time.perf_counter() - began - seconds.sum()) / len(rows)
    out.seconds[rows] = seconds + share  # setup and measuring, shared evenly
    out.solver = "fabrik"
    return rows


def _given_lengths(chunk: Chunk, rows: np.ndarray) -> np.ndarray:
    return chunk.lengths if chunk.shared else chunk.lengths[rows]


def _solve_inner(
    chunk: Chunk,
    joints: np.ndarray,
    inner: np.ndarray,
    g: dict[str, Any],
    tol: np.ndarray,
    max_iter: int,
    iterations: np.ndarray,
    seconds: np.ndarray,
    error: np.ndarray,
) -> None:
    """Iterate the rows ``inner`` (indices into ``joints``) in place."""
    shared_tol = chunk.shared and np.all(tol[inner] == tol[inner[0]])
    values: dict[str, Any] = {
        "tx": g["targets"][inner, 0].copy(),
        "ty": g["targets"][inner, 1].copy(),
        "bx": joints[inner, 0, 0].copy(),
        "by": joints[inner, 0, 1].copy(),
        "lengths": g["lengths"] if chunk.shared else g["lengths"][:, inner],
        "tol": float(tol[inner[0]]) if shared_tol else tol[inner],
        "stall": _STALL_FRACTION * g["total"][inner],
        "seconds": np.zeros(inner.size),
        "index": inner,
    }
    rows = _Rows(joints[inner, :, 0].T.copy(), joints[inner, :, 1].T.copy(), values)

    def done(state: _Rows, finished: np.ndarray, iteration: int) -> None:
        where = state.values["index"][finished]
        joints[where, :, 0] = state.xs[:, finished].T
        joints[where, :, 1] = state.ys[:, finished].T
        iterations[where] = iteration
        seconds[where] = state.values["seconds"][finished]
        error[where] = state.values["error"][finished]

    _iterate(rows, max_iter, done)


def fabrik_batch(
    joints: npt.ArrayLike,
    targets: npt.ArrayLike,
    *,
    obstacles: Iterable[object] = (),
    link_radius: float = 0.0,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    progress: Callable[[int], object] | None = None,
    **options: Any,
) -> BatchResult:
    """FABRIK on N targets in numpy; row i agrees with ``fabrik`` on row i.

    Args:
        joints: One start pose (m, 2) shared by every row, or one per row (N, m, 2) [link units].
        targets: Targets (N, 2) [link units].
        obstacles: Measured, not avoided (as :func:`bezier_ik.fabrik`).
        link_radius: Radius of the link capsules for the clearance [link units].
        chunk_size: Most rows iterated together (bounds the working memory).
        progress: Called with the number of rows of each chunk as it finishes, or ``None``.
        **options: ``fabrik``'s: ``tol`` (default 2e-7 of each chain's length [link units]),
            ``max_iter`` (default 2000).

    Returns:
        The results; ``iterations`` per row as ``fabrik`` counts them, ``seconds`` each
        iteration's time shared among the rows still iterating in it.

    Raises:
        BezierIKError: What :func:`bezier_ik.fabrik` raises for the same input (``row i:``).
    """
    return solve_with(
        fabrik,
        "fabrik",
        joints,
        targets,
        obstacles=obstacles,
        link_radius=link_radius,
        chunk_size=chunk_size,
        backends=(fabrik_rows,),
        control_points=False,
        progress=progress,
        options=options,
    )
