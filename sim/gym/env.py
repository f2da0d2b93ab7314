"""The gymnasium environment ``BezierIK/PlanarArmReach-v0``: a planar arm reaching a target.

Written after Gymnasium's ``reacher_v5.py``: the class docstring is the specification.
"""

from __future__ import annotations

import math
import os
from typing import Any

import mujoco
import numpy as np
import numpy.typing as npt
from gymnasium import utils
from gymnasium.envs.mujoco import MujocoEnv
from gymnasium.spaces import Box

from bezier_ik.chain import as_joints, as_point, link_lengths, reach_limits
from bezier_ik.obstacles import Capsule
from bezier_ik.scenes import PAPER_JOINTS

from .. import _checks
from .._gl import close_at_exit
from ..pipeline.arm import COLLISION_DEPTH
from ..pipeline.index import SceneIndex, as_capsules, set_obstacles, set_target
from ..pipeline.scene import ARM5_SCENE, build_scene
from ..problems import EpisodeSampler

__all__ = ["OBSTACLE_FEATURES", "PlanarArmReachEnv", "human_render_available"]

OBSTACLE_FEATURES = 6
"""Observation entries per obstacle slot: first end (2), second end (2), radius, present."""


def human_render_available() -> bool:
    """Whether ``render_mode="human"`` can open a window here.

    It needs a display (``DISPLAY`` or ``WAYLAND_DISPLAY``) and MuJoCo on the GLFW backend
    (``MUJOCO_GL=glfw``; ``sim`` defaults to headless ``egl``). Decided once, when this module is
    imported, because gymnasium reads ``metadata`` from the class.
    """
    has_display = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return has_display and os.environ.get("MUJOCO_GL") == "glfw"


_RENDER_MODES = ["rgb_array", "depth_array"] + (["human"] if human_render_available() else [])


class PlanarArmReachEnv(MujocoEnv, utils.EzPickle):
    r"""A planar serial arm in a vertical plane reaches a target among capsule obstacles.

    ## Description
    The arm of ``sim.pipeline.scene.build_scene`` (by default the paper's: five unit links standing
    straight up from the origin on a floor) moves in the world x-z plane; the solver's plane is
    (x, y) = world (x, z). Each hinge is driven by a position actuator, so an action is the set
    of joint-angle *setpoints* an IK solver produces (``sim.joint_angles(joints)``), not torques.
    A target and up to ``obstacle_slots`` obstacles (discs or capsules in the plane) are drawn
    at each reset. Lengths are in link units (the paper's links are 1 long) and MuJoCo metres.

    ## Action Space
    ``Box(low, high, (n,), float32)`` with ``n`` joints and bounds from the actuators'
    ``ctrlrange``. Action ``i`` is the absolute angle setpoint of ``joint{i+1}``, relative to the
    previous link (joint 1: from straight up), counter-clockwise positive in the solver's plane.

    | Num | Action                          | Min             | Max             | Name      | Unit |
    |-----|---------------------------------|-----------------|-----------------|-----------|------|
    | i   | angle setpoint of joint ``i+1`` | ctrlrange[i, 0] | ctrlrange[i, 1] | joint{i+1}| rad  |

    MuJoCo clamps a setpoint outside ``ctrlrange``; ``info["out_of_range"]`` counts them. The
    box is in radians on purpose, not normalised to [-1, 1]: an IK solver's angles go straight
    in (wrap it in ``gymnasium.wrappers.RescaleAction`` for a learner that wants [-1, 1]).

    ## Observation Space
    ``Box(-inf, inf, (2n + 4 + 6K,), float64)`` with ``K = obstacle_slots``:

    | Num             | Observation                                   | Unit              |
    |-----------------|-----------------------------------------------|-------------------|
    | 0 .. n-1        | joint angles ``qpos`` (as the actions)        | rad               |
    | n .. 2n-1       | joint angular velocities ``qvel``             | rad/s             |
    | 2n, 2n+1        | tip position x, y (site ``tip``)              | link units        |
    | 2n+2, 2n+3      | target position x, y                          | link units        |
    | 2n+4+6k + 0, 1  | obstacle slot k: first end ``a`` (disc centre)| link units        |
    | 2n+4+6k + 2, 3  | obstacle slot k: second end ``b`` (= a: disc) | link units        |
    | 2n+4+6k + 4     | obstacle slot k: radius                       | link units        |
    | 2n+4+6k + 5     | obstacle slot k: present (1) or empty (0)     | flag              |

    Empty slots are all zeros. Obstacles fill slots in the order they were given or drawn.

    ## Rewards
    ``reward = reward_dist + reward_collision + reward_ctrl`` (each term is in ``info``):

    - ``reward_dist = -w_dist * |tip - target|`` after the step.
    - ``reward_collision = -w_collision`` if the arm collided during the step (a contact between
      a link and an obstacle, the floor, or a non-adjacent link, deeper than
      ``collision_depth``, default ``sim.pipeline.arm.COLLISION_DEPTH``, at any of the
      ``frame_skip`` physics steps), else 0.
    - ``reward_ctrl = -w_ctrl * |action - previous action|^2``: setpoints are absolute, so the
      cost is on how much they jump per step (the first step compares with the reset pose).

    ## Starting State
    ``qpos`` is the home pose (all zeros: the arm straight up) plus
    ``U(-reset_noise_scale, reset_noise_scale)`` per joint (default 0), ``qvel`` is zero.
    The target is drawn uniformly over the area of the reachable annulus between
    ``target_distance[0]`` and ``target_distance[1]`` times the chain's length from the base,
    outside its inner dead zone, at least ``target_clearance`` above the floor. Then
    ``U{obstacle_count}`` obstacles are drawn: discs, or capsules with probability
    ``capsule_probability`` (length ``U(capsule_length)``, any direction), radius
    ``U(obstacle_radius)``, centre in the disc of the chain's reach; each keeps
    ``obstacle_margin`` clear of the base, the target and the arm's start pose, and stays above
    the floor. ``reset(options={"target": (x, y), "obstacles": [Capsule, ...]})`` sets either or
    both instead (drawn obstacles still avoid a given target).

    ## Episode End
    ### Termination
    - ``terminate_on_reach`` (default True): the tip is within ``reach_tolerance`` of the target
      and every joint turns slower than ``settle_speed`` (``info["settled"]``).
    - ``terminate_on_collision`` (default True): a collision (see Rewards) during the step.

    ### Truncation
    Left to ``TimeLimit``: ``gymnasium.make`` applies ``max_episode_steps=200`` (4 s at the
    default 50 Hz control rate).

    ## Simulation
    The scene is compiled in memory by ``sim.pipeline.scene.build_scene(joints, obstacle_slots=K)``:
    ``_initialize_simulation`` (MujocoEnv's documented hook for creating ``MjModel``/``MjData``)
    is overridden, so no temporary XML file is written; the path handed to ``MujocoEnv`` only
    passes its existence check and names this kind of scene. Obstacles and target are moved in
    place at reset (``sim.pipeline.index.set_obstacles``, ``set_target``), so one model serves every
    episode. The physics timestep is the model's (2 ms); one ``step`` is ``frame_skip``
    (default 10) physics steps, so ``dt = 0.02 s`` and ``metadata["render_fps"] = 50``.

    ## Rendering
    ``rgb_array`` (``(height, width, 3)`` uint8) and ``depth_array`` (``(height, width)``
    float32, OpenGL depth-buffer values in [0, 1], as ``MujocoRenderer`` returns them) render
    off-screen with no display (``MUJOCO_GL=egl`` by default, see ``sim._gl``).
    ``human`` is listed in ``metadata["render_modes"]`` only where
    :func:`human_render_available` (a display and ``MUJOCO_GL=glfw``), decided when this
    module is imported: gymnasium's ``check_env`` opens a window for every listed "human" mode
    and aborts a headless process. The default camera is the scene's ``side`` camera.

    ## Info
    Reset and step: ``chain`` (joint positions (n+1, 2), from MuJoCo, base first, tip last),
    ``target`` (2,), ``obstacles`` (tuple of ``bezier_ik.Capsule``), ``link_radius``,
    ``floor_height`` (paper y of the floor surface; ``-inf`` without a floor),
    ``distance`` (|tip - target|), ``settled``. Step also: the reward terms, ``collided``,
    ``collision_kind`` ("obstacle", "floor", "self" or ""), ``out_of_range`` and ``warnings``
    (MuJoCo warnings raised during the step; the arm model is meant to keep this at 0).
    ``chain``, ``target``, ``obstacles`` and ``link_radius`` are what a solver needs::

        result = bezier_ik.SOLVERS["fabrik"](info["chain"], info["target"],
                                             obstacles=info["obstacles"],
                                             link_radius=info["link_radius"])

    ## Arguments
    | Parameter                 | Type           | Default     | Description                  |
    |---------------------------|----------------|-------------|------------------------------|
    | ``joints``                | (m, 2) array   | paper's arm | home chain [link units]      |
    | ``obstacle_slots``        | int            | 3           | K: slots in obs and model    |
    | ``obstacle_count``        | (int, int)     | (0, K)      | drawn count, inclusive       |
    | ``link_radius``           | float          | 0.05        | link capsules [link units]   |
    | ``obstacle_radius``       | (float, float) | (0.1, 0.3)  | drawn radius [link units]    |
    | ``capsule_probability``   | float          | 0.5         | chance of a capsule, not disc|
    | ``capsule_length``        | (float, float) | (0.2, 0.8)  | capsule axis [link units]    |
    | ``obstacle_margin``       | float          | 0.1         | gap kept at reset [units]    |
    | ``target_distance``       | (float, float) | (0.2, 0.95) | target radius / chain length |
    | ``target_clearance``      | float          | 0.1         | target above floor [units]   |
    | ``reach_tolerance``       | float          | 0.01        | settled tip error [units]    |
    | ``settle_speed``          | float          | 0.01        | settled joint speed [rad/s]  |
    | ``collision_depth``       | float          | 1e-5        | contact depth counted [units]|
    | ``terminate_on_reach``    | bool           | True        | see Episode End              |
    | ``terminate_on_collision``| bool           | True        | see Episode End              |
    | ``reward_dist_weight``    | float          | 1.0         | ``w_dist``                   |
    | ``reward_collision_weight``| float         | 10.0        | ``w_collision``              |
    | ``reward_control_weight`` | float          | 0.01        | ``w_ctrl``                   |
    | ``reset_noise_scale``     | float          | 0.0         | start pose noise [rad]       |
    | ``frame_skip``            | int            | 10          | physics steps per ``step``   |

    ``render_mode``, ``width``, ``height``, ``camera_name`` (default ``"side"``), ``camera_id``,
    ``default_camera_config`` and ``visual_options`` are as in ``MujocoEnv``.

    ## Version History
    * v0: initial version.
    """

    metadata: dict[str, Any] = {"render_modes": list(_RENDER_MODES)}  # noqa: RUF012

    def __init__(
        self,
        joints: npt.ArrayLike | None = None,
        *,
        obstacle_slots: int = 3,
        obstacle_count: tuple[int, int] | None = None,
        link_radius: float = 0.05,
        obstacle_radius: tuple[float, float] = (0.1, 0.3),
        capsule_probability: float = 0.5,
        capsule_length: tuple[float, float] = (0.2, 0.8),
        obstacle_margin: float = 0.1,
        target_distance: tuple[float, float] = (0.2, 0.95),
        target_clearance: float = 0.1,
        reach_tolerance: float = 0.01,
        settle_speed: float = 0.01,
        collision_depth: float = COLLISION_DEPTH,
        terminate_on_reach: bool = True,
        terminate_on_collision: bool = True,
        reward_dist_weight: float = 1.0,
        reward_collision_weight: float = 10.0,
        reward_control_weight: float = 0.01,
        reset_noise_scale: float = 0.0,
        frame_skip: int = 10,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        camera_name: str | None = None,
        camera_id: int | None = None,
        default_camera_config: dict[str, float] | None = None,
        visual_options: dict[int, bool] | None = None,
    ) -> None:
        arguments = {k: v for k, v in locals().items() if k not in ("self", "__class__")}
        utils.EzPickle.__init__(self, **arguments)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            hint = " ('human' needs a display and MUJOCO_GL=glfw)" if render_mode == "human" else ""
            raise ValueError(
                f"render_mode: expected None or one of {self.metadata['render_modes']}, "
                f"got {render_mode!r}{hint}"
            )

        self._home = as_joints(PAPER_JOINTS if joints is None else joints, name="joints")
        self._lengths = link_lengths(self._home)
        r_min, self._reach = reach_limits(self._lengths)
        self._slots = _checks.count("obstacle_slots", obstacle_slots, low=0)
        self._link_radius = _checks.number("link_radius", link_radius, low=0.0, open_low=True)
        # The episode distribution; the floor is read from the compiled model.
        distribution = _distribution(
            self._slots,
            obstacle_count,
            obstacle_radius,
            capsule_probability,
            capsule_length,
            obstacle_margin,
            target_distance,
            target_clearance,
        )
        self._reach_tolerance = _checks.number(
            "reach_tolerance", reach_tolerance, low=0.0, open_low=True
        )
        self._settle_speed = _checks.number("settle_speed", settle_speed, low=0.0)
        self._collision_depth = _checks.number("collision_depth", collision_depth, low=0.0)
        self._terminate_on_reach = bool(terminate_on_reach)
        self._terminate_on_collision = bool(terminate_on_collision)
        self._w_dist = _checks.number("reward_dist_weight", reward_dist_weight)
        self._w_collision = _checks.number("reward_collision_weight", reward_collision_weight)
        self._w_ctrl = _checks.number("reward_control_weight", reward_control_weight)
        self._reset_noise_scale = _checks.number("reset_noise_scale", reset_noise_scale, low=0.0)
        frame_skip = _checks.count("frame_skip", frame_skip, low=1)
        self._options: dict[str, Any] = {}

        n = len(self._lengths)
        observation_space = Box(
            low=-np.inf,
            high=np.inf,
            shape=(2 * n + 4 + OBSTACLE_FEATURES * self._slots,),
            dtype=np.float64,
        )
        MujocoEnv.__init__(
            self,
            _MODEL_PATH,
            frame_skip,
            observation_space=observation_space,
            render_mode=render_mode,
            width=width,
            height=height,
            camera_id=camera_id,
            camera_name=("side" if camera_name is None and camera_id is None else camera_name),
            default_camera_config=default_camera_config,
            visual_options=visual_options,
        )
        # Its GL context (made on the first render) is freed before interpreter teardown.
        close_at_exit(self.mujoco_renderer)
        self.metadata = {
            "render_modes": list(_RENDER_MODES),
            "render_fps": round(1.0 / self.dt),
        }
        self._scene = SceneIndex(self.model)
        self._floor_height = self._scene.floor_height(self.model)
        self._sampler = EpisodeSampler(
            base=self._home[0].copy(),
            reach=self._reach,
            r_min=r_min,
            link_radius=self._link_radius,
            floor=self._floor_height,
            **distribution,
        )
        self._target = np.zeros(2)
        self._obstacles: tuple[Capsule, ...] = ()
        self._previous_action = np.zeros(n)
        self._collision_kind = ""

    # ---- MujocoEnv hooks ---------------------------------------------------------------------

    def _initialize_simulation(self) -> tuple[mujoco.MjModel, mujoco.MjData]:
        """Compile the scene in memory (no XML file) with K obstacle slots."""
        model = build_scene(self._home, link_radius=self._link_radius, obstacle_slots=self._slots)
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, self.width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, self.height)
        return model, mujoco.MjData(model)

    def _step_mujoco_simulation(self, ctrl: np.ndarray, n_frames: int) -> None:
        # One physics step at a time, so that a contact is seen at every step, not only at
        # the end of the control period.
        self.data.ctrl[:] = ctrl
        self._collision_kind = ""
        for _ in range(n_frames):
            mujoco.mj_step(self.model, self.data)
            if self.data.ncon and not self._collision_kind:
                self._collision_kind = self._scene.collision_kind(self.data, self._collision_depth)

    def reset_model(self) -> np.ndarray:
        """Start pose, then the episode's target and obstacles (drawn or from ``options``)."""
        noise = self._reset_noise_scale
        qpos = self.init_qpos + self.np_random.uniform(-noise, noise, size=self.model.nq)
        self.set_state(qpos, np.zeros(self.model.nv))
        options = self._options
        start = self._chain()
        if "target" in options:
            target = as_point(options["target"], name="options['target']")
        else:
            target = self._sampler.target(self.np_random)
        if "obstacles" in options:
            obstacles = _given_obstacles(options["obstacles"], self._slots)
        else:
            obstacles = self._sampler.obstacles(self.np_random, start, target)
        self._target, self._obstacles = target, obstacles
        set_obstacles(self.model, obstacles, self._scene)
        set_target(self.model, self.data, target, self._scene)
        mujoco.mj_forward(self.model, self.data)
        self._previous_action = self.data.qpos.copy()
        return self._get_obs()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset to a new episode; ``options`` may set ``"target"`` and ``"obstacles"``.

        Raises:
            ValueError: Unknown option keys, a bad target, or more obstacles than slots.
        """
        options = dict(options or {})
        unknown = sorted(set(options) - {"target", "obstacles"})
        if unknown:
            raise ValueError(
                f"reset options: unknown key(s) {unknown}; valid keys: 'target', 'obstacles'"
            )
        self._options = options
        try:
            return super().reset(seed=seed, options=options)
        finally:
            self._options = {}

    def _get_reset_info(self) -> dict[str, Any]:
        return self._state_info()

    def step(self, action: npt.ArrayLike) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Send joint-angle setpoints and advance ``frame_skip`` physics steps.

        Raises:
            ValueError: ``action`` does not have shape ``(n,)`` or is not finite.
        """
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape:
            raise ValueError(
                f"action: expected joint-angle setpoints of shape {self.action_space.shape} "
                f"[rad], got shape {action.shape}"
            )
        if not np.all(np.isfinite(action)):
            raise ValueError(f"action: expected finite setpoints [rad], got {action}")
        warnings_before = sum(int(w.number) for w in self.data.warning)
        self.do_simulation(action, self.frame_skip)

        low, high = self.model.actuator_ctrlrange.T
        out_of_range = int(np.count_nonzero((action < low) | (action > high)))
        collided = bool(self._collision_kind)
        info = self._state_info()
        reward_dist = -self._w_dist * info["distance"]
        reward_collision = -self._w_collision if collided else 0.0
        reward_ctrl = -self._w_ctrl * float(np.sum((action - self._previous_action) ** 2))
        self._previous_action = action.copy()
        reward = reward_dist + reward_collision + reward_ctrl
        info.update(
            reward_dist=reward_dist,
            reward_collision=reward_collision,
            reward_ctrl=reward_ctrl,
            collided=collided,
            collision_kind=self._collision_kind,
            out_of_range=out_of_range,
            warnings=sum(int(w.number) for w in self.data.warning) - warnings_before,
        )
        terminated = (self._terminate_on_reach and info["settled"]) or (
            self._terminate_on_collision and collided
        )
        if self.render_mode == "human":
            self.render()
        # Truncation is left to the TimeLimit wrapper that gymnasium.make adds.
        return self._get_obs(), float(reward), bool(terminated), False, info

    # ---- observation and info ----------------------------------------------------------------

    def _chain(self) -> np.ndarray:
        return self._scene.chain(self.data)

    def _get_obs(self) -> np.ndarray:
        slots = np.zeros((self._slots, OBSTACLE_FEATURES))
        for k, obstacle in enumerate(self._obstacles):
            slots[k] = (*obstacle.a, *obstacle.b, obstacle.radius, 1.0)
        return np.concatenate(
            [
                self.data.qpos,
                self.data.qvel,
                self._scene.tip(self.data),
                self._target,
                slots.ravel(),
            ]
        )

    def _state_info(self) -> dict[str, Any]:
        chain = self._chain()
        distance = math.hypot(*(chain[-1] - self._target))
        speed = float(np.max(np.abs(self.data.qvel))) if self.model.nv else 0.0
        return {
            "chain": chain,
            "target": self._target.copy(),
            "obstacles": self._obstacles,
            "link_radius": self._link_radius,
            "floor_height": self._floor_height,
            "distance": distance,
            "settled": bool(distance <= self._reach_tolerance and speed <= self._settle_speed),
        }

    # ---- episode distribution ----------------------------------------------------------------

    @property
    def reach(self) -> float:
        """Length of the chain: the outer radius of its workspace [link units]."""
        return self._reach

    @property
    def obstacle_slots(self) -> int:
        """Number of obstacle slots K in the model and the observation."""
        return self._slots

    @property
    def reach_tolerance(self) -> float:
        """Tip error under which the arm counts as on the target [link units]."""
        return self._reach_tolerance


# ---- helpers ---------------------------------------------------------------------------------

# MujocoEnv only checks that this path exists; the model itself comes from build_scene.
_MODEL_PATH = str(ARM5_SCENE)


def _given_obstacles(value: Any, slots: int) -> tuple[Capsule, ...]:
    items = as_capsules(value, "options['obstacles']")
    if len(items) > slots:
        raise ValueError(
            f"options['obstacles']: expected at most obstacle_slots={slots} obstacles, "
            f"got {len(items)}"
        )
    return items


def _distribution(
    slots: int,
    obstacle_count: tuple[int, int] | None,
    obstacle_radius: tuple[float, float],
    capsule_probability: float,
    capsule_length: tuple[float, float],
    obstacle_margin: float,
    target_distance: tuple[float, float],
    target_clearance: float,
) -> dict[str, Any]:
    """The validated episode distribution: keyword arguments of ``EpisodeSampler``."""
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
