"""bezier-ik: planar inverse kinematics on Bezier curves, with classic baselines.

The solver library needs numpy only. Every solver shares one signature::

    result = bezier_ik.solve(joints, target, obstacles=(), link_radius=0.0)
    result = bezier_ik.SOLVERS["fabrik"](joints, target)
    batch = bezier_ik.solve_batch(joints, targets)  # many targets: batch[i] is solve's result
"""

from .batch import solve_batch, solve_batch_chunks
from .batch_fabrik import fabrik_batch
from .batch_result import STATUS_CODES, BatchResult
from .bezier import solve
from .ccd import ccd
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
from .fabrik import fabrik
from .fabrik_obstacles import fabrik_obstacles
from .jacobian import jacobian_dls, jacobian_pinv, jacobian_transpose
from .obstacles import Capsule, Floor, clearance
from .paper import solve_paper_binary, solve_paper_linear
from .result import IKResult, Status
from .self_collision import self_clearance
from .solvers import SOLVERS, get_solver

__all__ = [
    "SOLVERS",
    "STATUS_CODES",
    "BatchResult",
    "BezierIKError",
    "Capsule",
    "Floor",
    "IKResult",
    "InvalidChainError",
    "InvalidObstacleError",
    "InvalidOptionError",
    "InvalidTargetError",
    "Status",
    "ccd",
    "clearance",
    "fabrik",
    "fabrik_batch",
    "fabrik_obstacles",
    "forward_kinematics",
    "get_solver",
    "jacobian_dls",
    "jacobian_pinv",
    "jacobian_transpose",
    "link_lengths",
    "reach_limits",
    "relative_angles",
    "self_clearance",
    "solve",
    "solve_batch",
    "solve_batch_chunks",
    "solve_paper_binary",
    "solve_paper_linear",
]

__version__ = "0.1.0"
