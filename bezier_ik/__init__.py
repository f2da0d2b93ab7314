"""bezier-ik: planar inverse kinematics on Bezier curves, with classic baselines.

The solver library needs numpy only. Every solver shares one signature::

    result = bezier_ik.solve(joints, target, obstacles=(), link_radius=0.0)
    result = bezier_ik.SOLVERS["fabrik"](joints, target)
"""

from .bezier import solve
from .chain import (
    forward_kinematics,
    link_lengths,
    reach_limits,
    relative_angles,
)
from .errors import (
    BezierIKError,
    InvalidChainError,
    InvalidObstacleError,
    InvalidOptionError,
    InvalidTargetError,
)
from .obstacles import Capsule, Floor, clearance
from .result import IKResult, Status
from .solvers import SOLVERS, get_solver

__all__ = [
    "SOLVERS",
    "BezierIKError",
    "Capsule",
    "Floor",
    "IKResult",
    "InvalidChainError",
    "InvalidObstacleError",
    "InvalidOptionError",
    "InvalidTargetError",
    "Status",
    "clearance",
    "forward_kinematics",
    "get_solver",
    "link_lengths",
    "reach_limits",
    "relative_angles",
    "solve",
]

__version__ = "0.1.0"
