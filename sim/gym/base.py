"""The MuJoCo side of ``BezierIK/PlanarArmReach-v0``: model, watched physics steps, rendering.

:class:`PlanarArmBase` knows the arm and its scene, not the task: it picks the model (compiled,
or an MJCF file, :mod:`sim.gym.model`), steps the physics one step at a time so that no contact
is missed, reads MuJoCo's warning counters from its arrays, renders fast off-screen frames from
a free camera framing the ``side`` view, and reads the chain and the tip. The task (episodes,
reward, termination, the observation) is :class:`sim.gym.env.PlanarArmReachEnv`.
"""

from __future__ import annotations

import os
from typing import Any

import mujoco
import numpy as np
import numpy.typing as npt
from gymnasium.envs.mujoco import MujocoEnv

from bezier_ik.chain import link_lengths, reach_limits

from .. import _checks
from ..pipeline.scene import ARM5_SCENE
from . import arguments
from .arguments import OFFSCREEN_MODES
from .model import FAST_RENDER_FLAGS, check_camera, env_model, fast_render, scene_facts
from .observation import observation_space

__all__ = ["PlanarArmBase"]


class PlanarArmBase(MujocoEnv):
    """A planar arm in MuJoCo, stepped with a collision watch and rendered fast.

    Args:
        joints: Home chain (m, 2) [link units], or None (the paper's arm; or the file's).
        xml_file: An MJCF file in this project's form, or None (the compiled scene).
        obstacle_slots: Obstacle slots K in the observation (default: 3, or the file's).
        link_radius: Link capsule radius [link units] (default 0.05, or the file's).
        frame_skip: Physics steps per env step, >= 1.
        default_camera_config: Entries that override the free camera's side view.
        fast_render: Shadows, multisampling, skybox and reflections off.
        render_mode: None or one of :func:`sim.gym.arguments.render_modes_here`.
        collision_depth: Contact depth that counts as a collision [link units].
        mujoco_kwargs: ``width``, ``height``, ``camera_name``, ``camera_id``, ``max_geom``,
            ``visual_options`` for ``MujocoEnv``.

    Raises:
        FileNotFoundError, TypeError, ValueError: A bad argument (the message names it).
    """

    def __init__(
        self,
        *,
        joints: npt.ArrayLike | None,
        xml_file: str | os.PathLike[str] | None,
        obstacle_slots: int | None,
        link_radius: float | None,
        frame_skip: int,
        default_camera_config: dict[str, Any] | None,
        fast_render: bool,
        render_mode: str | None,
        collision_depth: float,
        mujoco_kwargs: dict[str, Any],
    ) -> None:
        arguments.check_render_mode(render_mode)
        mujoco_kwargs = arguments.mujoco_env_keywords(mujoco_kwargs)
        self._fast_render = bool(fast_render)
        self._collision_depth = _checks.number("collision_depth", collision_depth, low=0.0)
        self._model = env_model(joints, xml_file, obstacle_slots, link_radius)
        facts = scene_facts(self._model)
        self._home, self._scene, self._link_radius = facts.home, facts.index, facts.link_radius
        self._r_min, self._reach = reach_limits(link_lengths(self._home))
        self._slots = arguments.slot_count(obstacle_slots, len(self._scene.slots))
        MujocoEnv.__init__(
            self,
            str(ARM5_SCENE if xml_file is None else os.path.abspath(xml_file)),
            _checks.count("frame_skip", frame_skip, low=1),
            observation_space=observation_space(self._scene.n_links, self._slots),
            render_mode=render_mode,
            default_camera_config={**facts.camera, **dict(default_camera_config or {})},
            **mujoco_kwargs,
        )
        check_camera(self.model, mujoco_kwargs.get("camera_name"))
        self.metadata = {
            "render_modes": arguments.render_modes_here(),
            "render_fps": round(1.0 / self.dt),
        }
        self._floor_height = self._scene.floor_height(self.model)
        self._collision_kind = ""
        bodies = self._scene.bodies
        consecutive = len(bodies) and np.array_equal(bodies, np.arange(bodies[0], bodies[-1] + 1))
        self._link_slice = slice(int(bodies[0]), int(bodies[-1]) + 1) if consecutive else None

    # ---- MujocoEnv hooks ---------------------------------------------------------------------

    def _initialize_simulation(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """The model chosen in ``__init__`` (compiled or from ``xml_file``), sized to render."""
        model = self._model
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        if self._fast_render:
            fast_render(model)
        return model, mujoco.MjData(model)

    def _step_mujoco_simulation(self, ctrl: np.ndarray, n_frames: int) -> None:
        # One physics step at a time, so that a contact is seen at every step, not only at
        # the end of the control period; data.ncon is 0 at almost every step.
        self.data.ctrl[:] = ctrl
        self._collision_kind = ""
        for _ in range(n_frames):
            mujoco.mj_step(self.model, self.data)
            if self.data.ncon and not self._collision_kind:
                self._collision_kind = self._scene.collision_kind(self.data, self._collision_depth)

    def render(self) -> Any:
        """A frame in ``render_mode``: an array, a (rgb, depth) tuple, or None for ``human``."""
        if self._fast_render and self.render_mode in OFFSCREEN_MODES:
            # The viewer (and its scene) is created on first use; the flags live in the scene.
            viewer = self.mujoco_renderer._get_viewer(self.render_mode)  # noqa: SLF001
            for flag in FAST_RENDER_FLAGS:
                viewer.scn.flags[flag] = False
        return super().render()

    # ---- what the task reads -----------------------------------------------------------------

    @property
    def collision_kind(self) -> str:
        """What the arm hit during the last step: "obstacle", "floor", "self", or ""."""
        return self._collision_kind

    def warning_count(self) -> int:
        """MuJoCo warnings raised so far in this ``data`` (all kinds, from its counters)."""
        return int(self.data.warning.number.sum())

    def chain(self) -> np.ndarray:
        """Joint positions now, base first, tip last (n+1, 2) [link units].

        The same as ``SceneIndex.chain``; link bodies with consecutive ids (every model built
        or loaded here) are read as one slice, four times faster than by index (every step).
        """
        if self._link_slice is None:
            return self._scene.chain(self.data)
        chain = np.empty((self._scene.n_links + 1, 2))
        chain[:-1] = self.data.xpos[self._link_slice, ::2]
        chain[-1] = self.data.site_xpos[self._scene.tip_site, ::2]
        return chain

    @property
    def reach(self) -> float:
        """Length of the chain: the outer radius of its workspace [link units]."""
        return self._reach

    @property
    def obstacle_slots(self) -> int:
        """Number of obstacle slots K in the observation (a file may hold more, parked)."""
        return self._slots

    @property
    def home(self) -> np.ndarray:
        """Joint positions at ``qpos = 0`` (n+1, 2) [link units] (a copy)."""
        return self._home.copy()
