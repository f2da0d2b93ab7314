"""The vectorised Bezier backend: ``solve``'s default pose for many rows at once, in numpy.

:func:`bezier_backend` is a :data:`~bezier_ik.batch.Backend` for :func:`bezier_ik.solve_batch`.
For every row it takes the decisions :func:`bezier_ik.solve` takes, in the same order and with
the same bits (:mod:`bezier_ik.batch_libm`): the workspace's boundaries (stretched beyond
reach, folded flat inside the inner disc), the bend side, the paper's parabola with P1's height
by the safeguarded Newton (:mod:`bezier_ik.batch_quadratic`), its blend strength from the walk's
margin and aspect, the blend, the circular arc where the parabola does not hold the chain
(:mod:`bezier_ik.batch_arc`) and the bridge fold where no arc does. A row is solved here only
when its whole path is one of those:

* ``"straight"`` / ``"folded"`` on the boundaries, UNREACHABLE or REACHED;
* ``"quadratic"`` with blend strength 0 (the paper's pose unchanged), REACHED;
* ``"blend"`` with a strength strictly between 0 and 1 (:mod:`bezier_ik.batch_blend`), REACHED;
* ``"arc"`` with blend strength 1, REACHED;
* ``"bridge"``, the fold closer than ``D_af`` (:mod:`bezier_ik.batch_bridge`), REACHED.

Every other row is *handed back* (the reference path, ``solve`` itself, solves it): arcs and
blends that do not converge (or whose walk needs the scalar first-crossing search), the two
seams of :mod:`bezier_ik.continuous` (no arc where the parabola still holds with a margin),
targets within ``1e-9 L`` of the base (a frame of their own), and every row whose status is not
clear by a margin: a tip or link error above half the tolerance, a
self-clearance within ``1e-9 L`` of 0, an obstacle clearance within ``1e-9 L`` of
``min_clearance``, or any pose that is not admissible (that starts ``solve``'s pose search).
So a vectorised row is never a different answer: where vectorised floats might decide a
threshold differently (clearances are measured to a few ulps, not bit for bit), the row goes to
``solve``. :data:`TALLY` counts the rows by the path they took.

Options: ``tol``, ``max_iter``, ``side``, ``min_clearance`` and ``search`` are honoured here; a
batch with any other option (a forced ``curve``, ``p1_along``, joint limits, a base angle)
takes the reference path for every row.
"""

from __future__ import annotations

import dataclasses
import time
from collections import Counter
from collections.abc import Mapping
from typing import Any

import numpy as np

from .batch_arc import arc_pose, arc_rows
from .batch_blend import BlendRows, blend_pose, blend_rows
from .batch_bridge import bridge_pose
from .batch_frame import Rows, bend_side
from .batch_input import Chunk
from .batch_libm import exact
from .batch_measure import clearances, self_clearances
from .batch_pose import folded_pose, parabola_pose, straight_pose, tip_and_drift
from .batch_quadratic import quadratic_rows
from .batch_result import STATUS_CODES, BatchArrays
from .batch_rows import py_max
from .bezier import _parse_side
from .blend import BLEND_FULL, BLEND_START, TALL_FULL, TALL_START
from .bridge import arc_fold_distance
from .frame import EPS
from .result import Status

__all__ = ["TALLY", "bezier_backend"]

TALLY: Counter[str] = Counter()
"""Rows by path since the process started (or since ``TALLY.clear()``): ``"straight"``,
``"folded"``, ``"quadratic"``, ``"blend"``, ``"arc"``, ``"bridge"`` (solved here), and the
reasons for handing a row to the reference path: ``"bridge unsolved"`` (a joint on the target
on the way), ``"seam"`` (no arc where the
parabola holds with a margin), ``"arc unsolved"``, ``"blend unsolved"`` (no convergence, or a
walk that needs the scalar first-crossing search), ``"near base"``, ``"margin"`` (a status too
close to a threshold, or a pose that is not admissible)."""

_HONOURED = frozenset({"tol", "max_iter", "side", "min_clearance", "search"})
_CLOSE = 1e-9
"""Fraction of the chain's length within which a measured clearance counts as on a threshold."""


def _settings(options: Mapping[str, Any]) -> dict[str, Any] | None:
    """The options this backend honours, parsed as ``solve`` does; ``None`` if it cannot."""
    if not set(options) <= _HONOURED:
        return None
    tol = options.get("tol")
    return {
        "tol": None if tol is None else float(tol),
        "max_iter": int(options.get("max_iter", 100)),
        "side": _parse_side(options.get("side", "auto")),
        "min_clearance": float(options.get("min_clearance", 0.0)),
    }


def _smoothstep(x: np.ndarray) -> np.ndarray:
    return np.where(x <= 0.0, 0.0, np.where(x >= 1.0, 1.0, x * x * (3.0 - 2.0 * x)))


def _blend_strength(margin: np.ndarray, aspect: np.ndarray) -> np.ndarray:
    """:func:`bezier_ik.blend.blend_strength` over rows."""
    by_margin = _smoothstep((BLEND_START - margin) / (BLEND_START - BLEND_FULL))
    by_aspect = _smoothstep((aspect - TALL_START) / (TALL_FULL - TALL_START))
    return py_max(by_margin, by_aspect)


def _arc_holds(rows: Rows) -> np.ndarray:
    """Whether an arc can hold each row's chain: ``D_af`` is None or ``D >= D_af``."""
    if isinstance(rows.total, float):
        d_af = arc_fold_distance(rows.lengths)
        return np.full(len(rows), True) if d_af is None else rows.dist >= d_af
    links = rows.link_array().tolist()
    fold = np.array([arc_fold_distance(row) for row in links], dtype=object)
    return np.array([f is None or d >= f for f, d in zip(fold, rows.dist.tolist(), strict=True)])


class _Solved:
    """The rows the backend keeps: their poses, families and counts, gathered per family."""

    def __init__(self, m: int) -> None:
        self.m = m
        self.parts: list[tuple[np.ndarray, np.ndarray, np.ndarray | None, str, np.ndarray]] = []

    def add(self, pick, joints, control, curve, iterations) -> None:
        if len(pick):
            self.parts.append((pick, joints, control, curve, iterations))


def _interior(rows: Rows, side: np.ndarray, max_iter: int, solved: _Solved) -> None:
    """Solve the interior rows by the parabola, the blend or the arc; tally those handed back."""
    quad = quadratic_rows(rows, max_iter)
    lam = np.ones(len(rows))
    held = quad.ok
    with np.errstate(divide="ignore", invalid="ignore"):
        aspect = 0.5 * quad.height / rows.dist
    lam[held] = _blend_strength(quad.margin[held], aspect[held])
    paper = np.flatnonzero(held & (lam == 0.0))
    if paper.size:
        sub = rows.take(paper)
        joints, control = parabola_pose(sub, side[paper], quad.height[paper],
                                        [t[paper] for t in quad.ts])  # fmt: skip
        solved.add(paper, joints, control, "quadratic", quad.count[paper])
    bent = lam > 0.0
    holds = np.zeros(len(rows), dtype=bool)
    if bent.any():
        holds[bent] = _arc_holds(rows.take(np.flatnonzero(bent)))
    fold = np.flatnonzero(bent & ~holds & (lam == 1.0))
    if fold.size:
        joints, odd = bridge_pose(rows.take(fold), side[fold])
        TALLY["bridge unsolved"] += int(np.count_nonzero(odd))
        keep = np.flatnonzero(~odd)
        solved.add(fold[keep], joints[keep], None, "bridge", quad.count[fold[keep]])
    TALLY["seam"] += int(np.count_nonzero(bent & ~holds & (lam < 1.0)))
    pick = np.flatnonzero(bent & holds)
    if not pick.size:
        return
    sub = rows.take(pick)
    arc = arc_rows(sub, max_iter)
    good = arc.held & arc.converged
    TALLY["arc unsolved"] += int(np.count_nonzero(~good))
    count = quad.count[pick] + arc.evaluations
    keep = np.flatnonzero(good & (lam[pick] == 1.0))
    if keep.size:
        joints, control = arc_pose(sub.take(keep), side[pick[keep]], _arc_subset(arc, keep))
        joints[:, 0, 0], joints[:, 0, 1] = sub.ox[keep], sub.oy[keep]
        solved.add(pick[keep], joints, control, "arc", count[keep])
    mix = np.flatnonzero(good & (lam[pick] < 1.0))
    if mix.size:
        _blends(sub.take(mix), side[pick[mix]], lam[pick[mix]], arc.theta[mix],
                quad.height[pick[mix]], max_iter, count[mix], pick[mix], solved)  # fmt: skip


def _blends(rows, side, lam, theta, height, max_iter, count, at, solved: _Solved) -> None:
    """Solve the blend rows (``at``: their indices for ``solved``) between circle and parabola."""
    m_circle = 0.5 * rows.dist * exact().tan(0.25 * theta)
    blend = blend_rows(rows, lam, m_circle, 0.5 * height, max_iter)
    TALLY["blend unsolved"] += int(np.count_nonzero(~blend.ok))
    ok = np.flatnonzero(blend.ok)
    if ok.size:
        part = _blend_subset(blend, ok)
        joints, control = blend_pose(rows.take(ok), side[ok], part)
        solved.add(at[ok], joints, control, "blend", count[ok] + part.count)


def _blend_subset(blend: BlendRows, keep: np.ndarray) -> BlendRows:
    part = BlendRows(len(keep), len(blend.ts) - 1, blend.lam[keep])
    part.ok, part.odd, part.m = blend.ok[keep], blend.odd[keep], blend.m[keep]
    part.ts, part.count = [t[keep] for t in blend.ts], blend.count[keep]
    return part


def _arc_subset(arc: Any, keep: np.ndarray) -> Any:
    """The arcs of rows ``keep`` (an :class:`~bezier_ik.batch_arc.ArcRows`)."""
    return type(arc)(
        arc.held[keep],
        arc.converged[keep],
        arc.theta[keep],
        [s[keep] for s in arc.steps],
        arc.radius[keep],
        arc.evaluations[keep],
    )


def _boundaries(
    rows: Rows, tol: np.ndarray, near: np.ndarray, solved: _Solved
) -> tuple[np.ndarray, np.ndarray]:
    """Solve the rows on the workspace's boundaries; their mask and their ``unreachable`` flags.

    Rows ``near`` the base are left out: their frame is not the base->target direction.
    """
    total = rows.per_row(rows.total)
    straight = rows.dist >= total * (1.0 - 4.0 * EPS)
    folded = ~straight & ~near & (rows.dist < rows.per_row(rows.r_min))
    unreachable = np.where(
        straight, rows.dist - total > tol, rows.per_row(rows.r_min) - rows.dist > tol
    )
    for mask, pose, curve in (
        (straight, straight_pose, "straight"),
        (folded, folded_pose, "folded"),
    ):
        pick = np.flatnonzero(mask)
        if pick.size:
            solved.add(pick, pose(rows.take(pick)), None, curve, np.zeros(pick.size, np.int64))
    return straight | folded, unreachable & (straight | folded)


def _start_poses(chunk: Chunk, rows: np.ndarray) -> np.ndarray:
    """The start poses of ``rows`` (k, m, 2): a read-only view of the one pose when it is shared."""
    if chunk.shared:
        return np.broadcast_to(
            np.asarray(chunk.joints[0], dtype=float), (len(rows), *chunk.joints.shape[1:])
        )
    return np.asarray(chunk.joints[rows], dtype=float)


def bezier_backend(
    chunk: Chunk, rows: np.ndarray, out: BatchArrays, options: Mapping[str, Any]
) -> np.ndarray:
    """Solve the rows of ``chunk`` that need no search (see the module doc) into ``out``.

    Returns:
        The indices (into the chunk) of the rows it solved; the rest go to ``solve``.
    """
    settings = _settings(options)
    if settings is None or not len(rows):
        return np.empty(0, dtype=np.int64)
    began = time.perf_counter()
    picked = Rows.build(_start_poses(chunk, rows), chunk.targets[rows], np.asarray(chunk.lengths),
                        chunk.shared)  # fmt: skip
    total = picked.per_row(picked.total)
    tol = 1e-12 * total if settings["tol"] is None else np.full(len(picked), settings["tol"])
    side = bend_side(picked) if settings["side"] is None else np.full(len(picked), settings["side"])
    # The start poses served the bend side only: every later take of rows copies no joints.
    picked = dataclasses.replace(picked, joints=picked.joints[:, :0])
    solved = _Solved(picked.n_links + 1)
    near = picked.dist <= _CLOSE * total
    TALLY["near base"] += int(np.count_nonzero(near))
    boundary, unreachable = _boundaries(picked, tol, near, solved)
    inner = np.flatnonzero(~boundary & ~near)
    if inner.size:
        sub = _Solved(solved.m)
        _interior(picked.take(inner), side[inner], settings["max_iter"], sub)
        solved.parts += [(inner[p], j, c, name, it) for p, j, c, name, it in sub.parts]
    kept = _write(chunk, picked, rows, solved, tol, unreachable, settings, out)
    if kept.size:
        out.seconds[kept] = (time.perf_counter() - began) / kept.size
    return kept


def _write(
    chunk: Chunk,
    picked: Rows,
    rows: np.ndarray,
    solved: _Solved,
    tol: np.ndarray,
    unreachable: np.ndarray,
    settings: Mapping[str, Any],
    out: BatchArrays,
) -> np.ndarray:
    """Measure the solved rows, keep those whose status is clear, write them to ``out``."""
    kept = []
    total = picked.per_row(picked.total)
    for pick, joints, control, curve, iterations in solved.parts:
        sub = picked.take(pick)
        error, drift = tip_and_drift(sub, joints)
        gap = clearances(joints, chunk.obstacles, chunk.link_radius)
        self_gap = self_clearances(joints, chunk.link_radius)
        scale = _CLOSE * total[pick]
        lost = unreachable[pick]
        clear = (error <= 0.5 * tol[pick]) & (drift <= 0.5 * tol[pick])
        clear &= self_gap > scale
        clear &= (gap >= settings["min_clearance"] + scale) | np.isinf(gap)
        if picked.n_links >= 3:
            clear &= sub.dist > 2.0 * chunk.link_radius + scale
        ok = lost | clear
        TALLY["margin"] += int(np.count_nonzero(~ok))
        if not ok.any():
            continue
        TALLY[curve] += int(np.count_nonzero(ok))
        at = rows[pick[ok]]
        out.joints[at] = joints[ok]
        code = np.where(lost[ok], STATUS_CODES[Status.UNREACHABLE], STATUS_CODES[Status.REACHED])
        out.status[at] = code
        out.error[at], out.link_error[at] = error[ok], drift[ok]
        out.clearance[at], out.self_clearance[at] = gap[ok], self_gap[ok]
        out.iterations[at] = iterations[ok]
        out.curve_code[at] = out.curves.code(curve)
        if out.control_points is not None and control is not None:
            out.control_points[at] = control[ok]
        kept.append(at)
    out.solver = "bezier"
    return np.concatenate(kept) if kept else np.empty(0, dtype=np.int64)
