"""MuJoCo harness for planar IK solvers: physics trials, rendering, gymnasium env, reports.

Layers, each importing only those below it (``bezier_ik`` is the numpy-only solver library)::

    commands, cli   one module per ``bezier-ik`` subcommand: parse, validate, call, print
    reports         write only: ``write(data, out_dir) -> Path``, one form for every report
    studies sweeps  measure and return data: bench, compare, paper | sweeps: streamed trials
    gym    render   the gymnasium env and solver policies | GL backend, frames, overlays, clips
    external        mink and ikpy behind the solver signature, on the arm's model: baselines
    pipeline        target -> TrialResult: scene, setpoints, arm and contacts, motion, plan, trial
    problems        every seeded target, scene and episode set, in one place
    records _checks machine description and JSON data | argument checks
    _files          files written atomically; the set of files one run leaves in a folder
    bezier_ik       the solver library (numpy only)

Importing ``sim`` registers the gymnasium environment ``BezierIK/PlanarArmReach-v0`` and sets
a headless OpenGL backend default (``sim._gl``) before any submodule imports MuJoCo; the public
names below load on first use, so that ``import sim`` (and ``bezier-ik bench``) stays light.
"""

from __future__ import annotations

import importlib
from typing import Any

from . import _gl

_gl.configure()

import gymnasium  # noqa: E402

from .gym import ENV_ID, MAX_EPISODE_STEPS, REWARD_THRESHOLD  # noqa: E402 (no MuJoCo)

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="sim.gym.env:PlanarArmReachEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
        reward_threshold=REWARD_THRESHOLD,
    )

_LAZY = {
    "run_trial": "sim.pipeline.trial",
    "run_trials": "sim.pipeline.runner",
    "TrialResult": "sim.pipeline.result",
    "Contact": "sim.pipeline.contacts",
    "Arm": "sim.pipeline.arm",
    "joint_angles": "sim.pipeline.setpoints",
    "joint_positions": "sim.pipeline.setpoints",
    "build_scene": "sim.pipeline.scene",
    "SolverPolicy": "sim.gym.policy",
    "PlanarArmReachEnv": "sim.gym.env",
}

__all__ = [
    "ENV_ID",
    "Arm",
    "Contact",
    "PlanarArmReachEnv",
    "SolverPolicy",
    "TrialResult",
    "build_scene",
    "joint_angles",
    "joint_positions",
    "run_trial",
    "run_trials",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'sim' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
