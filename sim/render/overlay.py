"""Overlays drawn into MuJoCo's scene: the IK curve, its control polygon, target, trail, attempts.

Overlays are user geoms appended to an ``mjvScene`` after ``update_scene`` and before
``render``, so MuJoCo draws them with the same camera, depth test and lighting as the arm. They
are placed a little in front of the arm's plane (toward the camera) so the links do not hide
them. Points come in the solver's plane (paper x, y) and map to the world as (x, 0, y).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from bezier_ik.curves import sample_curve

from .backend import mujoco_module

if TYPE_CHECKING:
    import mujoco

__all__ = [
    "OverlayStyle",
    "active_contact_geoms",
    "attempt_poses",
    "draw_attempts",
    "draw_curve",
    "draw_target",
    "draw_trail",
    "highlight_geoms",
    "ik_curve",
    "plane_to_world",
]

RGBA = tuple[float, float, float, float]


@dataclass(frozen=True)
class OverlayStyle:
    """Colours [RGBA, 0-1] and sizes [link units] of the overlays.

    Attributes:
        curve: Colour of the Bezier curve.
        polygon: Colour of the control polygon P0-P1-P2.
        points: Colour of the control points.
        target: Colour of the target marker (the paper's orange circle).
        trail: Colour of the tip's trail.
        attempt: Colour of the search's rejected attempts (faint).
        contact: Colour of an obstacle while the arm touches it.
        curve_radius: Radius of the curve's tube.
        line_radius: Radius of the polygon, trail and attempt tubes.
        point_radius: Radius of the control-point spheres.
        target_radius: Radius of the target sphere.
        depth: How far in front of the arm's plane the overlays lie, toward the camera.
        curve_samples: Points sampled along a curve when the solver gave none.
        trail_points: Most points kept on the trail (older ones are thinned out).
    """

    curve: RGBA = (0.1, 0.75, 1.0, 1.0)
    polygon: RGBA = (0.85, 0.3, 0.85, 1.0)
    points: RGBA = (0.95, 0.2, 0.95, 1.0)
    target: RGBA = (1.0, 0.55, 0.0, 1.0)
    trail: RGBA = (0.55, 0.95, 0.2, 1.0)
    attempt: RGBA = (0.55, 0.35, 0.9, 0.3)
    contact: RGBA = (1.0, 0.9, 0.0, 1.0)
    curve_radius: float = 0.025
    line_radius: float = 0.012
    point_radius: float = 0.05
    target_radius: float = 0.08
    depth: float = 0.15
    curve_samples: int = 24
    trail_points: int = 30


def plane_to_world(points: npt.ArrayLike, offset: npt.ArrayLike = (0.0, 0.0, 0.0)) -> np.ndarray:
    """Map solver-plane points (x, y) to world points (x, 0, y), shifted by ``offset``.

    Args:
        points: Points (..., 2) [link units].
        offset: World shift (3,) added to every point [link units].

    Returns:
        World points (..., 3).
    """
    p = np.asarray(points, dtype=float)
    world = np.stack([p[..., 0], np.zeros_like(p[..., 0]), p[..., 1]], axis=-1)
    return world + np.asarray(offset, dtype=float)


def ik_curve(ik: Any, samples: int = 24) -> np.ndarray | None:
    """The curve an IK result's joints lie on, as a polyline (N, 2), or ``None``.

    Uses ``ik.info["curve_points"]`` when the solver sampled it, else evaluates the rational
    quadratic Bezier from ``ik.control_points`` and ``ik.info["weights"]``.
    """
    if ik is None:
        return None
    info: Mapping[str, Any] = getattr(ik, "info", {}) or {}
    points = info.get("curve_points")
    if points is not None:
        array = np.asarray(points, dtype=float)
        return array if array.ndim == 2 and len(array) >= 2 else None
    control = getattr(ik, "control_points", None)
    if control is None:
        return None
    return sample_curve(info, np.asarray(control, dtype=float), samples)


def attempt_poses(ik: Any, samples: int = 12) -> list[tuple[np.ndarray, np.ndarray | None]]:
    """The rejected attempts of a search: (joints (m, 2), curve polyline or ``None``) each."""
    if ik is None:
        return []
    info: Mapping[str, Any] = getattr(ik, "info", {}) or {}
    poses = []
    for attempt in info.get("attempts", ()) or ():
        joints = np.asarray(attempt["joints"], dtype=float)
        control = attempt.get("control_points")
        curve = None
        if control is not None:
            curve = sample_curve(attempt, np.asarray(control, dtype=float), samples)
        poses.append((joints, curve))
    return poses


def active_contact_geoms(contacts: Iterable[Any], time: float, hold: float) -> set[str]:
    """Names of the geoms touching at ``time`` [s].

    A contact (``sim.pipeline.contacts.Contact``) lasts from ``time`` for ``duration`` [s]; it
    stays lit for ``hold`` [s] more so that a brief touch shows in at least one frame. Near
    misses (negative ``depth``: the pair came close but never touched) are not contacts.
    """
    names: set[str] = set()
    for contact in contacts:
        if float(getattr(contact, "depth", 0.0)) < 0:
            continue
        start = float(contact.time)
        end = start + float(getattr(contact, "duration", 0.0)) + hold
        if start - 1e-9 <= time <= end:
            names.update(_contact_names(contact))
    return names


def _contact_names(contact: Any) -> tuple[str, ...]:
    for attr in ("geoms", "geom_names", "names"):
        value = getattr(contact, attr, None)
        if value is not None:
            return tuple(str(v) for v in value)
    return tuple(
        str(getattr(contact, attr)) for attr in ("geom1", "geom2") if hasattr(contact, attr)
    )


_ZERO3 = np.zeros(3)
_EYE9 = np.eye(3).ravel()


def _add_geom(scene: mujoco.MjvScene, kind: int, rgba: RGBA) -> Any | None:
    mujoco = mujoco_module()
    if scene.ngeom >= scene.maxgeom:
        return None
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(geom, kind, _ZERO3, _ZERO3, _EYE9, np.asarray(rgba, dtype=np.float32))
    geom.category = mujoco.mjtCatBit.mjCAT_DECOR
    geom.emission = 0.4
    scene.ngeom += 1
    return geom


def _sphere(scene: mujoco.MjvScene, centre: np.ndarray, radius: float, rgba: RGBA) -> None:
    mujoco = mujoco_module()
    geom = _add_geom(scene, mujoco.mjtGeom.mjGEOM_SPHERE, rgba)
    if geom is not None:
        geom.size[:] = radius
        geom.pos[:] = centre


def _polyline(scene: mujoco.MjvScene, points: np.ndarray, radius: float, rgba: RGBA) -> None:
    mujoco = mujoco_module()
    points = np.asarray(points, dtype=float)
    if len(points) < 2:
        return
    # Skip zero-length segments (as np.allclose would), checked for all segments at once.
    a, b = points[:-1], points[1:]
    keep = ~np.all(np.abs(b - a) <= 1e-8 + 1e-5 * np.abs(a), axis=1)
    for i in np.flatnonzero(keep):
        geom = _add_geom(scene, mujoco.mjtGeom.mjGEOM_CAPSULE, rgba)
        if geom is None:
            return
        mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, radius, a[i], b[i])


def draw_curve(
    scene: mujoco.MjvScene, ik: Any, offset: np.ndarray, style: OverlayStyle = OverlayStyle()
) -> None:
    """Draw an IK result's curve, control polygon and control points (when it has them)."""
    curve = ik_curve(ik, style.curve_samples)
    if curve is not None:
        _polyline(scene, plane_to_world(curve, offset), style.curve_radius, style.curve)
    control = getattr(ik, "control_points", None) if ik is not None else None
    if control is not None:
        world = plane_to_world(np.asarray(control, dtype=float), offset)
        _polyline(scene, world, style.line_radius, style.polygon)
        for point in world:
            _sphere(scene, point, style.point_radius, style.points)


def draw_attempts(
    scene: mujoco.MjvScene,
    attempts: Sequence[tuple[np.ndarray, np.ndarray | None]],
    offset: np.ndarray,
    style: OverlayStyle = OverlayStyle(),
) -> None:
    """Draw rejected attempts faintly: each pose's links and, if any, its curve."""
    for joints, curve in attempts:
        _polyline(scene, plane_to_world(joints, offset), 2 * style.line_radius, style.attempt)
        if curve is not None:
            _polyline(scene, plane_to_world(curve, offset), style.line_radius, style.attempt)


def draw_target(
    scene: mujoco.MjvScene,
    target: npt.ArrayLike,
    offset: np.ndarray,
    style: OverlayStyle = OverlayStyle(),
) -> None:
    """Draw the target as a sphere."""
    _sphere(scene, plane_to_world(target, offset), style.target_radius, style.target)


def draw_trail(
    scene: mujoco.MjvScene, tips: np.ndarray, style: OverlayStyle = OverlayStyle()
) -> None:
    """Draw the tip's path so far; ``tips`` are world points (N, 3), thinned to a few dozen."""
    points = np.asarray(tips, dtype=float)
    if len(points) > style.trail_points:
        keep = np.unique(np.linspace(0, len(points) - 1, style.trail_points).round().astype(int))
        points = points[keep]
    if len(points) >= 2:
        _polyline(scene, points, style.line_radius, style.trail)


def highlight_geoms(scene: mujoco.MjvScene, geom_ids: Iterable[int], rgba: RGBA) -> None:
    """Recolour the scene's copies of the model geoms ``geom_ids`` (the model is untouched)."""
    mujoco = mujoco_module()
    ids = set(geom_ids)
    if not ids:
        return
    for i in range(scene.ngeom):
        geom = scene.geoms[i]
        if geom.objtype == mujoco.mjtObj.mjOBJ_GEOM and geom.objid in ids:
            geom.rgba[:] = rgba
            geom.emission = 0.5
