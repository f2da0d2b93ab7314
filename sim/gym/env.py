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

from bezier_ik.chain import as_point
from bezier_ik.obstacles import Capsule

from .. import _checks
from .._gl import close_at_exit
from ..pipeline.arm import COLLISION_DEPTH
from ..pipeline.index import set_obstacles, set_target
from ..problems import EpisodeSampler
from . import MAX_EPISODE_STEPS, arguments
from .arguments import OFFSCREEN_MODES, EpisodeEnd, human_render_available
from .base import PlanarArmBase
from .observation import OBSTACLE_FEATURES, observation_slices, obstacle_block
from .reward import Reward

__all__ = [
    "OBSTACLE_FEATURES",
    "PlanarArmReachEnv",
    "human_render_available",
    "observation_slices",
]


class PlanarArmReachEnv(PlanarArmBase, utils.EzPickle):
    r"""A planar serial arm in a vertical plane reaches a target among capsule obstacles.

    ## Description
    The arm of ``sim.pipeline.scene.build_scene`` (by default the paper's: five unit links standing
    straight up from the origin on a floor), or of an MJCF file (``xml_file``), moves in the world
    x-z plane; the solver's plane is (x, y) = world (x, z). Each hinge is driven by a position
    actuator, so an action is the set of joint-angle *setpoints* an IK solver produces
    (``sim.joint_angles(joints)``), not torques. A target and up to ``obstacle_slots`` obstacles
    (discs or capsules in the plane) are drawn at each reset. Lengths are in link units (the
    paper's links are 1 long) and MuJoCo metres.

    ## Action Space
    ``Box(low, high, (n,), float32)`` with ``n`` joints and bounds from the actuators'
    ``ctrlrange``. Action ``i`` is the absolute angle setpoint of ``joint{i+1}``, relative to the
    previous link (joint 1: from straight up), counter-clockwise positive in the solver's plane.

    | Num | Action                          | Min             | Max             | Name      | Unit |
    |-----|---------------------------------|-----------------|-----------------|-----------|------|
    | i   | angle setpoint of joint ``i+1`` | ctrlrange[i, 0] | ctrlrange[i, 1] | joint{i+1}| rad  |

    A setpoint outside the box is clamped to it, as MuJoCo's ``ctrlrange`` does;
    ``info["out_of_range"]`` counts them. The box is in radians on purpose, not normalised to
    [-1, 1]: an IK solver's angles go straight in (wrap it in
    ``gymnasium.wrappers.RescaleAction`` for a learner that wants [-1, 1]).

    ## Observation Space
    ``Box(-inf, inf, (2n + 6 + 6K,), float64)`` with ``K = obstacle_slots``
    (:func:`observation_slices` gives the same blocks by name):

    | Num             | Observation                                   | Unit              |
    |-----------------|-----------------------------------------------|-------------------|
    | 0 .. n-1        | joint angles ``qpos`` (as the actions)        | rad               |
    | n .. 2n-1       | joint angular velocities ``qvel``             | rad/s             |
    | 2n, 2n+1        | tip position x, y (site ``tip``)              | link units        |
    | 2n+2, 2n+3      | target position x, y                          | link units        |
    | 2n+4, 2n+5      | tip - target, x and y                         | link units        |
    | 2n+6+6k + 0, 1  | obstacle slot k: first end ``a`` (disc centre)| link units        |
    | 2n+6+6k + 2, 3  | obstacle slot k: second end ``b`` (= a: disc) | link units        |
    | 2n+6+6k + 4     | obstacle slot k: radius                       | link units        |
    | 2n+6+6k + 5     | obstacle slot k: present (1) or empty (0)     | flag              |

    Empty slots are all zeros. Obstacles fill slots in the order they were given or drawn.

    ## Rewards
    ``reward = reward_dist + reward_ctrl + reward_collision`` (each term is in ``info``), all <= 0:

    - ``reward_dist = -w_dist * |tip - target|`` after the step.
    - ``reward_ctrl = -w_ctrl * |u - u_prev|^2`` on the *applied* setpoints ``u`` (the action
      clamped to the box) and the previous step's applied setpoints (at the first step: the
      reset pose, clamped): setpoints are absolute, so the cost is on how much they jump.
    - ``reward_collision = -P`` if the arm collided during the step (a contact between a link
      and an obstacle, the floor, or a non-adjacent link, deeper than ``collision_depth``, at
      any of the ``frame_skip`` physics steps), else 0, with the episode's penalty
      ``P = w_collision + horizon * c_max`` (``info["collision_penalty"]``) and
      ``c_max = w_dist * (reach + |target - base|) + w_ctrl * sum((high - low)^2)``.

    Why: ``c_max`` bounds the cost of any collision-free step (the tip stays within ``reach``
    of the base; clamped setpoints move at most across the box), so every collision-free
    episode of at most ``horizon`` steps returns at least ``-horizon * c_max``, and every
    episode with a collision at most ``-P < -horizon * c_max`` (``w_collision > 0``). Crashing
    therefore scores below *every* collision-free behaviour in the same episode, holding still
    included, however early the crash ends the episode; a fixed penalty does not (ending an
    episode early stops the distance cost, so a fixed penalty pays for crashing early). As
    every term is <= 0, the best an episode can do is reach the target soon, without jumping
    the setpoints, and settle there: the episode then ends (``terminate_on_reach``) and costs
    nothing more. ``horizon`` must be at least the episode length (the ``TimeLimit``'s
    ``max_episode_steps``, 200 by default): a longer episode logs one warning.
    ``reward_threshold`` (registered, ``sim.gym.REWARD_THRESHOLD``) is a mean return that the
    project's planner (``SolverPolicy("bezier", "plan", env=env)``, which collides in 2 of 100
    default episodes) beats and holding still does not (README, "The environment").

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
      With False, every step in collision costs ``P``.

    ### Truncation
    Left to ``TimeLimit``: ``gymnasium.make`` applies ``max_episode_steps=200`` (4 s at the
    default 50 Hz control rate).

    ## Simulation
    By default the scene is compiled in memory by ``build_scene(joints, obstacle_slots=K)``
    (``_initialize_simulation``, MujocoEnv's hook for creating ``MjModel``/``MjData``, is
    overridden; no file is written). ``xml_file`` loads an MJCF file instead: any planar chain in
    this project's form (``sim.gym.model``: names of ``sim.pipeline.index``, hinges about world
    ``(0, -1, 0)``, links straight up at ``qpos = 0``, a mocap ``target``), e.g. the shipped
    ``sim/models/arm5/scene.xml``; its obstacle slots, floor and link radius are read from it.
    Obstacles and target are moved in place at reset, so one model serves every episode. One
    ``step`` is ``frame_skip`` (default 10) physics steps of the model's timestep (2 ms), so
    ``dt = 0.02 s`` and ``metadata["render_fps"] = 50``; a collision is looked for after every
    physics step. MuJoCo warnings (``info["warnings"]``) are read from ``data.warning.number``.

    ## Rendering
    ``rgb_array`` ((height, width, 3) uint8), ``depth_array`` ((height, width) float32,
    OpenGL depth-buffer values in [0, 1]) and ``rgbd_tuple`` (both) render off-screen with no
    display (``MUJOCO_GL=egl`` by default, see ``sim._gl``). With ``fast_render`` (default)
    shadows, multisampling, the skybox and reflections are off: in software GL they cost most of
    a frame (``scripts/bench_env.py``). The default camera is a free camera framing what the
    scene's ``side`` camera frames; ``default_camera_config`` (``lookat``, ``distance``,
    ``azimuth``, ``elevation``, ...) overrides its entries; ``camera_name="side"`` (or
    ``"overview"``) picks a fixed camera. ``human`` needs a display and ``MUJOCO_GL=glfw``; where
    those are missing, ``render_mode="human"`` raises a ValueError saying so, whether the env is
    constructed or made by ``gymnasium.make`` (the class lists "human", so ``make`` does not
    swap in its pygame wrapper; an instance lists only the modes that work here, so
    ``check_env`` does not try to open a window).

    ## Info
    Reset and step: ``chain`` (joint positions (n+1, 2), from MuJoCo, base first, tip last),
    ``target`` (2,), ``obstacles`` (tuple of ``bezier_ik.Capsule``), ``link_radius``,
    ``floor_height`` (paper y of the floor surface; ``-inf`` without a floor),
    ``distance`` (|tip - target|), ``settled``, ``collision_penalty`` (``P``). Step also: the
    reward terms, ``collided``, ``collision_kind`` ("obstacle", "floor", "self" or ""),
    ``out_of_range`` and ``warnings`` (MuJoCo warnings raised during the step).
    ``chain``, ``target``, ``obstacles`` and ``link_radius`` are what a solver needs::

        result = bezier_ik.SOLVERS["fabrik"](info["chain"], info["target"],
                                             obstacles=info["obstacles"],
                                             link_radius=info["link_radius"])

    ## Arguments
    | Parameter                 | Type           | Default     | Description                  |
    |---------------------------|----------------|-------------|------------------------------|
    | ``joints``                | (m, 2) array   | paper's arm | home chain [link units]      |
    | ``xml_file``              | path or None   | None        | MJCF file instead of joints  |
    | ``frame_skip``            | int            | 10          | physics steps per ``step``   |
    | ``default_camera_config`` | dict           | side view   | free camera's settings       |
    | ``obstacle_slots``        | int            | 3 (file: its)| K: slots in obs and model   |
    | ``obstacle_count``        | (int, int)     | (0, K)      | drawn count, inclusive       |
    | ``link_radius``           | float          | 0.05 (file: its)| link capsules [units]    |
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
    | ``reward_dist_weight``    | float >= 0     | 1.0         | ``w_dist``                   |
    | ``reward_collision_weight``| float >= 0    | 10.0        | ``w_collision``              |
    | ``reward_control_weight`` | float >= 0     | 0.01        | ``w_ctrl``                   |
    | ``horizon``               | int            | 200         | steps ``P`` covers           |
    | ``reset_noise_scale``     | float          | 0.0         | start pose noise [rad]       |
    | ``fast_render``           | bool           | True        | see Rendering                |
    | ``render_mode``           | str or None    | None        | see Rendering                |

    ``**kwargs`` go to ``MujocoEnv``: ``width``, ``height`` (480), ``camera_name``,
    ``camera_id``, ``max_geom`` (1000) and ``visual_options``.

    ## Version History
    * v0: initial version; collision penalty that covers the horizon, control cost on the
      applied setpoints, tip - target in the observation, ``xml_file``, ``max_geom``,
      ``rgbd_tuple``, a free default camera, fast off-screen rendering.
    """

    # The class lists every mode it implements, so that gymnasium.make passes "human" to the
    # constructor (which explains what is missing) instead of wrapping it in pygame; each
    # instance lists only the modes that work here (check_env renders every listed mode).
    metadata: dict[str, Any] = {"render_modes": [*OFFSCREEN_MODES, "human"]}  # noqa: RUF012

    def __init__(
        self,
        joints: npt.ArrayLike | None = None,
        *,
        xml_file: str | os.PathLike[str] | None = None,
        frame_skip: int = 10,
        default_camera_config: dict[str, Any] | None = None,
        obstacle_slots: int | None = None,
        obstacle_count: tuple[int, int] | None = None,
        link_radius: float | None = None,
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
        horizon: int = MAX_EPISODE_STEPS,
        reset_noise_scale: float = 0.0,
        fast_render: bool = True,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        given = {k: v for k, v in locals().items() if k not in ("self", "kwargs", "__class__")}
        utils.EzPickle.__init__(self, **given, **kwargs)
        self._end = EpisodeEnd.checked(
            reach_tolerance, settle_speed, terminate_on_reach, terminate_on_collision
        )
        self._reset_noise_scale = _checks.number("reset_noise_scale", reset_noise_scale, low=0.0)
        PlanarArmBase.__init__(
            self,
            joints=joints,
            xml_file=xml_file,
            obstacle_slots=obstacle_slots,
            link_radius=link_radius,
            frame_skip=frame_skip,
            default_camera_config=default_camera_config,
            fast_render=fast_render,
            render_mode=render_mode,
            collision_depth=collision_depth,
            mujoco_kwargs=kwargs,
        )
        # Its GL context (made on the first render) is freed before interpreter teardown.
        close_at_exit(self.mujoco_renderer)
        self._sampler = EpisodeSampler(
            base=self._home[0].copy(),
            reach=self._reach,
            r_min=self._r_min,
            link_radius=self._link_radius,
            floor=self._floor_height,
            **arguments.distribution(
                self._slots,
                obstacle_count,
                obstacle_radius,
                capsule_probability,
                capsule_length,
                obstacle_margin,
                target_distance,
                target_clearance,
            ),
        )
        self._reward = Reward(
            weights=(reward_dist_weight, reward_control_weight, reward_collision_weight),
            horizon=horizon,
            reach=self._reach,
            base=self._home[0],
            box=self.model.actuator_ctrlrange,
        )
        self._options: dict[str, Any] = {}
        self._target = np.zeros(2)
        self._obstacles: tuple[Capsule, ...] = ()
        self._obstacle_obs = obstacle_block((), self._slots)

    def reset_model(self) -> np.ndarray:
        """Start pose, then the episode's target and obstacles (drawn or from ``options``)."""
        noise = self._reset_noise_scale
        qpos = self.init_qpos + self.np_random.uniform(-noise, noise, size=self.model.nq)
        self.set_state(qpos, np.zeros(self.model.nv))
        options = self._options
        if "target" in options:
            target = as_point(options["target"], name="options['target']")
        else:
            target = self._sampler.target(self.np_random)
        if "obstacles" in options:
            obstacles = arguments.given_obstacles(options["obstacles"], self._slots)
        else:
            obstacles = self._sampler.obstacles(self.np_random, self.chain(), target)
        self._target, self._obstacles = target, obstacles
        set_obstacles(self.model, obstacles, self._scene)
        set_target(self.model, self.data, target, self._scene)
        mujoco.mj_forward(self.model, self.data)
        self._obstacle_obs = obstacle_block(obstacles, self._slots)
        self._reward.start(target, self.data.qpos)
        return self._get_obs()

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset to a new episode; ``options`` may set ``"target"`` and ``"obstacles"``.

        Raises:
            ValueError: Unknown option keys, a bad target, or more obstacles than slots.
        """
        self._options = arguments.reset_options(options)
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
        if not np.isfinite(action).all():
            raise ValueError(f"action: expected finite setpoints [rad], got {action}")
        applied = self._reward.clamp(action)
        warnings_before = self.warning_count()
        self._step_mujoco_simulation(applied, self.frame_skip)
        collided = bool(self.collision_kind)
        info = self._state_info()
        terms = self._reward.step(info["distance"], collided, applied)
        info.update(terms)
        info.update(
            collided=collided,
            collision_kind=self.collision_kind,
            out_of_range=int(np.count_nonzero(applied != action)),
            warnings=self.warning_count() - warnings_before,
        )
        terminated = (self._end.on_reach and info["settled"]) or (
            self._end.on_collision and collided
        )
        if self.render_mode == "human":
            self.render()
        # Truncation is left to the TimeLimit wrapper that gymnasium.make adds.
        reward = terms["reward_dist"] + terms["reward_ctrl"] + terms["reward_collision"]
        return self._get_obs(info["chain"][-1]), reward, bool(terminated), False, info

    def _get_obs(self, tip: np.ndarray | None = None) -> np.ndarray:
        tip, target = self.chain()[-1] if tip is None else tip, self._target
        data = self.data
        return np.concatenate([data.qpos, data.qvel, tip, target, tip - target, self._obstacle_obs])

    def _state_info(self) -> dict[str, Any]:
        chain = self.chain()
        distance = math.hypot(*(chain[-1] - self._target))
        return {
            "chain": chain,
            "target": self._target.copy(),
            "obstacles": self._obstacles,
            "link_radius": self._link_radius,
            "floor_height": self._floor_height,
            "distance": distance,
            "settled": self._end.settled(distance, self.data.qvel),
            "collision_penalty": self._reward.penalty,
        }

    @property
    def reach_tolerance(self) -> float:
        """Tip error under which the arm counts as on the target [link units]."""
        return self._end.reach_tolerance

    @property
    def horizon(self) -> int:
        """Longest episode the collision penalty covers [steps]."""
        return self._reward.horizon
