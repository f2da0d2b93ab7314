"""Many targets at once: validation once per batch, rows in bounded chunks, pluggable backends.

:func:`solve_batch` is the Bezier solver (:func:`bezier_ik.solve`) over N rows. The batch is
validated once, up front and chunk by chunk (bad rows raise the same
:class:`~bezier_ik.BezierIKError` as :func:`~bezier_ik.solve`, with ``row i:`` in front), and
then solved in chunks of at most ``chunk_size`` rows, so that the working memory is bounded
whatever N is: beyond the result's own arrays (:func:`result_bytes`), one chunk's buffers.
:func:`solve_batch_chunks` yields the chunks' results one by one instead, for batches whose
result should not be held at once (ten million rows of the paper's arm are 1.7 GB of result).

Validation lives in :mod:`bezier_ik.batch_input`, the result in :mod:`bezier_ik.batch_result`.

**Backends.** A chunk goes through a list of *vectorised backends*, each of which solves the
rows it can (in numpy, many rows per operation) and leaves the rest; the *reference path*
solves whatever is left, row by row, by calling the solver itself: correct by construction,
and the fallback for rows a vectorised backend does not handle (obstacle searches). A backend
is a function ``backend(chunk, rows, out, options) -> solved`` (:data:`Backend`). The Bezier
solver's is :func:`bezier_ik.batch_bezier.bezier_backend` (the default pose of every curve
family, bit for bit ``solve``'s; rows that need a search, or whose status
is near a threshold, are left to the reference path). FABRIK has one
(:mod:`bezier_ik.batch_fabrik`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from .batch_bezier import bezier_backend
from .batch_input import BatchInput, Chunk, row_error, validate_batch
from .batch_result import BatchArrays, BatchResult, CurveCodes
from .bezier import solve
from .errors import BezierIKError, InvalidOptionError
from .result import IKResult
from .solvers import get_solver

__all__ = [
    "BEZIER_BACKENDS",
    "DEFAULT_CHUNK_SIZE",
    "Backend",
    "assemble",
    "result_bytes",
    "run_batch",
    "solve_with",
    "solve_batch",
    "solve_batch_chunks",
    "solve_rows",
]

DEFAULT_CHUNK_SIZE = 65536
"""Rows per chunk: large enough that numpy's per-call cost is spread thin (a vectorised
iteration over 65536 rows costs ~10x one over 1000, not 65x), small enough that one chunk's
buffers stay near ten MB on the paper's arm."""

Backend = Callable[[Chunk, np.ndarray, BatchArrays, Mapping[str, Any]], np.ndarray]
"""``backend(chunk, rows, out, options) -> solved``: solve some of ``rows`` (indices into the
chunk) into the same rows of ``out``, and return the indices it solved."""


BEZIER_BACKENDS: tuple[Backend, ...] = (bezier_backend,)
"""The Bezier solver's vectorised backends, tried in order before the reference path
(:mod:`bezier_ik.batch_bezier`: the boundaries, the parabola, the blend, the arc, the bridge)."""


def _chunk_size(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InvalidOptionError(
            f"batch: chunk_size expected an integer >= 1 (rows per chunk), got {value!r}",
            "chunk_size",
            value,
        )
    return int(value)


def _reference(
    solver: Callable[..., IKResult],
    chunk: Chunk,
    rows: np.ndarray,
    out: BatchArrays,
    options: Mapping[str, Any],
) -> None:
    """The reference path: ``solver`` row by row, each row's own wall time recorded."""
    clock = time.perf_counter
    for i in rows.tolist():
        began = clock()
        try:
            result = solver(
                chunk.joints[i],
                chunk.targets[i],
                obstacles=chunk.obstacles,
                link_radius=chunk.link_radius,
                **options,
            )
        except BezierIKError as exc:  # validated already: this row is one the checks let by
            raise row_error(exc, chunk.start + i) from None
        out.put(i, result, clock() - began)


def run_batch(
    solver: Callable[..., IKResult],
    name: str,
    joints: npt.ArrayLike,
    targets: npt.ArrayLike,
    *,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    backends: Sequence[Backend] = (),
    control_points: bool = True,
    options: Mapping[str, Any] | None = None,
) -> tuple[BatchInput, Iterator[tuple[int, BatchArrays]]]:
    """Validate a batch, then solve it chunk by chunk: vectorised backends, then the reference.

    Validation (every row, the options, obstacles) finishes before the first row is solved, so
    that bad input fails before any work. Options are checked by ``solver`` itself on the first
    row's start pose with its own tip as the target (a solve that needs no search).

    Args:
        solver: The per-row solver (the reference path), with the common signature.
        name: Its name, for the results.
        joints: One start pose (m, 2) or one per row (N, m, 2) [link units].
        targets: Targets (N, 2) [link units].
        obstacles: One set of obstacles for every row.
        link_radius: Radius of the link capsules [link units].
        chunk_size: Most rows solved together.
        backends: Vectorised backends, tried in order on the rows still unsolved.
        control_points: Whether results carry control points (Bezier solvers).
        options: The solver's options, passed to every row.

    Returns:
        The validated batch, and an iterator of ``(start, arrays)`` per chunk, in row order
        (the chunk's own arrays, sharing one curve-name table), which solves as it goes.

    Raises:
        BezierIKError: Bad input, as the solver raises it (``row i:`` for a bad row).
    """
    size = _chunk_size(chunk_size)
    options = dict(options or {})
    batch = validate_batch(joints, targets, obstacles, link_radius, chunk_size=size)
    _check_options(solver, batch, options)
    return batch, _chunk_results(solver, name, batch, size, backends, control_points, options)


def _check_options(
    solver: Callable[..., IKResult], batch: BatchInput, options: Mapping[str, Any]
) -> None:
    """Let the solver check the options on a solve that needs no work (its tip as target)."""
    probe = batch.joints if batch.shared else (batch.joints[0] if len(batch) else None)
    if probe is not None:
        solver(
            probe, probe[-1], obstacles=batch.obstacles, link_radius=batch.link_radius, **options
        )
    elif options:
        straight = np.column_stack([np.zeros(batch.n_joints), np.arange(batch.n_joints)])
        solver(straight, straight[-1], **options)


def _chunk_results(
    solver: Callable[..., IKResult],
    name: str,
    batch: BatchInput,
    size: int,
    backends: Sequence[Backend],
    control_points: bool,
    options: dict[str, Any],
) -> Iterator[tuple[int, BatchArrays]]:
    curves = CurveCodes()
    for chunk in batch.chunks(size):
        out = BatchArrays(
            len(chunk), batch.n_joints, solver=name, curves=curves, control_points=control_points
        )
        todo = np.arange(len(chunk))
        for backend in backends:
            if not todo.size:
                break
            solved = backend(chunk, todo, out, options)
            todo = np.setdiff1d(todo, solved, assume_unique=True)
        _reference(solver, chunk, todo, out, options)
        yield chunk.start, out


def assemble(
    run: tuple[BatchInput, Iterator[tuple[int, BatchArrays]]],
    name: str,
    *,
    control_points: bool = True,
    progress: Callable[[int], object] | None = None,
) -> BatchResult:
    """One result for the whole batch from what :func:`run_batch` returned.

    ``progress``, if given, is called with the number of rows of each chunk as it finishes.
    """
    batch, parts = run
    n, m = len(batch), batch.n_joints
    whole: BatchArrays | None = None
    for start, part in parts:
        if progress is not None:
            progress(len(part))
        if whole is None:
            if start == 0 and len(part) == n:
                return part.result()  # one chunk: hand its arrays over, no copy
            whole = BatchArrays(
                n, m, solver=name, curves=part.curves, control_points=control_points
            )
        whole.store(start, part)
    if whole is None:
        whole = BatchArrays(0, m, solver=name, control_points=control_points)
    return whole.result()


def solve_with(
    solver: Callable[..., IKResult],
    name: str,
    joints: npt.ArrayLike,
    targets: npt.ArrayLike,
    *,
    progress: Callable[[int], object] | None = None,
    **batch: Any,
) -> BatchResult:
    """:func:`run_batch` (``batch`` holds its keywords), then :func:`assemble`: one result."""
    run = run_batch(solver, name, joints, targets, **batch)
    return assemble(run, name, control_points=batch.get("control_points", True), progress=progress)


def result_bytes(n: int, m: int, *, control_points: bool = True) -> int:
    """Bytes the arrays of a result of ``n`` rows of ``m`` joints take (the chunks' are extra)."""
    per_row = 8 * (2 * m + 5) + 8 + 1 + 1 + (48 if control_points else 0)
    return n * per_row


def solve_batch(
    joints: npt.ArrayLike,
    targets: npt.ArrayLike,
    *,
    obstacles: Iterable[object] = (),
    link_radius: float = 0.0,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    progress: Callable[[int], object] | None = None,
    **options: Any,
) -> BatchResult:
    """Solve N targets with the Bezier solver: row i's result is ``solve``'s for row i.

    Args:
        joints: One start pose (m, 2) shared by every row, or one per row (N, m, 2) (each row
            its own chain) [link units]; ``joints[..., 0, :]`` is the fixed base.
        targets: Targets (N, 2) [link units].
        obstacles: One set of :class:`~bezier_ik.Capsule` / :class:`~bezier_ik.Floor`
            obstacles for every row.
        link_radius: Radius of the link capsules [link units].
        chunk_size: Most rows solved at once (bounds the working memory; the answers do not
            depend on it).
        progress: Called with the number of rows of each chunk as it finishes (a progress
            bar's ``update``), or ``None``.
        **options: Every option :func:`bezier_ik.solve` takes, applied to every row.

    Returns:
        The results as arrays; ``result[i]`` is the :class:`~bezier_ik.IKResult` of row i
        (``info`` aside: a batch keeps no per-row extras). Rows are solved in numpy by
        :mod:`bezier_ik.batch_bezier` where their path needs no search, else by ``solve``.

    Raises:
        BezierIKError: What :func:`bezier_ik.solve` raises for the same input, before any row
            is solved; for a bad row the message starts with ``row i:`` (also ``.row``).
    """
    return solve_with(
        solve,
        "bezier",
        joints,
        targets,
        obstacles=obstacles,
        link_radius=link_radius,
        chunk_size=chunk_size,
        backends=BEZIER_BACKENDS,
        progress=progress,
        options=options,
    )


def solve_batch_chunks(
    joints: npt.ArrayLike,
    targets: npt.ArrayLike,
    *,
    obstacles: Iterable[object] = (),
    link_radius: float = 0.0,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    **options: Any,
) -> Iterator[BatchResult]:
    """:func:`solve_batch`, one result per chunk of at most ``chunk_size`` rows, in row order.

    The whole batch is validated before the first chunk is yielded; the memory in use is one
    chunk's, whatever N is. Curve codes agree across the chunks (later chunks may know more
    ``curve_names``).

    Raises:
        BezierIKError: As :func:`solve_batch`, when called (not at the first ``next``).
    """
    _, parts = run_batch(
        solve,
        "bezier",
        joints,
        targets,
        obstacles=obstacles,
        link_radius=link_radius,
        chunk_size=chunk_size,
        backends=BEZIER_BACKENDS,
        options=options,
    )
    return (part.result() for _, part in parts)


def solve_rows(
    solver: Callable[..., IKResult] | str,
    joints: npt.ArrayLike,
    targets: npt.ArrayLike,
    *,
    obstacles: Iterable[object] = (),
    link_radius: float = 0.0,
    chunk_size: int = DEFAULT_CHUNK_SIZE,
    progress: Callable[[int], object] | None = None,
    **options: Any,
) -> BatchResult:
    """Any solver (a name in :data:`bezier_ik.SOLVERS`, or a callable) row by row, as a batch.

    The reference path alone: the same validation, chunking and result as :func:`solve_batch`,
    for solvers without a vectorised backend (``progress`` as in :func:`solve_batch`).

    Raises:
        BezierIKError: Bad input or an unknown solver name.
    """
    function = get_solver(solver) if isinstance(solver, str) else solver
    name = solver if isinstance(solver, str) else getattr(solver, "__name__", "solver")
    return solve_with(
        function,
        name,
        joints,
        targets,
        obstacles=obstacles,
        link_radius=link_radius,
        chunk_size=chunk_size,
        progress=progress,
        options=options,
    )
