"""The bridge fold over many rows: :func:`bezier_ik.bridge.bridge_candidate` in numpy.

Closer to the base than ``D_af`` no arc holds the chain and the pose is the bridge fold: each
joint at its fold angle from the direction to the target, the arc's boundary angle clamped
into the interval the rest of the chain can span (:mod:`bezier_ik.bridge`). The per-chain
numbers (``D_af``, the arc's boundary angles, each tail's reach) are the scalar module's own,
per row; the joint-by-joint placement runs over the rows with the same operations in the same
order (``math``'s functions bit for bit, :mod:`bezier_ik.batch_libm`), so each row's joints are
``solve``'s. Rows with a joint on the target (``dist <= 1e-15 L`` on the way) are reported
(``odd``) for the caller to hand to ``solve``.
"""

from __future__ import annotations

import math

import numpy as np

from .batch_frame import Rows
from .batch_libm import exact, hypot
from .batch_rows import py_max, py_min
from .bridge import _INSET, _reach, arc_boundary_angles, arc_fold_distance

__all__ = ["bridge_pose"]


def _chain_numbers(rows: Rows) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per row: ``D_af``, the arc's boundary angles (k, n-2), each tail's reach (k, n-1, 2)."""
    links = rows.link_array().tolist()
    n = rows.n_links
    shared = isinstance(rows.total, float)
    chains = links[:1] if shared else links
    d_af, psi, reach = [], [], []
    for lengths in chains:
        fold = arc_fold_distance(lengths)
        d_af.append(math.nan if fold is None else fold)
        psi.append(arc_boundary_angles(lengths, fold) if fold is not None else [math.nan] * (n - 2))
        reach.append([_reach(lengths[i + 1 :]) for i in range(n - 1)])
    out = np.array(d_af), np.array(psi).reshape(len(chains), n - 2), np.array(reach)
    if shared:
        return tuple(np.repeat(a, len(rows), axis=0) for a in out)  # type: ignore[return-value]
    return out


def _angle(dist: np.ndarray, d: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """``bridge._angle_range``'s cosine law: the fold angle at which the joint is ``rho`` away."""
    cosine = (dist * dist + d * d - rho * rho) / (2.0 * dist * d)
    return exact().acos(py_max(-1.0, py_min(1.0, cosine)))


def bridge_pose(rows: Rows, side: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joints (k, m, 2) of each row's bridge fold, and which rows are ``odd`` (see module doc)."""
    libm = exact()
    k, n = len(rows), rows.n_links
    links = rows.link_array()
    d_af, arc_psi, reach = _chain_numbers(rows)
    r_min = rows.per_row(rows.r_min)
    span = d_af - r_min
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(span > 0.0, py_min(1.0, py_max(0.0, (rows.dist - r_min) / span)), 1.0)
    total = rows.per_row(rows.total)
    tx, ty = rows.tx, rows.ty
    px, py = rows.ox.copy(), rows.oy.copy()
    joints = np.empty((k, n + 1, 2))
    joints[:, 0, 0], joints[:, 0, 1] = px, py
    odd = np.zeros(k, dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(n - 1):
            d = links[:, i]
            r_lo, r_hi = reach[:, i, 0], reach[:, i, 1]
            dist = hypot(tx - px, ty - py)
            odd |= ~(dist > 1e-15 * total)
            ex, ey = (tx - px) / dist, (ty - py) / dist
            psi_lo = _angle(dist, d, py_max(r_lo, np.abs(dist - d)))
            psi_hi = _angle(dist, d, py_max(py_max(r_lo, np.abs(dist - d)), py_min(r_hi, dist + d)))
            if i < n - 2:
                inset = (1.0 - s) * _INSET * (psi_hi - psi_lo)
                psi = py_min(py_max(arc_psi[:, i], psi_lo + inset), psi_hi - inset)
            else:  # the last joint but one: the last link must end on the target
                psi = psi_lo
            along, off = d * libm.cos(psi), d * libm.sin(psi)
            px, py = px + along * ex - side * off * ey, py + along * ey + side * off * ex
            joints[:, i + 1, 0], joints[:, i + 1, 1] = px, py
        dist = hypot(tx - px, ty - py)
        odd |= ~(dist > 0.0)
        ex, ey = (tx - px) / dist, (ty - py) / dist
        joints[:, n, 0], joints[:, n, 1] = px + links[:, -1] * ex, py + links[:, -1] * ey
    return joints, odd
