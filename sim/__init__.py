"""MuJoCo harness for planar IK solvers: model, physics trials, rendering, gymnasium env.

Importing ``sim`` registers the gymnasium environment ``BezierIK/PlanarArmReach-v0`` and sets
a headless OpenGL backend default; MuJoCo itself is imported only when a submodule needs it.
"""

from __future__ import annotations

import importlib
from typing import Any

from . import _gl

_gl.configure()

import gymnasium  # noqa: E402

ENV_ID = "BezierIK/PlanarArmReach-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="sim.env:PlanarArmReachEnv",
        max_episode_steps=200,
    )

# Public names, loaded on first use so that `import sim` (and the `bench` command) stays light.
_LAZY = {
    "run_trial": "sim.trial",
    "run_trials": "sim.trial",
    "TrialResult": "sim.trial",
    "Contact": "sim.arm",
    "Arm": "sim.arm",
    "joint_angles": "sim.setpoints",
    "joint_positions": "sim.setpoints",
    "SolverPolicy": "sim.policy",
    "PlanarArmReachEnv": "sim.env",
}

__all__ = [
    "ENV_ID",
    "Arm",
    "Contact",
    "PlanarArmReachEnv",
    "SolverPolicy",
    "TrialResult",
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
