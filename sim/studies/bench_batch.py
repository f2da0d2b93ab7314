"""The batch section of ``bezier-ik bench``: solves per second for many targets at once.

On the paper's arm, for each batch size N (1e3, 1e4, 1e5 and, in the full run, 1e6 seeded
targets uniform by area over the reachable disc), in one run:

* ``solve_batch``: :func:`bezier_ik.solve_batch` on all N rows, with the share of rows its
  vectorised backend solved (the rest took the reference path, ``solve`` row by row) and the
  rows of each path (:data:`bezier_ik.batch_bezier.TALLY`);
* ``loop``: the per-call loop, ``[bezier_ik.solve(joints, t) for t in targets]``, timed on the
  first ``min(N, LOOP_ROWS)`` rows (its cost per row does not depend on N);
* ``fabrik_batch``: the numpy batch FABRIK (:func:`bezier_ik.fabrik_batch`) at its default
  tolerance (2e-7 of the chain's length, 1e-6 here) and at the Bezier solver's (1e-12 of it,
  5e-12 here): the fair peers for batch throughput.

Each timing is one wall-clock measurement of the whole call (validation and result included;
the one-off probe of the ``math`` functions the vectorised backend runs on first use,
:func:`bezier_ik.batch_libm.exact`, is done before the first timing);
ratios compare rates measured in the same run. Each call's CPU time (``time.process_time``)
comes with it: every method here runs on one thread, so its CPU rate is its rate on a core of
its own, steadier than the wall clock on a shared machine (``cpu_rate``, ``*_cpu`` ratios).
The share of rows REACHED comes with each rate: a fast solver that does not reach is no
faster. numpy only.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import bezier_ik
from bezier_ik.batch_bezier import TALLY
from bezier_ik.batch_libm import exact
from bezier_ik.chain import link_lengths
from bezier_ik.scenes import PAPER_JOINTS

from ..problems import annulus_points, stream

__all__ = ["FULL_SIZES", "LOOP_ROWS", "QUICK_SIZES", "batch_targets", "run_batch_bench"]

FULL_SIZES = (1_000, 10_000, 100_000, 1_000_000)
"""Batch sizes of the full run."""
QUICK_SIZES = (1_000, 10_000)
"""Batch sizes of ``--quick``."""
LOOP_ROWS = 10_000
"""Most rows the per-call loop is timed on."""

BEZIER_TOL_FRACTION = 1e-12
"""The Bezier solver's default tolerance as a fraction of the chain's length."""


def batch_targets(seed: int, n: int) -> np.ndarray:
    """``n`` seeded targets (n, 2) uniform by area over the paper arm's reachable disc."""
    total = float(link_lengths(PAPER_JOINTS).sum())
    return PAPER_JOINTS[0] + annulus_points(stream(seed, "batch"), n, 0.0, total)


def _timed(call: Callable[[], Any]) -> tuple[Any, tuple[float, float]]:
    """``call()`` and its ``(wall, cpu)`` seconds."""
    began, cpu = time.perf_counter(), time.process_time()
    result = call()
    return result, (time.perf_counter() - began, time.process_time() - cpu)


def _per_second(n: int, seconds: float) -> float:
    return n / seconds if seconds > 0 else float("inf")


def _row(
    method: str, n: int, seconds: tuple[float, float], reached: float, **extra: Any
) -> dict[str, Any]:
    wall, cpu = seconds
    return {
        "method": method,
        "n": n,
        "seconds": wall,
        "rate": _per_second(n, wall),
        "cpu_seconds": cpu,
        "cpu_rate": _per_second(n, cpu),
        "reached": reached,
        **extra,
    }


def _measure(targets: np.ndarray, tol_same: float) -> list[dict[str, Any]]:
    """Every method on one batch of targets."""
    n = len(targets)
    joints = PAPER_JOINTS
    TALLY.clear()
    batch, seconds = _timed(lambda: bezier_ik.solve_batch(joints, targets))
    paths = dict(TALLY)
    vectorised = sum(
        paths.get(k, 0) for k in ("straight", "folded", "quadratic", "blend", "arc", "bridge")
    )
    rows = [
        _row(
            "solve_batch",
            n,
            seconds,
            float(batch.reached.mean()),
            tol="default (5e-12)",
            vectorised=vectorised / n,
            paths=paths,
        )
    ]
    head = targets[: min(n, LOOP_ROWS)]
    loop, seconds = _timed(lambda: [bezier_ik.solve(joints, t) for t in head])
    share = sum(r.reached for r in loop) / len(loop)
    rows.append(_row("loop", len(head), seconds, share, tol="default (5e-12)", batch=n))
    for label, options in (("default (1e-6)", {}), ("same as bezier (5e-12)", {"tol": tol_same})):
        peer, seconds = _timed(lambda o=options: bezier_ik.fabrik_batch(joints, targets, **o))
        rows.append(
            _row(
                "fabrik_batch",
                n,
                seconds,
                float(peer.reached.mean()),
                tol=label,
                iterations_mean=float(peer.iterations.mean()),
                iterations_max=int(peer.iterations.max()),
            )
        )
    return rows


def _ratios(rows: list[dict[str, Any]]) -> dict[str, float]:
    out = {}
    for key, suffix in (("rate", ""), ("cpu_rate", "_cpu")):
        batch = next(r for r in rows if r["method"] == "solve_batch")[key]
        loop = next(r for r in rows if r["method"] == "loop")[key]
        peers = [r for r in rows if r["method"] == "fabrik_batch"]
        out |= {
            f"batch_over_loop{suffix}": batch / loop,
            f"batch_over_fabrik_default{suffix}": batch / peers[0][key],
            f"batch_over_fabrik_same_tol{suffix}": batch / peers[1][key],
        }
    return out


def run_batch_bench(
    *,
    quick: bool = False,
    seed: int = 0,
    sizes: Sequence[int] | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Measure the batch solvers at each size.

    Args:
        quick: Sizes 1e3 and 1e4 only (else up to 1e6).
        seed: Seed of the targets.
        sizes: Batch sizes, overriding ``quick``.
        progress: Called with a short note before each size (for a status line).

    Returns:
        ``settings`` and ``sizes``: per N its ``rows`` (one per method: ``method``, ``n`` rows
        timed, ``seconds`` and ``cpu_seconds``, ``rate`` and ``cpu_rate`` [solves/s],
        ``reached`` share, ``tol``; ``solve_batch`` also ``vectorised``, the share of rows its
        backend solved, and ``paths``) and ``ratios`` (``batch_over_loop``,
        ``batch_over_fabrik_default``, ``batch_over_fabrik_same_tol``, and each of them
        ``*_cpu`` from the CPU rates).

    Raises:
        ValueError: A size below 1.
    """
    chosen = tuple(sizes) if sizes is not None else (QUICK_SIZES if quick else FULL_SIZES)
    if any(isinstance(n, bool) or not isinstance(n, int) or n < 1 for n in chosen):
        raise ValueError(f"sizes: expected integers >= 1, got {chosen!r}")
    total = float(link_lengths(PAPER_JOINTS).sum())
    targets = batch_targets(seed, max(chosen))
    exact()  # once per process, not part of any batch's rate
    out = []
    for n in chosen:
        if progress is not None:
            progress(f"batch N={n}")
        rows = _measure(targets[:n], BEZIER_TOL_FRACTION * total)
        out.append({"n": n, "rows": rows, "ratios": _ratios(rows)})
    backends = [getattr(b, "__name__", repr(b)) for b in bezier_ik.batch.BEZIER_BACKENDS]
    return {
        "settings": {
            "sizes": list(chosen),
            "seed": seed,
            "loop_rows": LOOP_ROWS,
            "targets": "uniform by area over the reachable disc of the paper arm",
            "bezier_backends": backends or ["reference (solve row by row)"],
        },
        "sizes": out,
    }
