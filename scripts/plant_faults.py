#!/usr/bin/env python
"""Plant faults in the harness, one at a time, and see whether the test suite catches each.

Each fault is ``(file, original snippet, planted snippet, description)``. The tree (the files
git tracks or would track, as they are now in the working tree) is copied once to a temporary
folder; there every fault is applied alone, ``pytest -x -q`` runs with that copy first on the
import path, and the file is restored. Nothing in the checkout is touched. A fault whose
original snippet is no longer found exactly once is reported as ``stale`` (the code moved on:
update the snippet) and not counted.

Run: .venv/bin/python scripts/plant_faults.py [--only N,M|TEXT] [--jobs J] [--timeout S]
                                             [--list] [--natural-order] [-- PYTEST ARGS]

By default every test file runs, those that import ``sim`` first (the whole suite either way;
a fault is caught sooner); ``-- tests/test_env.py`` runs only that file.

Prints one markdown row per fault (caught / survived / timeout, and the first failing test),
then the catch rate over the faults that applied. Exit status 0, or 2 when the unmodified copy
does not pass (then no fault result would mean anything).
"""

from __future__ import annotations

import argparse
import os
import queue
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Fault:
    """One planted fault: ``original`` (found exactly once in ``file``) becomes ``planted``."""

    file: str
    original: str
    planted: str
    description: str


F = Fault
FAULTS: tuple[Fault, ...] = (
    # ---- sim/pipeline/motion.py
    F(
        "sim/pipeline/motion.py",
        "return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)",
        "return s * s * (10.0 - 15.0 * s + 6.0 * s * s)",
        "quintic: s^2 instead of s^3 (ends at 1, but not at rest)",
    ),
    F(
        "sim/pipeline/motion.py",
        "QUINTIC_PEAK = 1.875",
        "QUINTIC_PEAK = 1.5",
        "wrong peak-slope constant of the quintic (ramps exceed their peak speed)",
    ),
    F(
        "sim/pipeline/motion.py",
        "steps = [max(1, math.ceil(ramp_time(d, max_speed * quantum))) for d in lengths]",
        "steps = [max(1, round(ramp_time(d, max_speed * quantum))) for d in lengths]",
        "RestToRest.along(quantum=): quanta rounded to nearest instead of up",
    ),
    F(
        "sim/pipeline/motion.py",
        "np.maximum(ramp_time(lengths, max_speed), min_time / len(lengths))",
        "np.maximum(ramp_time(lengths, max_speed), min_time)",
        "RestToRest.along: min_time given to every segment instead of shared",
    ),
    F(
        "sim/pipeline/motion.py",
        'k = min(int(np.searchsorted(starts, t, side="right")) - 1, len(self.durations) - 1)',
        'k = min(int(np.searchsorted(starts, t, side="right")) - 1, len(self.durations) - 2)',
        "RestToRest.at: off by one, never enters the last segment",
    ),
    F(
        "sim/pipeline/motion.py",
        "return self.start + quintic(t / self.duration) * (self.goal - self.start)",
        "return self.start + (t / self.duration) * (self.goal - self.start)",
        "TipLine.at: linear instead of quintic timing",
    ),
    F(
        "sim/pipeline/motion.py",
        "return cls(a, b, max(min_time, ramp_time(distance, peak_speed)))",
        "return cls(a, b, min(min_time, ramp_time(distance, peak_speed)))",
        "TipLine.at_speed: min instead of max with min_time",
    ),
    # ---- sim/pipeline/plan.py
    F(
        "sim/pipeline/plan.py",
        "reach = 2.0 * self.link_radius",
        "reach = self.link_radius",
        "PathChecker: self gap subtracts one link radius instead of two",
    ),
    F(
        "sim/pipeline/plan.py",
        "self._pairs = [(i, j) for i in range(n) for j in range(i + 2, n)]",
        "self._pairs = [(i, j) for i in range(n) for j in range(i + 3, n)]",
        "PathChecker: self pairs skip links two apart (off by one)",
    ),
    F(
        "sim/pipeline/plan.py",
        "        heading = math.pi / 2\n        out = [(x, y)]",
        "        heading = 0.0\n        out = [(x, y)]",
        "PathChecker.positions: zero angle along x instead of straight up",
    ),
    F(
        "sim/pipeline/plan.py",
        "(np.any(angles < self._low) or np.any(angles > self._high))",
        "np.any(angles < self._low)",
        "PathChecker.clearance: upper joint limits not checked",
    ),
    F(
        "sim/pipeline/plan.py",
        "self.lipschitz = float(np.cumsum(self.lengths[::-1]).sum())",
        "self.lipschitz = float(self.lengths.sum())",
        "PathChecker: Lipschitz bound too small (segment certificate undersamples)",
    ),
    F(
        "sim/pipeline/plan.py",
        "delta = max(room, 0.0) / (2.0 * self.lipschitz)",
        "delta = max(room, 0.0) / (0.1 * self.lipschitz)",
        "PathChecker.segment: samples 20x farther apart than the certificate allows",
    ),
    F(
        "sim/pipeline/plan.py",
        "            path = path[: i + 1] + path[j:]",
        "            path = path[:i] + path[j:]",
        "shortcut drops waypoint i (an unchecked segment)",
    ),
    F(
        "sim/pipeline/plan.py",
        "return JointPath(np.array(path), worst, True, direct, nodes)",
        "return JointPath(np.array(path), direct, True, direct, nodes)",
        "plan_path reports the straight ramp's clearance for the planned path",
    ),
    F(
        "sim/pipeline/plan.py",
        "rng = np.random.default_rng(seed)",
        "rng = np.random.default_rng()",
        "plan_path ignores its seed (not deterministic)",
    ),
    F(
        "sim/pipeline/plan.py",
        "return min(margin, 0.5 * ends) if ends > 0 else margin",
        "return min(margin, ends) if ends > 0 else margin",
        "end_margin: the whole end clearance instead of half",
    ),
    # ---- sim/pipeline/index.py
    F(
        "sim/pipeline/index.py",
        '_KIND_OF_ROLE = {LINK: "self", OBSTACLE: "obstacle", FLOOR: "floor"}',
        '_KIND_OF_ROLE = {LINK: "self", OBSTACLE: "floor", FLOOR: "obstacle"}',
        "contact kinds obstacle and floor swapped",
    ),
    F(
        "sim/pipeline/index.py",
        "            top += float(model.geom_size[self.floor, 2])",
        "            pass",
        "floor_height of a box floor: its centre, not its top face",
    ),
    F(
        "sim/pipeline/index.py",
        "        if r2 == LINK:\n            g1, g2 = min(g1, g2), max(g1, g2)\n",
        "",
        "SceneIndex.kind: self pairs not put in a canonical order",
    ),
    F(
        "sim/pipeline/index.py",
        "np.flatnonzero(data.contact.dist[:n] < -depth)",
        "np.flatnonzero(data.contact.dist[:n] < depth)",
        "collision_kind: contacts shallower than the depth count",
    ),
    F(
        "sim/pipeline/index.py",
        "        model.geom_rbound[gid] = radius + half\n",
        "",
        "set_obstacles: bounding radius not refreshed",
    ),
    F(
        "sim/pipeline/index.py",
        "model.geom_conaffinity[gid] = 1 if enabled else 0",
        "model.geom_conaffinity[gid] = 1",
        "set_obstacles: a disabled slot keeps its conaffinity",
    ),
    F(
        "sim/pipeline/index.py",
        "    data.mocap_pos[model.body_mocapid[bid]] = world\n",
        "",
        "set_target: the mocap position not set",
    ),
    F(
        "sim/pipeline/index.py",
        "wrong = [item for item in items if not isinstance(item, Capsule)]",
        "wrong = []",
        "as_capsules: a Floor among the scene obstacles not refused",
    ),
    # ---- sim/pipeline/contacts.py
    F(
        "sim/pipeline/contacts.py",
        "if ba != bb and parent[ba] != bb and parent[bb] != ba:",
        "if ba != bb and parent[ba] != bb:",
        "near pairs include adjacent links",
    ),
    F(
        "sim/pipeline/contacts.py",
        "            event.depth = max(event.depth, depth)",
        "            event.depth = depth",
        "contact event keeps the last depth, not the deepest",
    ),
    F(
        "sim/pipeline/contacts.py",
        "            self._closed.append(self._active.pop(pair).close())\n"
        "        self._seen = set()",
        "            self._closed.append(self._active.pop(pair).close())",
        "contact events never close (seen pairs never forgotten)",
    ),
    F(
        "sim/pipeline/contacts.py",
        "self.last - self.first)",
        "self.last)",
        "contact duration is the end time, not end minus start",
    ),
    F(
        "sim/pipeline/contacts.py",
        "reach = model.geom_rbound[g1] + model.geom_rbound[g2] + self.near_gap",
        "reach = model.geom_rbound[g1] + model.geom_rbound[g2]",
        "near-miss broad phase forgets the gap (end-on near misses unseen)",
    ),
    # ---- sim/pipeline/arm.py
    F(
        "sim/pipeline/arm.py",
        "log.touching(data, float(data.time) - dt)",
        "log.touching(data, float(data.time))",
        "contacts stamped one physics step late",
    ),
    F(
        "sim/pipeline/arm.py",
        "bad = self._limited & ((q < low) | (q > high))",
        "bad = self._limited & (q > high)",
        "out_of_range ignores setpoints below the range",
    ),
    F(
        "sim/pipeline/arm.py",
        "return tuple(c for c in self.events() if c.depth > self.collision_depth)",
        "return tuple(c for c in self.events() if c.depth > 0.0)",
        "Arm.contacts ignores collision_depth",
    ),
    F(
        "sim/pipeline/arm.py",
        "            self.data.ctrl[:] = q\n",
        "",
        "Arm.reset(angles) leaves the servos at home",
    ),
    # ---- sim/pipeline/trial.py
    F(
        "sim/pipeline/trial.py",
        "elif t - hold_start >= SETTLE_HOLD - 1e-9:",
        "elif t - hold_start >= 0.0:",
        "settle hold shortened to one control step",
    ),
    F(
        "sim/pipeline/trial.py",
        "        self.out_of_range.update(arm.out_of_range(self.goal))\n",
        "",
        "track motion no longer records out-of-range setpoints",
    ),
    F(
        "sim/pipeline/trial.py",
        "reach_error=float(np.hypot(*(arm.tip() - goal_point))),",
        "reach_error=float(moving.ik.error),",
        "trial reach error is the IK error, not MuJoCo's",
    ),
    F(
        "sim/pipeline/trial.py",
        "            next_record += record_dt",
        "            next_record = t + record_dt",
        "recording drifts off the record rate",
    ),
    F(
        "sim/pipeline/trial.py",
        "self.ik = self.solver(arm.joint_positions(), self.line.at(t))",
        "self.ik = self.solver(self.ik.joints, self.line.at(t))",
        "track warm-starts from the last IK pose, not the measured one",
    ),
    F(
        "sim/pipeline/trial.py",
        "RestToRest.along(path.waypoints, MAX_JOINT_SPEED, min_time=MIN_MOVE_TIME)",
        "RestToRest.along(path.waypoints, MAX_JOINT_SPEED)",
        "interpolate motion ignores MIN_MOVE_TIME",
    ),
    F(
        "sim/pipeline/trial.py",
        "        float(link_radius),\n        slots,",
        "        slots,",
        "scene cache ignores the link radius",
    ),
    F(
        "sim/pipeline/trial.py",
        "scene if avoid_floor else items, radius, options)",
        "items, radius, options)",
        "the solver never sees the floor",
    ),
    F(
        "sim/pipeline/trial.py",
        "setpoints=joint_angles(moving.ik.joints),",
        "setpoints=joint_angles(chain),",
        "reported setpoints are the start pose's",
    ),
    # ---- sim/pipeline/result.py
    F(
        "sim/pipeline/result.py",
        "        if self.out_of_range:\n",
        "        if len(self.out_of_range) > 1:\n",
        "outcome: one out-of-range setpoint is not a failure",
    ),
    F(
        "sim/pipeline/result.py",
        '        if not self.settled:\n            return "not_settled"\n',
        "",
        "outcome: not settling is not a failure",
    ),
    # ---- sim/pipeline/scene.py and params.py
    F(
        "sim/pipeline/scene.py",
        "marker = chain[0] + np.array([0.0, lengths.sum()]) if target is None",
        "marker = chain[-1] if target is None",
        "build_scene: default target is the given pose's tip, not the home tip",
    ),
    F(
        "sim/pipeline/scene.py",
        "joint.damping = [damping[k], 0.0, 0.0]",
        "joint.damping = [damping[0], 0.0, 0.0]",
        "build_scene: every joint gets the base joint's damping",
    ),
    F(
        "sim/pipeline/params.py",
        "return -(float(link_radius) + FLOOR_CLEARANCE)",
        "return -(float(link_radius) - FLOOR_CLEARANCE)",
        "floor height: clearance subtracted (a lying link touches the floor)",
    ),
    # ---- sim/gym/env.py
    F(
        "sim/gym/env.py",
        "                self.data.qpos,\n                self.data.qvel,",
        "                self.data.qpos,\n                self.data.qpos,",
        "observation: qvel block filled with qpos",
    ),
    F(
        "sim/gym/env.py",
        "                self._scene.tip(self.data),\n                self._target,",
        "                self._target,\n                self._scene.tip(self.data),",
        "observation: tip and target blocks swapped",
    ),
    F(
        "sim/gym/env.py",
        "        self._previous_action = action.copy()\n",
        "",
        "control cost never updates the previous action",
    ),
    F(
        "sim/gym/env.py",
        "        self._previous_action = self.data.qpos.copy()\n",
        "        self._previous_action = np.zeros(self.model.nu)\n",
        "control cost's first step compares with zero, not the reset pose",
    ),
    F(
        "sim/gym/env.py",
        "self._collision_kind = self._scene.collision_kind(self.data, self._collision_depth)",
        "kind = self._scene.collision_kind(self.data, self._collision_depth)\n"
        '                self._collision_kind = "" if kind == "self" else kind',
        "self-collision never reported by the env",
    ),
    F(
        "sim/gym/env.py",
        "self._scene.collision_kind(self.data, self._collision_depth)",
        "self._scene.collision_kind(self.data, COLLISION_DEPTH)",
        "env ignores its collision_depth argument",
    ),
    F(
        "sim/gym/env.py",
        "out_of_range = int(np.count_nonzero((action < low) | (action > high)))",
        "out_of_range = int(np.count_nonzero(action > high))",
        "env out_of_range ignores setpoints below the range",
    ),
    F(
        "sim/gym/env.py",
        "distance <= self._reach_tolerance and speed <= self._settle_speed",
        "distance <= self._reach_tolerance",
        "settled ignores the joint speed",
    ),
    F(
        "sim/gym/env.py",
        '(self._terminate_on_reach and info["settled"])',
        '(info["settled"])',
        "terminate_on_reach=False still terminates",
    ),
    F(
        "sim/gym/env.py",
        "slots[k] = (*obstacle.a, *obstacle.b, obstacle.radius, 1.0)",
        "slots[k] = (*obstacle.b, *obstacle.a, obstacle.radius, 1.0)",
        "observation: obstacle ends swapped",
    ),
    F(
        "sim/gym/env.py",
        "reward_collision = -self._w_collision if collided else 0.0",
        "reward_collision = -self._w_collision if collided else -self._w_ctrl",
        "collision reward charged without a collision",
    ),
    # ---- sim/gym/policy.py
    F(
        "sim/gym/policy.py",
        "key = (tuple(target), obstacles)",
        "key = (tuple(target),)",
        "policy does not solve again when only the obstacles change",
    ),
    F(
        "sim/gym/policy.py",
        "RestToRest.along(self.path.waypoints, self.max_step, quantum=1.0)",
        "RestToRest.along(self.path.waypoints, self.max_step)",
        "plan schedule not in whole calls (no rest at waypoints)",
    ),
    F(
        "sim/gym/policy.py",
        "if self.avoid_floor and math.isfinite(floor) else ())",
        "if False else ())",
        "policy never gives the solver the floor",
    ),
    F(
        "sim/gym/policy.py",
        "            self._calls = 0\n        return self._next()",
        "        return self._next()",
        "a new plan continues the old schedule's clock",
    ),
    # ---- sim/problems.py
    F(
        "sim/problems.py",
        "radius = math.sqrt(rng.uniform(r_lo**2, r_hi**2))",
        "radius = rng.uniform(r_lo, r_hi)",
        "episode targets uniform in distance, not by area",
    ),
    # ---- sim/studies
    F(
        "sim/studies/compare.py",
        "if r.success and r.steps_to_reach is not None]",
        "if r.steps_to_reach is not None]",
        "compare: steps to reach averaged over unsuccessful episodes too",
    ),
    F(
        "sim/studies/compare.py",
        "collision_rate=sum(r.collided for r in results) / len(results),",
        "collision_rate=sum(r.collided for r in results[1:]) / len(results),",
        "compare: collision rate skips the first episode",
    ),
    F(
        "sim/studies/bench.py",
        "    ok = ok and drift <= BENCH_TOL\n",
        "",
        "bench: link drift not part of success",
    ),
    F(
        "sim/studies/bench.py",
        'row["t_ratio"] = row["t_median_ms"] / base',
        'row["t_ratio"] = base / row["t_median_ms"]',
        "bench: time ratio inverted",
    ),
    # ---- sim/reports
    F(
        "sim/reports/trials.py",
        '"reach_error": result.reach_error,',
        '"reach_error": result.ik.error,',
        "trials CSV/JSON reach-error column written with the IK error",
    ),
    F(
        "sim/reports/trials.py",
        "        fmt(r.ik.error),\n        fmt(r.reach_error),",
        "        fmt(r.ik.error),\n        fmt(r.ik.error),",
        "trials markdown reach-error column written with the IK error",
    ),
    F(
        "sim/reports/trials.py",
        "counts = {o: sum(r.outcome == o for r in results) for o in OUTCOMES}",
        "counts = {o: sum(r.outcome == o for r in results[1:]) for o in OUTCOMES}",
        "trials summary: outcome counts skip the first trial",
    ),
    F(
        "sim/reports/trials.py",
        'fmt(r.settle_time, ".3f"),',
        'fmt(r.settle_time, ".1f"),',
        "trials markdown: settle time rounded to 0.1 s",
    ),
    F(
        "sim/reports/trials.py",
        '"near_misses": len(result.near_misses),',
        '"near_misses": len(result.contacts),',
        "trials CSV/JSON near-miss count is the collision count",
    ),
    F(
        "sim/reports/trials.py",
        'f"{r.ik_time * 1e3:.3f}",',
        'f"{r.ik_time * 1e6:.3f}",',
        "trials markdown: IK time in microseconds under a [ms] header",
    ),
    F(
        "sim/reports/bench.py",
        '"err_median", "err_max", "drift_max",',
        '"err_max", "err_median", "drift_max",',
        "bench markdown: error median and max columns swapped",
    ),
    F(
        "sim/reports/bench.py",
        "f\"{100 * r['success']:.0f} %\",\n                *(",
        "f\"{r['success']:.0f} %\",\n                *(",
        "bench markdown: success as a fraction under a percent sign",
    ),
    F(
        "sim/reports/compare.py",
        'f"{x.success_rate:.0%}",',
        'f"{x.collision_rate:.0%}",',
        "compare markdown: success column shows the collision rate",
    ),
    F(
        "sim/reports/compare.py",
        'reporting.fmt(x.ik_time_per_solve * 1e3, ".3f"),',
        'reporting.fmt(x.ik_time_per_solve * 1e6, ".3f"),',
        "compare markdown: IK time in microseconds under a [ms] header",
    ),
    F(
        "sim/records.py",
        "    if isinstance(value, float) and not math.isfinite(value):\n        return None\n",
        "",
        "jsonable keeps NaN and infinity (invalid JSON)",
    ),
)


# Planted after the suite above was written, without writing a test for them first: how the
# suite does on faults it was not aimed at ("blind" in the description; --only blind).
BLIND: tuple[Fault, ...] = (
    F(
        "sim/pipeline/trial.py",
        "steps = max(1, round(CONTROL_DT / arm.model.opt.timestep))",
        "steps = max(1, round(CONTROL_DT / arm.model.opt.timestep)) + 1",
        "blind: control period one physics step too long",
    ),
    F(
        "sim/pipeline/trial.py",
        "float(np.abs(arm.data.qvel).max()) < SETTLE_JOINT_SPEED",
        "float(np.abs(arm.data.qvel).min()) < SETTLE_JOINT_SPEED",
        "blind: settled when the slowest joint is slow, not every joint",
    ),
    F(
        "sim/pipeline/trial.py",
        "if t - motion.duration >= timeout:",
        "if t >= timeout:",
        "blind: settle timeout counted from the trial's start, not the motion's end",
    ),
    F(
        "sim/pipeline/arm.py",
        "        self._check_warnings()\n        self._kinematics()\n",
        "        self._check_warnings()\n",
        "blind: positions not refreshed after stepping (near misses one step stale)",
    ),
    F(
        "sim/gym/env.py",
        "        set_target(self.model, self.data, target, self._scene)\n",
        "",
        "blind: the env's target marker never moves",
    ),
    F(
        "sim/gym/policy.py",
        "self.ik_time += time.perf_counter() - start",
        "self.ik_time = time.perf_counter() - start",
        "blind: policy IK time keeps only the last solve",
    ),
    F(
        "sim/pipeline/contacts.py",
        "out.append(Contact(time, self._kind(pair), names, -dist))",
        "out.append(Contact(time, self._kind(pair), names, dist))",
        "blind: current contacts' depth has the wrong sign",
    ),
    F(
        "sim/pipeline/plan.py",
        "        if j - i < 2:",
        "        if j - i < 1:",
        "blind: shortcut tries neighbouring waypoints too",
    ),
    F(
        "sim/reports/trials.py",
        'return a if o.is_disc else f"{a}-({o.b[0]:g}, {o.b[1]:g})"',
        'return a if not o.is_disc else f"{a}-({o.b[0]:g}, {o.b[1]:g})"',
        "blind: trials markdown writes discs as segments and capsules as discs",
    ),
    F(
        "sim/studies/compare.py",
        'out_of_range += info["out_of_range"] > 0',
        'out_of_range += info["out_of_range"]',
        "blind: compare counts out-of-range setpoints, not steps",
    ),
    F(
        "sim/records.py",
        '"b": value.b.tolist()',
        '"b": value.a.tolist()',
        "blind: a capsule's JSON has its first end twice",
    ),
    F(
        "sim/render/frames.py",
        "return t[0] + np.arange(count) / fps",
        "return np.arange(count) / fps",
        "blind: frame times start at 0, not at the first sample",
    ),
    F(
        "sim/problems.py",
        "min(a[1], b[1]) - radius >= self.floor",
        "min(a[1], b[1]) + radius >= self.floor",
        "blind: drawn obstacles may sink into the floor",
    ),
    F(
        "sim/pipeline/index.py",
        "collidable = (model.geom_contype != 0) | (model.geom_conaffinity != 0)",
        "collidable = model.geom_contype != 0",
        "blind: link geoms recognised by contype alone",
    ),
)
FAULTS += BLIND


@dataclass
class Outcome:
    """What the suite did with one fault."""

    index: int
    fault: Fault
    result: str  # caught, survived, timeout, stale
    detail: str = ""
    seconds: float = 0.0


def _tree_files(root: Path) -> list[str]:
    listed = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard", "-z"],
        cwd=root,
        check=True,
        capture_output=True,
    ).stdout.decode()
    return [p for p in listed.split("\0") if p and (root / p).is_file()]


def _copy_tree(root: Path, dest: Path) -> None:
    for rel in _tree_files(root):
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / rel, target)


def _env(tree: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tree), *filter(None, [env.get("PYTHONPATH")])])
    # No bytecode: a planted file restored within the same second could reuse a stale .pyc.
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _run(tree: Path, pytest_args: list[str], timeout: float) -> tuple[int | None, str]:
    """Run pytest in ``tree``; ``(exit code or None on timeout, output)``."""
    command = [sys.executable, "-m", "pytest", "-x", "-q", "-rfE", "-p", "no:cacheprovider"]
    proc = subprocess.Popen(
        [*command, *pytest_args],
        cwd=tree,
        env=_env(tree),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,  # a timeout kills the worker processes too
    )
    try:
        out, _ = proc.communicate(timeout=timeout)
        return proc.returncode, out
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        return None, out


def _harness_first(tree: Path) -> list[str]:
    """Every test file, those that import ``sim`` first: the same suite, faults caught sooner."""
    files = sorted((tree / "tests").glob("test_*.py"))
    uses_sim = [f for f in files if re.search(r"^(from|import) sim\b", f.read_text(), re.M)]
    rest = [f for f in files if f not in uses_sim]
    return [str(f.relative_to(tree)) for f in uses_sim + rest]


def _first_failure(output: str) -> str:
    for line in output.splitlines():
        match = re.match(r"(FAILED|ERROR) (\S+)", line)
        if match:
            return match[2]
    lines = [line for line in output.splitlines() if line.strip()]
    return lines[-1] if lines else "(no output)"


def _check_imports(tree: Path) -> None:
    code = "import sim, bezier_ik; print(sim.__file__); print(bezier_ik.__file__)"
    done = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tree,
        env=_env(tree),
        capture_output=True,
        text=True,
        check=False,
    )
    paths = done.stdout.split()
    if done.returncode or len(paths) != 2 or not all(p.startswith(str(tree)) for p in paths):
        sys.exit(f"plant_faults: the copy is not what Python imports: {done.stdout}{done.stderr}")


def _plant(tree: Path, index: int, fault: Fault, args: argparse.Namespace) -> Outcome:
    path = tree / fault.file
    if not path.is_file():
        return Outcome(index, fault, "stale", "file not found")
    text = path.read_text(encoding="utf-8")
    found = text.count(fault.original)
    if found != 1:
        return Outcome(index, fault, "stale", f"original snippet found {found} times")
    path.write_text(text.replace(fault.original, fault.planted), encoding="utf-8")
    tic = time.perf_counter()
    try:
        code, output = _run(tree, args.pytest, args.timeout)
    finally:
        path.write_text(text, encoding="utf-8")
    seconds = time.perf_counter() - tic
    if code is None:
        return Outcome(index, fault, "timeout", f"no verdict in {args.timeout:.0f} s", seconds)
    if code == 0:
        return Outcome(index, fault, "survived", "", seconds)
    return Outcome(index, fault, "caught", _first_failure(output), seconds)


def _select(spec: str | None) -> list[int]:
    if not spec:
        return list(range(len(FAULTS)))
    chosen = []
    for part in spec.split(","):
        if part.isdigit():
            chosen.append(int(part))
        else:
            chosen += [i for i, f in enumerate(FAULTS) if part in f.file or part in f.description]
    return sorted(set(i for i in chosen if 0 <= i < len(FAULTS)))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="fault numbers or text in file/description, comma list")
    parser.add_argument("--jobs", type=int, default=1, help="faults run in parallel (copies)")
    parser.add_argument("--timeout", type=float, default=600.0, help="per fault [s]")
    parser.add_argument("--list", action="store_true", help="list the faults and exit")
    parser.add_argument(
        "--natural-order",
        action="store_true",
        help="run tests/ in pytest's order (default: files that import sim first)",
    )
    parser.add_argument("pytest", nargs="*", help="pytest arguments (default: every test file)")
    args = parser.parse_args()
    chosen = _select(args.only)
    if args.list:
        for i in chosen:
            print(f"{i:3d}  {FAULTS[i].file}: {FAULTS[i].description}")
        return 0

    with tempfile.TemporaryDirectory(prefix="plant-faults-") as scratch:
        trees = queue.Queue()
        for k in range(max(1, args.jobs)):
            tree = Path(scratch) / f"tree{k}"
            _copy_tree(ROOT, tree)
            trees.put(tree)
        first = trees.queue[0]
        _check_imports(first)
        if not args.pytest:
            args.pytest = ["tests"] if args.natural_order else _harness_first(first)
        shown = " ".join(args.pytest) if len(args.pytest) < 6 else f"{len(args.pytest)} test files"
        print(f"plant_faults: baseline: pytest {shown} on an unmodified copy")
        tic = time.perf_counter()
        code, output = _run(first, args.pytest, args.timeout)
        if code != 0:
            print(output[-4000:])
            print("plant_faults: the unmodified copy does not pass; no fault result would count")
            return 2
        print(f"plant_faults: baseline passed in {time.perf_counter() - tic:.0f} s")

        def one(i: int) -> Outcome:
            tree = trees.get()
            try:
                outcome = _plant(tree, i, FAULTS[i], args)
            finally:
                trees.put(tree)
            print(f"  {i:3d} {outcome.result:8s} {FAULTS[i].description}", flush=True)
            return outcome

        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            outcomes = sorted(pool.map(one, chosen), key=lambda o: o.index)

    print()
    print("| # | file | planted fault | result | first failing test |")
    print("|---|---|---|---|---|")
    for o in outcomes:
        where = o.fault.file.removeprefix("sim/")
        print(f"| {o.index} | {where} | {o.fault.description} | {o.result} | {o.detail} |")
    counted = [o for o in outcomes if o.result != "stale"]
    caught = [o for o in counted if o.result in ("caught", "timeout")]
    stale = len(outcomes) - len(counted)
    rate = 100.0 * len(caught) / len(counted) if counted else 0.0
    print()
    print(
        f"caught {len(caught)} of {len(counted)} planted faults ({rate:.0f} %)"
        + (f"; {stale} stale (snippet not found, not counted)" if stale else "")
    )
    survivors = [o for o in counted if o.result == "survived"]
    for o in survivors:
        print(f"survived: #{o.index} {o.fault.file}: {o.fault.description}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
