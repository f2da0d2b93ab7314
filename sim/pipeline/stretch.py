"""Stretches of control periods, simulated in one :func:`mujoco.rollout` call.

A trial's setpoints are known ahead for whole stretches of time (a planned ramp, a held pose),
so MuJoCo can step through them without Python between the steps. :class:`Roller` runs a
stretch from the arm's state with ``mujoco.rollout`` (bit-identical to stepping one
``MjData``) and returns a :class:`Stretch`: the state after every physics step and the trial
sensors of :mod:`sim.pipeline.sensors` at every step. The caller reads the stretch (where to
stop), then :meth:`Roller.absorb` logs its first periods into the contact log exactly as
stepping and sampling period by period would have:

- touching pairs: at the steps whose contact count is not zero, MuJoCo's collision is run
  again at the pose before the step (``mj_fwdPosition``: the same contact list) and classified
  by :meth:`sim.pipeline.contacts.ContactLog.touches`;
- near misses at the end of each period: a lower bound of every followed pair's distance in
  the arm's plane (numpy, all periods at once) says which pairs could be closer than the gap,
  and ``mj_geomDistance`` measures only those, at that period's pose.

The bound projects each link and obstacle onto the arm's plane (projection does not lengthen
distances) and bounds the projection by a circle; the floor's is the height of a link above
its top face. A pair whose bound exceeds the gap by more than :data:`BOUND_SLACK` cannot be
near.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from .contacts import ContactLog, near_pairs
from .index import FLOOR, LINK, OBSTACLE, SceneIndex
from .sensors import TrialSensors

__all__ = ["BOUND_SLACK", "FULL_STATE", "Roller", "Stretch"]

FULL_STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS
"""The state a stretch records after every step (time first, then qpos, qvel, ...)."""
BOUND_SLACK = 1e-9
"""Rounding allowance of the planar distance bound [link units]."""


@dataclass(frozen=True)
class Stretch:
    """Control periods simulated ahead from the arm's state, not yet taken by the arm.

    Attributes:
        setpoints: Setpoints held in each period (K, n) [rad].
        steps: Physics steps per period.
        initial: Full physics state before the first step (nstate,).
        states: Full physics state after every step (K * steps, nstate).
        sensors: Trial sensor data of every step, describing the state before it
            (K * steps, nsensordata).
        times: Simulated time at the end of each period (K,) [s].
        qpos: Joint angles at the end of each period (K, nq) [rad].
        qvel: Joint speeds at the end of each period (K, nv) [rad/s].
        chains: Joint positions at the end of each period (K, n+1, 2) [link units], tip last.
        warning: Index of the step at which MuJoCo warned (the rollout stops there), or -1.
        warnings: Names of the MuJoCo warnings raised during the stretch.
    """

    setpoints: np.ndarray
    steps: int
    initial: np.ndarray
    states: np.ndarray
    sensors: np.ndarray
    times: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    chains: np.ndarray
    warning: int
    warnings: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.setpoints)

    @property
    def tips(self) -> np.ndarray:
        """Tip positions at the end of each period (K, 2) [link units]."""
        return self.chains[:, -1]

    def before(self, step: int) -> np.ndarray:
        """The full physics state before step ``step`` (nstate,)."""
        return self.initial if step == 0 else self.states[step - 1]


class Roller:
    """Runs stretches for one model and logs them into its contact log.

    Args:
        model: A scene compiled with :func:`sim.pipeline.sensors.add_trial_sensors`.
        index: Its :class:`SceneIndex`.

    Raises:
        ValueError: The model lacks the trial sensors, or its link capsules do not span
            their joints (the planar bound assumes they do).
    """

    def __init__(self, model: mujoco.MjModel, index: SceneIndex) -> None:
        self.model = model
        self.index = index
        self.sensors = TrialSensors(model, index)
        self.nstate = mujoco.mj_stateSize(model, FULL_STATE)
        self._rollout = rollout.Rollout(nthread=0)
        self._scratch = mujoco.MjData(model)
        self._pairs = near_pairs(model, index)
        self._bounds = _PlanarBounds(model, index, self._pairs, self._scratch)

    def run(self, data: mujoco.MjData, setpoints: np.ndarray, steps: int) -> Stretch:
        """Simulate ``len(setpoints)`` periods of ``steps`` steps from ``data``'s state.

        ``data`` is left at the state after the last step (kinematics included).
        """
        model, nq, nv = self.model, self.model.nq, self.model.nv
        n = len(setpoints) * steps
        control = np.repeat(setpoints, steps, axis=0)[None]  # a new, C-contiguous array
        initial = np.empty((1, self.nstate))
        mujoco.mj_getState(model, data, initial[0], FULL_STATE)
        warmstart = data.qacc_warmstart.copy()[None]
        states = np.empty((1, n, self.nstate))
        sensors = np.empty((1, n, model.nsensordata))
        self._rollout.rollout(
            [model],
            [data],
            initial,
            control,
            skip_checks=True,
            nstep=n,
            initial_warmstart=warmstart,
            state=states,
            sensordata=sensors,
        )
        states, sensors = states[0], sensors[0]
        counts = data.warning.number
        warnings: tuple[str, ...] = ()
        warning = -1
        if counts.any():
            warnings = tuple(mujoco.mjtWarning(i).name for i in np.flatnonzero(counts))
            # A rollout stops at a warning and repeats its last record: time stops growing.
            flat = np.flatnonzero(np.diff(states[:, 0]) <= 0.0)
            warning = int(flat[0]) if len(flat) else n - 1
        mujoco.mj_setState(model, data, states[-1], FULL_STATE)
        mujoco.mj_kinematics(model, data)
        ends = states[steps - 1 :: steps]
        # The sensors of a period's next step describe the state at the period's end; the
        # last period's end is the final state.
        chains = np.empty((len(setpoints), self.index.n_links + 1, 2))
        chains[:-1] = sensors[steps::steps][:, self.sensors.chain_columns]
        chains[-1, :-1] = data.xpos[self.index.bodies][:, ::2]
        chains[-1, -1] = data.site_xpos[self.index.tip_site, ::2]
        return Stretch(
            setpoints=setpoints,
            steps=steps,
            initial=initial[0],
            states=states,
            sensors=sensors,
            times=ends[:, 0],
            qpos=ends[:, 1 : 1 + nq],
            qvel=ends[:, 1 + nq : 1 + nq + nv],
            chains=chains,
            warning=warning,
            warnings=warnings,
        )

    def absorb(self, log: ContactLog, stretch: Stretch, periods: int) -> None:
        """Log the contacts and near misses of the first ``periods`` periods of ``stretch``."""
        steps = stretch.steps
        # Steps whose contact count is not zero (a count is never negative).
        touched = np.flatnonzero(stretch.sensors[: periods * steps, self.sensors.contacts_column])
        near = self._bounds.candidates(stretch.chains[:periods], log.near_gap)
        if not len(touched) and not log.active and not near.any():
            return  # nothing touched or came near: no period to log
        busy = near.any(axis=1)
        busy[touched // steps] = True
        pairs = [tuple(p) for p in self._pairs.tolist()]
        dt = self.model.opt.timestep
        for p in range(periods):
            if not busy[p] and not log.active:
                continue
            touches = []
            for j in touched[(touched >= p * steps) & (touched < (p + 1) * steps)].tolist():
                # The step's contacts were found at the pose before it, and belong to t - dt.
                self._pose(stretch.before(j), collide=True)
                touches += log.touches(self._scratch, float(stretch.states[j, 0]) - dt)
            close = []
            if near[p].any():
                self._pose(stretch.states[(p + 1) * steps - 1], collide=False)
                close = self._measure([pairs[k] for k in np.flatnonzero(near[p])])
            log.period(touches, float(stretch.times[p]), close)

    def _pose(self, state: np.ndarray, *, collide: bool) -> None:
        """Put the scratch data at ``state``: its kinematics, and MuJoCo's contacts there."""
        mujoco.mj_setState(self.model, self._scratch, state, FULL_STATE)
        if collide:
            mujoco.mj_fwdPosition(self.model, self._scratch)
        else:
            mujoco.mj_kinematics(self.model, self._scratch)

    def _measure(self, pairs: list[tuple[int, int]]) -> list[tuple[tuple[int, int], float]]:
        """``mj_geomDistance`` of each pair at the scratch pose, for those closer than the gap."""
        model, data, gap = self.model, self._scratch, self._bounds.gap
        out = []
        for a, b in pairs:
            dist = mujoco.mj_geomDistance(model, data, a, b, gap, None)
            if dist < gap:
                out.append(((a, b), float(dist)))
        return out


class _PlanarBounds:
    """Lower bounds of the distance of every followed pair at many poses at once (numpy).

    Each link and obstacle is bounded by a circle in the arm's plane (its projection's centre,
    half length plus radius); the floor by the height of a link's lower end above its top.
    What the bounds read of a pose is linear in its joint positions (the offset between two
    circles' centres, the heights of a link's ends): one matrix product gives it for every
    pose and pair, and the obstacles' centres, which move between trials, are subtracted after.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        index: SceneIndex,
        pairs: np.ndarray,
        scratch: mujoco.MjData,
    ) -> None:
        self.model, self.index, self.pairs, self.scratch = model, index, pairs, scratch
        self.gap = 0.0
        self._check_links()
        self.g1, self.g2 = pairs[:, 0].copy(), pairs[:, 1].copy()
        role = index.role[self.g2]
        link = index.link_of[self.g1]
        other = index.link_of[self.g2]  # -1 unless a self pair
        size = model.geom_size
        # A link capsule spans its joints (checked): a circle about its middle.
        link_reach = size[self.g1, 1] + size[self.g1, 0]
        other_reach = size[self.g2, 1] + size[self.g2, 0]  # of the second link of a pair
        floor_top = np.array([self._floor_top(int(g)) for g in self.g2])
        # Links and the floor stay where the model put them (checked above): the bounds'
        # coefficients and offsets are made once; obstacles move, and are read at every call.
        self.floor = np.flatnonzero(role == FLOOR)
        # A floor that is not level has no bound: its pairs are candidates everywhere.
        top = np.where(np.isfinite(floor_top), floor_top, np.inf)[self.floor]
        self.floor_offset = size[self.g1[self.floor], 0] + top
        self_ = np.flatnonzero(role == LINK)
        self.obstacle = np.flatnonzero(role == OBSTACLE)
        self.circle = np.concatenate([self_, self.obstacle])
        self.circle_reach = np.concatenate(
            [link_reach[self_] + other_reach[self_], link_reach[self.obstacle]]
        )
        self.obstacle_columns = np.arange(len(self_), len(self.circle))
        self.coefficients = self._coefficients(link, other, role)

    def _coefficients(self, link: np.ndarray, other: np.ndarray, role: np.ndarray) -> np.ndarray:
        """Coefficients (2 (n+1), 2 C + 2 F) of what the bounds read of a pose.

        A pose's joint positions, flattened (x, y per joint), times this matrix give the x,
        then the y offsets between the centres of each of the C circle pairs (an obstacle's
        own centre subtracted later), then the heights of each of the F floor pairs' link at
        its first, then at its second joint.
        """
        c, f = len(self.circle), len(self.floor)
        out = np.zeros((self.index.n_links + 1, 2, 2 * c + 2 * f))
        for column, pair in enumerate(self.circle.tolist()):
            for axis in (0, 1):
                out[[link[pair], link[pair] + 1], axis, axis * c + column] += 0.5
                if role[pair] == LINK:
                    out[[other[pair], other[pair] + 1], axis, axis * c + column] -= 0.5
        for column, k in enumerate(link[self.floor].tolist()):
            out[k, 1, 2 * c + column] = 1.0
            out[k + 1, 1, 2 * c + f + column] = 1.0
        return out.reshape(-1, 2 * c + 2 * f)

    def _check_links(self) -> None:
        model, data, index = self.model, self.scratch, self.index
        mujoco.mj_resetData(model, data)
        mujoco.mj_kinematics(model, data)
        chain = index.chain(data)
        for g in index.link_geoms:
            k = index.link_of[g]
            half = model.geom_size[g, 1] * data.geom_xmat[g].reshape(3, 3)[:, 2]
            ends = np.array([data.geom_xpos[g] - half, data.geom_xpos[g] + half])[:, [0, 2]]
            if model.geom_type[g] != mujoco.mjtGeom.mjGEOM_CAPSULE or not (
                np.allclose(ends, chain[k : k + 2], atol=1e-9)
                or np.allclose(ends[::-1], chain[k : k + 2], atol=1e-9)
            ):
                raise ValueError(
                    f"scene model: link geom {index.names[g]!r} is not a capsule from its "
                    "joint to the next one"
                )

    def _floor_top(self, geom: int) -> float:
        """Top of a floor (box or plane) for the bound; ``-inf`` (no bound) for other roles."""
        model = self.model
        level = np.array_equal(model.geom_quat[geom], [1.0, 0.0, 0.0, 0.0])
        if self.index.role[geom] != FLOOR or not level:
            return -np.inf
        top = float(model.geom_pos[geom, 2])  # the floor is a world geom
        if model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_BOX:
            return top + float(model.geom_size[geom, 2])
        if model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_PLANE:
            return top
        return -np.inf

    def _obstacle_circles(self, pairs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centres (P, 2) and reaches (P,) of the obstacle geoms of ``pairs``, at their poses now.

        Obstacles move between trials (:func:`sim.pipeline.index.set_obstacles`), so they are
        read from the model each time.
        """
        model, data = self.model, self.scratch
        mujoco.mj_kinematics(model, data)
        geoms = self.g2[pairs]
        centre = data.geom_xpos[geoms][:, [0, 2]]
        axis = data.geom_xmat[geoms][:, [2, 8]]  # the capsule axis's x and z: in the plane
        capsule = model.geom_type[geoms] == mujoco.mjtGeom.mjGEOM_CAPSULE
        half = np.where(capsule, model.geom_size[geoms, 1] * np.hypot(*axis.T), 0.0)
        reach = np.where(capsule, model.geom_size[geoms, 0] + half, model.geom_rbound[geoms])
        return centre, reach

    def candidates(self, chains: np.ndarray, gap: float) -> np.ndarray:
        """Pairs (K, P) that may be closer than ``gap`` at each of the poses ``chains``."""
        model, g1, g2 = self.model, self.g1, self.g2
        self.gap = gap
        ct, ca = model.geom_contype, model.geom_conaffinity
        enabled = ((ct[g1] & ca[g2]) | (ct[g2] & ca[g1])) != 0
        out = np.zeros((len(chains), len(g1)), dtype=bool)
        if not enabled.any():
            return out
        limit = gap + BOUND_SLACK
        # A pair is a candidate where its bound is under the limit; a disabled one nowhere.
        beyond = np.where(enabled, limit, -np.inf)
        c = len(self.circle)
        linear = chains.reshape(len(chains), -1) @ self.coefficients
        reach = self.circle_reach
        live = self.obstacle[enabled[self.obstacle]]
        if len(live):  # offsets from the enabled obstacles' centres; their reaches
            centre, extra = self._obstacle_circles(live)
            columns = self.obstacle_columns[enabled[self.obstacle]]
            linear[:, columns] -= centre[:, 0]
            linear[:, c + columns] -= centre[:, 1]
            reach = reach.copy()
            reach[columns] += extra
        if c:
            distance = np.hypot(linear[:, :c], linear[:, c : 2 * c])
            out[:, self.circle] = distance < reach + beyond[self.circle]
        if len(self.floor):
            f = len(self.floor)
            low = np.minimum(linear[:, 2 * c : 2 * c + f], linear[:, 2 * c + f :])
            out[:, self.floor] = low < self.floor_offset + beyond[self.floor]
        return out
