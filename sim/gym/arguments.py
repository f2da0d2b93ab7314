"""Argument checks of :class:`sim.gym.env.PlanarArmReachEnv`.

The episode distribution, the episode end, reset options, the keywords passed on to
``MujocoEnv``, and which render modes work here.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from bezier_ik.obstacles import Capsule

from .. import _checks
from ..pipeline.index import as_capsules

__all__ = [
    "MUJOCO_ENV_KEYWORDS",
    "EpisodeEnd",
    "OFFSCREEN_MODES",
    "RESET_OPTIONS",
    "check_render_mode",
    "distribution",
    "given_obstacles",
    "human_render_available",
    "mujoco_env_keywords",
    "render_modes_here",
    "reset_options",
    "slot_count",
]

OFFSCREEN_MODES = ("rgb_array", "depth_array", "rgbd_tuple")
"""Render modes that need no display."""

MUJOCO_ENV_KEYWORDS = ("width", "height", "camera_id", "camera_name", "max_geom", "visual_options")
"""``MujocoEnv`` arguments the env passes on through ``**kwargs``."""


def human_render_available() -> bool:
    """Whether ``render_mode="human"`` can open a window here.

    It needs a display (``DISPLAY`` or ``WAYLAND_DISPLAY``) and MuJoCo on the GLFW backend
    (``MUJOCO_GL=glfw``, set before ``sim`` is imported; ``sim`` defaults to headless ``egl``).
    """
    has_display = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return has_display and os.environ.get("MUJOCO_GL") == "glfw"


def render_modes_here() -> list[str]:
    """The render modes that work in this process.

    The off-screen ones, and ``human`` where a window can open (:func:`human_render_available`).
    """
    return [*OFFSCREEN_MODES, *(["human"] if human_render_available() else [])]


def check_render_mode(render_mode: str | None) -> None:
    """Refuse a render mode that cannot work here, saying why.

    Raises:
        ValueError: Not one of :func:`render_modes_here`; for ``"human"`` the message says
            what is missing and what to use instead.
    """
    modes = render_modes_here()
    if render_mode is None or render_mode in modes:
        return
    if render_mode == "human":
        display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or "none"
        raise ValueError(
            "render_mode='human': expected a display and MUJOCO_GL=glfw (set before importing "
            f"sim), got display {display!r} and MUJOCO_GL={os.environ.get('MUJOCO_GL')!r}; "
            "render off-screen with 'rgb_array' (gymnasium.wrappers.RecordVideo saves it)"
        )
    raise ValueError(f"render_mode: expected None or one of {modes}, got {render_mode!r}")


def mujoco_env_keywords(kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The ``**kwargs`` for ``MujocoEnv``, checked by name.

    Raises:
        TypeError: A keyword that neither the env nor ``MujocoEnv`` takes (lists the valid ones).
    """
    unknown = sorted(set(kwargs) - set(MUJOCO_ENV_KEYWORDS))
    if unknown:
        raise TypeError(
            f"PlanarArmReachEnv: unexpected keyword argument(s) {unknown}; besides its own, it "
            f"passes {list(MUJOCO_ENV_KEYWORDS)} on to MujocoEnv"
        )
    return dict(kwargs)


def given_obstacles(value: Any, slots: int) -> tuple[Capsule, ...]:
    """``options["obstacles"]`` of a reset, checked against the slot count.

    Raises:
        ValueError: Not capsules, or more of them than ``slots``.
    """
    items = as_capsules(value, "options['obstacles']")
    if len(items) > slots:
        raise ValueError(
            f"options['obstacles']: expected at most obstacle_slots={slots} obstacles, "
            f"got {len(items)}"
        )
    return items


def distribution(
    slots: int,
    obstacle_count: tuple[int, int] | None,
    obstacle_radius: tuple[float, float],
    capsule_probability: float,
    capsule_length: tuple[float, float],
    obstacle_margin: float,
    target_distance: tuple[float, float],
    target_clearance: float,
) -> dict[str, Any]:
    """The validated episode distribution: keyword arguments of ``EpisodeSampler``.

    Raises:
        TypeError, ValueError: An argument of the wrong type or out of range.
    """
    low, high = (0, slots) if obstacle_count is None else obstacle_count
    count = (_checks.count("obstacle_count[0]", low), _checks.count("obstacle_count[1]", high))
    if not count[0] <= count[1] <= slots:
        raise ValueError(
            f"obstacle_count: expected 0 <= low <= high <= obstacle_slots={slots}, "
            f"got {obstacle_count!r}"
        )
    return {
        "obstacle_count": count,
        "obstacle_radius": _checks.interval("obstacle_radius", obstacle_radius, low=0.0),
        "capsule_probability": _checks.number(
            "capsule_probability", capsule_probability, low=0.0, high=1.0
        ),
        "capsule_length": _checks.interval("capsule_length", capsule_length, low=0.0),
        "margin": _checks.number("obstacle_margin", obstacle_margin, low=0.0),
        "target_distance": _checks.interval("target_distance", target_distance, low=0.0, high=1.0),
        "target_clearance": _checks.number("target_clearance", target_clearance, low=0.0),
    }


def slot_count(obstacle_slots: int | None, model_slots: int) -> int:
    """Obstacle slots K of the observation: all the model's by default, at most that many.

    Raises:
        TypeError, ValueError: Not an integer, < 0, or more than the model has.
    """
    if obstacle_slots is None:
        return model_slots
    slots = _checks.count("obstacle_slots", obstacle_slots)
    if slots > model_slots:
        raise ValueError(
            f"obstacle_slots: expected at most the model's {model_slots} slots, got {slots}"
        )
    return slots


@dataclass(frozen=True)
class EpisodeEnd:
    """When an episode terminates: on the target and settled, or on a collision.

    Attributes:
        reach_tolerance: Tip error under which the arm is on the target [link units], > 0.
        settle_speed: Joint speed under which the arm is settled [rad/s], >= 0.
        on_reach: Terminate once on the target and settled.
        on_collision: Terminate on a collision.
    """

    reach_tolerance: float
    settle_speed: float
    on_reach: bool
    on_collision: bool

    @classmethod
    def checked(
        cls,
        reach_tolerance: float,
        settle_speed: float,
        terminate_on_reach: bool,
        terminate_on_collision: bool,
    ) -> EpisodeEnd:
        """The episode end of the env's arguments, checked.

        Raises:
            TypeError, ValueError: A number of the wrong type or out of range.
        """
        return cls(
            _checks.number("reach_tolerance", reach_tolerance, low=0.0, open_low=True),
            _checks.number("settle_speed", settle_speed, low=0.0),
            bool(terminate_on_reach),
            bool(terminate_on_collision),
        )

    def settled(self, distance: float, qvel: np.ndarray) -> bool:
        """On the target (``distance`` [link units]), every joint slower than ``settle_speed``.

        The speeds ``qvel`` [rad/s] are looked at only on the target (most steps are not).
        """
        if distance > self.reach_tolerance:
            return False
        return not qvel.size or float(np.abs(qvel).max()) <= self.settle_speed


RESET_OPTIONS = ("target", "obstacles")
"""Keys ``reset(options=...)`` takes."""


def reset_options(options: Mapping[str, Any] | None) -> dict[str, Any]:
    """``reset(options=...)`` as a dict, its keys checked.

    Raises:
        ValueError: An unknown key (lists the valid ones).
    """
    given = dict(options or {})
    unknown = sorted(set(given) - set(RESET_OPTIONS))
    if unknown:
        raise ValueError(
            f"reset options: unknown key(s) {unknown}; valid keys: 'target', 'obstacles'"
        )
    return given
