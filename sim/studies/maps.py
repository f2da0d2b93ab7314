"""Workspace maps: every cell of a grid over the reachable disc, solved in one batch per solver.

The grid covers the square around the paper arm's base that holds its reachable disc (radius
L, the chain's length); the cells whose centre lies in the disc are solved, every one from the
arm's straight start pose, in one batch per solver: :func:`bezier_ik.solve_batch` for
``bezier``, the numpy :func:`bezier_ik.fabrik_batch` for ``fabrik``, and the row-by-row
reference path (:func:`bezier_ik.batch.solve_rows`) for every other solver. Per cell the map
keeps the status, clearance, curve family, time, iterations, tip error and pose, and the
*joint jump*: the largest change of any relative joint angle to one of its four neighbours,
which is small where the pose moves smoothly with the target and large where it jumps (a
switch of curve family or bend side, a fold). The report (:mod:`sim.reports.maps`) draws and
writes it. numpy only (no MuJoCo).
"""

from __future__ import annotations

import datetime
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from tqdm import tqdm

import bezier_ik
from bezier_ik.batch import solve_rows
from bezier_ik.batch_result import STATUSES, BatchResult
from bezier_ik.obstacles import Capsule, point_segment_distance
from bezier_ik.scenes import PAPER_JOINTS, PAPER_LINK_RADIUS, PAPER_OBSTACLE_SCENES

from ..problems import map_obstacles
from ..records import machine_info

__all__ = [
    "DEFAULT_GRID",
    "JUMP_DEG",
    "QUICK_GRID",
    "SCENES",
    "MapScene",
    "free_targets",
    "grid_cells",
    "joint_jumps",
    "jump_threshold",
    "map_scene",
    "run_maps",
]

DEFAULT_GRID, QUICK_GRID = 400, 48
"""Cells along each side of the grid: full run, ``--quick``."""

JUMP_DEG = 10.0
"""A joint jump above this between neighbouring cells of the default grid counts as a
discontinuity [deg]; a coarser grid scales it with the cell size (:func:`jump_threshold`). At
400 cells over 10 link units a smooth pose changes by ~0.1-2 deg per cell; only within ~0.15
of the base, where the first joint follows the target's direction, does it pass 10 smoothly."""


def jump_threshold(grid: int) -> float:
    """The discontinuity threshold of a ``grid``-cell map [deg]: :data:`JUMP_DEG` per cell size."""
    return JUMP_DEG * DEFAULT_GRID / grid


SCENES = ("none", "paper", "random:N")
"""Scene names ``--scene`` takes."""

_BATCH: Mapping[str, Callable[..., BatchResult]] = {
    "bezier": bezier_ik.solve_batch,
    "fabrik": bezier_ik.fabrik_batch,
}

_VECTORISED = ("fabrik",)
_ROW_CHUNK = 4096
# Rows solved one by one cost the same in any chunk size; small chunks move the progress bar.
# Vectorised solvers keep the default, large chunks (their per-step cost is spread thinner).


@dataclass(frozen=True)
class MapScene:
    """The obstacles of a map.

    Attributes:
        name: As given to ``--scene``.
        obstacles: Discs (capsules) shared by every cell.
        link_radius: Radius of the link capsules [link units].
    """

    name: str
    obstacles: tuple[Capsule, ...]
    link_radius: float


def map_scene(spec: str, seed: int = 0) -> MapScene:
    """The scene named by ``spec``: ``none``, ``paper`` (Fig. 10 b's two discs), ``random:N``.

    Raises:
        ValueError: Any other name, or N not an integer >= 1.
    """
    if spec == "none":
        return MapScene(spec, (), 0.0)
    if spec == "paper":
        scene = PAPER_OBSTACLE_SCENES[1]
        return MapScene(spec, tuple(scene.obstacles), scene.link_radius)
    kind, _, count = spec.partition(":")
    if kind == "random" and count.isdigit() and int(count) >= 1:
        return MapScene(spec, map_obstacles(seed, int(count)), PAPER_LINK_RADIUS)
    raise ValueError(f"scene: expected one of none, paper, random:N (N >= 1), got {spec!r}")


def grid_cells(grid: int, joints: np.ndarray = PAPER_JOINTS) -> dict[str, np.ndarray]:
    """The cells of a ``grid`` x ``grid`` map around the base of ``joints``.

    Returns:
        ``x``, ``y``: cell centres along each axis (grid,) [link units]; ``inside``: which
        cells lie in the reachable disc (grid, grid), indexed ``[row of y, column of x]``;
        ``targets``: the centres of those cells (k, 2), in row-major order.

    Raises:
        ValueError: ``grid`` < 1.
    """
    if isinstance(grid, bool) or not isinstance(grid, int) or grid < 1:
        raise ValueError(f"grid: expected an integer >= 1 cells per side, got {grid!r}")
    total = float(bezier_ik.link_lengths(joints).sum())
    half = total * (1.0 - 1.0 / grid)  # cell centres, the outer ones half a cell inside
    base = np.asarray(joints, dtype=float)[0]
    x = base[0] + np.linspace(-half, half, grid)
    y = base[1] + np.linspace(-half, half, grid)
    gx, gy = np.meshgrid(x, y)
    inside = np.hypot(gx - base[0], gy - base[1]) <= total
    return {"x": x, "y": y, "inside": inside, "targets": np.column_stack([gx[inside], gy[inside]])}


def free_targets(targets: np.ndarray, scene: MapScene) -> np.ndarray:
    """Which targets (k, 2) a tip can touch without overlapping an obstacle (k,) bool.

    A target closer than an obstacle's radius plus the link radius lies inside the obstacle's
    reach: every pose that reaches it collides, whatever the solver.
    """
    free = np.ones(len(targets), dtype=bool)
    for c in scene.obstacles:
        free &= point_segment_distance(targets, c.a, c.b) > c.radius + scene.link_radius
    return free


def joint_jumps(joints: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """Largest relative-joint change from each cell to its four neighbours (grid, grid) [deg].

    Args:
        joints: Poses (grid, grid, m, 2) [link units]; cells outside ``inside`` are ignored.
        inside: Cells that hold a pose (grid, grid).

    Returns:
        The jump per cell, NaN outside ``inside`` (and where no neighbour is inside).
    """
    step = np.diff(joints, axis=-2)
    absolute = np.arctan2(step[..., 1], step[..., 0])
    relative = np.diff(absolute, axis=-1, prepend=math.pi / 2)
    jump = np.full(inside.shape, -np.inf)
    for axis in (0, 1):
        ahead = [slice(None)] * 2
        behind = [slice(None)] * 2
        ahead[axis], behind[axis] = slice(1, None), slice(None, -1)
        change = np.angle(np.exp(1j * (relative[tuple(ahead)] - relative[tuple(behind)])))
        edge = np.abs(change).max(axis=-1)
        both = inside[tuple(ahead)] & inside[tuple(behind)]
        edge = np.where(both, edge, -np.inf)
        jump[tuple(ahead)] = np.maximum(jump[tuple(ahead)], edge)
        jump[tuple(behind)] = np.maximum(jump[tuple(behind)], edge)
    jump = np.degrees(jump)
    return np.where(inside & np.isfinite(jump), jump, np.nan)


def _to_grid(values: np.ndarray, inside: np.ndarray, fill: Any) -> np.ndarray:
    out = np.full(inside.shape + values.shape[1:], fill, dtype=values.dtype)
    out[inside] = values
    return out


def _solve(
    name: str, cells: dict[str, np.ndarray], scene: MapScene, options: Mapping[str, Any], bar: Any
) -> tuple[BatchResult, float]:
    batch = _BATCH.get(name)
    kwargs = {
        "obstacles": scene.obstacles,
        "link_radius": scene.link_radius,
        "progress": bar.update,
        **options,
    }
    if name not in _VECTORISED:
        kwargs["chunk_size"] = _ROW_CHUNK
    began = time.perf_counter()
    if batch is None:
        result = solve_rows(name, PAPER_JOINTS, cells["targets"], **kwargs)
    else:
        result = batch(PAPER_JOINTS, cells["targets"], **kwargs)
    return result, time.perf_counter() - began


def _map(result: BatchResult, cells: dict[str, np.ndarray], seconds: float) -> dict[str, Any]:
    limit = jump_threshold(len(cells["x"]))
    inside = cells["inside"]
    joints = _to_grid(result.joints, inside, np.nan)
    jump = joint_jumps(joints, inside)
    grids = {
        "status": _to_grid(result.status, inside, -1),
        "clearance": _to_grid(result.clearance, inside, np.nan),
        "curve": _to_grid(result.curve_code, inside, -1),
        "seconds": _to_grid(result.seconds, inside, np.nan),
        "iterations": _to_grid(result.iterations, inside, -1),
        "error": _to_grid(result.error, inside, np.nan),
        "jump": jump,
        "joints": joints,
    }
    return {
        "grids": grids,
        "curve_names": list(result.curve_names),
        "summary": _summary(result, jump[inside], seconds, limit, cells["free"]),
    }


def _summary(
    result: BatchResult, jumps: np.ndarray, seconds: float, limit: float, free: np.ndarray
) -> dict[str, Any]:
    cells = len(result)
    curves = {str(name): count for name, count in result.curve_counts().items()}
    finite = jumps[np.isfinite(jumps)]
    return {
        "cells": cells,
        "reached": float(result.reached.mean()) if cells else 0.0,
        "free_cells": int(free.sum()),
        "reached_of_free": float(result.reached[free].mean()) if free.any() else 0.0,
        "statuses": {s.value: n for s, n in result.counts().items()},
        "curves": curves,
        "seconds": seconds,
        "us_per_cell": 1e6 * seconds / max(cells, 1),
        "cell_us_median": 1e6 * float(np.median(result.seconds)) if cells else math.nan,
        "cell_us_p99": 1e6 * float(np.percentile(result.seconds, 99)) if cells else math.nan,
        "iterations_max": int(result.iterations.max()) if cells else 0,
        "jump_max_deg": float(finite.max()) if finite.size else math.nan,
        "jump_p99_deg": float(np.percentile(finite, 99)) if finite.size else math.nan,
        "jump_share": float((finite > limit).mean()) if finite.size else 0.0,
        "clearance_min": float(np.min(result.clearance)) if cells else math.inf,
    }


def run_maps(
    solvers: Sequence[str] = ("bezier", "fabrik"),
    *,
    scene: str = "none",
    grid: int = DEFAULT_GRID,
    seed: int = 0,
    options: Mapping[str, Any] | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """Map the paper arm's workspace with each solver.

    Args:
        solvers: Names from :data:`bezier_ik.SOLVERS`.
        scene: ``none``, ``paper`` or ``random:N`` (see :func:`map_scene`).
        grid: Cells along each side.
        seed: Seed of the random scene.
        options: Solver options, the same for every solver.
        progress: Show a progress bar (cells) on stderr.

    Returns:
        ``settings``, ``machine``, ``scene`` (its obstacles), ``cells`` (axes and the disc
        mask) and ``maps``: per solver its ``grids`` (``status`` codes of
        :data:`bezier_ik.batch_result.STATUSES`, -1 outside the disc; ``curve`` codes into
        ``curve_names``; ``clearance``, ``seconds``, ``iterations``, ``error``, ``jump``,
        ``joints``) and ``summary``.

    Raises:
        ValueError: Unknown solver or scene, or a bad grid.
        bezier_ik.BezierIKError: Options a solver rejects.
    """
    for name in solvers:
        bezier_ik.get_solver(name)
    chosen = map_scene(scene, seed)
    cells = grid_cells(grid)
    cells["free"] = free_targets(cells["targets"], chosen)
    options = dict(options or {})
    total = len(solvers) * len(cells["targets"])
    maps: dict[str, Any] = {}
    with tqdm(total=total, desc="map", unit="cell", disable=not progress, leave=False) as bar:
        for name in solvers:
            result, seconds = _solve(name, cells, chosen, options, bar)
            maps[name] = _map(result, cells, seconds)
    return {
        "settings": {
            "solvers": list(solvers),
            "scene": scene,
            "grid": grid,
            "seed": seed,
            "options": options,
            "jump_deg": jump_threshold(grid),
            "arm": "paper arm: 5 unit links, start straight up from (0, 0)",
            "statuses": [s.value for s in STATUSES],
        },
        "machine": machine_info(
            bezier_ik=bezier_ik.__version__,
            date=datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        ),
        "scene": {
            "obstacles": list(chosen.obstacles),
            "link_radius": chosen.link_radius,
        },
        "cells": {k: v for k, v in cells.items() if k not in ("targets", "free")},
        "maps": maps,
    }
