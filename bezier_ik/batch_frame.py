"""The base->target frame of many rows, and their chains' numbers, as ``solve`` computes them.

:class:`Rows` holds what :func:`bezier_ik.problem.make_problem` and :func:`bezier_ik.frame.frame`
give one row (base, target, distance, unit vectors, link lengths, chain length, inner radius)
for many rows at once, bit for bit: the distance and the per-row link lengths with
``math.hypot``'s own algorithm (:func:`bezier_ik.batch_libm.hypot`), the chain length with
``math.fsum``. :func:`bend_side` is :func:`bezier_ik.frame.bend_side` over rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .batch_libm import hypot

__all__ = ["Rows", "bend_side", "chain_numbers"]


def chain_numbers(lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Chain length (``math.fsum``) and inner radius of each row's links (k, n) [link units]."""
    total = np.fromiter(map(math.fsum, lengths.tolist()), dtype=float, count=len(lengths))
    r_min = np.maximum(0.0, 2.0 * lengths.max(axis=1) - total)
    return total, r_min


@dataclass
class Rows:
    """Validated rows in the base->target frame (per-row arrays (k,) unless noted).

    Attributes:
        ox, oy: Base [link units].
        tx, ty: Target [link units].
        dist: Base-target distance [link units].
        ux, uy: Unit vector from the base to the target.
        lengths: Per link, the shared length (a float) or each row's (an array) [link units].
        total: Chain length: a float (shared chain) or per row [link units].
        r_min: Inner radius of the reachable annulus, like ``total`` [link units].
        joints: Start poses (k, m, 2) [link units] (a broadcast view for a shared chain).
    """

    ox: np.ndarray
    oy: np.ndarray
    tx: np.ndarray
    ty: np.ndarray
    dist: np.ndarray
    ux: np.ndarray
    uy: np.ndarray
    lengths: list[Any]
    total: Any
    r_min: Any
    joints: np.ndarray

    def __len__(self) -> int:
        return len(self.dist)

    @property
    def n_links(self) -> int:
        """Links per row."""
        return len(self.lengths)

    def per_row(self, value: Any) -> np.ndarray:
        """A shared number (or per-row array) as a per-row array."""
        return np.broadcast_to(np.asarray(value, dtype=float), (len(self),))

    def link_array(self) -> np.ndarray:
        """The link lengths as one (k, n) array."""
        return np.column_stack([self.per_row(d) for d in self.lengths])

    @classmethod
    def build(
        cls, joints: np.ndarray, targets: np.ndarray, lengths: np.ndarray, shared: bool
    ) -> Rows:
        """The rows of ``joints`` (k, m, 2) and ``targets`` (k, 2).

        Args:
            joints: Start poses (k, m, 2) [link units].
            targets: Targets (k, 2) [link units].
            lengths: The shared chain's lengths (n,), exactly as ``make_problem`` gave them,
                when ``shared``; otherwise ignored (each row's are measured here).
            shared: Whether every row has the same chain.
        """
        ox, oy = joints[:, 0, 0], joints[:, 0, 1]
        tx, ty = targets[:, 0], targets[:, 1]
        dist = hypot(tx - ox, ty - oy)
        with np.errstate(divide="ignore", invalid="ignore"):
            ux, uy = (tx - ox) / dist, (ty - oy) / dist
        if shared:
            values = lengths.tolist()
            link_list: list[Any] = values
            total: Any = math.fsum(values)
            r_min: Any = max(0.0, 2.0 * max(values) - total)
        else:
            step = np.diff(joints, axis=1)
            measured = hypot(step[..., 0], step[..., 1])  # (k, n)
            link_list = [measured[:, i].copy() for i in range(measured.shape[1])]
            total, r_min = chain_numbers(measured)
        return cls(ox, oy, tx, ty, dist, ux, uy, link_list, total, r_min, joints)

    def take(self, pick: np.ndarray) -> Rows:
        """The rows ``pick`` (indices) as their own :class:`Rows`."""

        def cut(value: Any) -> Any:
            return value[pick] if isinstance(value, np.ndarray) else value

        return Rows(
            self.ox[pick], self.oy[pick], self.tx[pick], self.ty[pick], self.dist[pick],
            self.ux[pick], self.uy[pick], [cut(d) for d in self.lengths], cut(self.total),
            cut(self.r_min), self.joints[pick],
        )  # fmt: skip


def bend_side(rows: Rows) -> np.ndarray:
    """:func:`bezier_ik.frame.bend_side` per row: +1 (left) or -1 (right), int8."""
    total = np.zeros(len(rows))
    for j in range(1, rows.joints.shape[1]):
        x, y = rows.joints[:, j, 0], rows.joints[:, j, 1]
        total = total + (rows.ux * (y - rows.oy) - rows.uy * (x - rows.ox))
    flat = np.abs(total) <= 1e-12 * rows.total * rows.n_links
    return np.where(flat | (total > 0), 1, -1).astype(np.int8)


def world(
    rows: Rows, side: np.ndarray, x: np.ndarray, y: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Local frame points (per row) to the world, as :meth:`bezier_ik.frame.Frame.world`."""
    nx, ny = -side * rows.uy, side * rows.ux
    return rows.ox + x * rows.ux + y * nx, rows.oy + x * rows.uy + y * ny
