"""Every solver under one signature, by name.

``SOLVERS[name](joints, target, *, obstacles=(), link_radius=0.0, **options) -> IKResult``
"""

from __future__ import annotations

import types
from collections.abc import Callable, Mapping

from .bezier import solve
from .ccd import ccd
from .errors import InvalidOptionError
from .fabrik import fabrik
from .fabrik_obstacles import fabrik_obstacles
from .jacobian import jacobian_dls, jacobian_pinv, jacobian_transpose
from .paper import solve_paper_binary, solve_paper_linear
from .result import IKResult

__all__ = ["SOLVERS", "Solver", "get_solver"]

Solver = Callable[..., IKResult]

_REGISTRY: dict[str, Solver] = {}

# The Bezier solver: exact mode, and the paper's own algorithm with linear or binary search.
_REGISTRY["bezier"] = solve
_REGISTRY["bezier-paper-linear"] = solve_paper_linear
_REGISTRY["bezier-paper-binary"] = solve_paper_binary
# Baselines: same signature, own tol / max_iter, honest statuses.
_REGISTRY["fabrik"] = fabrik
_REGISTRY["fabrik-obstacles"] = fabrik_obstacles
_REGISTRY["ccd"] = ccd
_REGISTRY["jacobian-transpose"] = jacobian_transpose
_REGISTRY["jacobian-pinv"] = jacobian_pinv
_REGISTRY["jacobian-dls"] = jacobian_dls

SOLVERS: Mapping[str, Solver] = types.MappingProxyType(_REGISTRY)


def get_solver(name: str) -> Solver:
    """Look a solver up by name.

    Raises:
        InvalidOptionError: Unknown name, listing the valid ones.
    """
    try:
        return SOLVERS[name]
    except KeyError:
        raise InvalidOptionError(
            f"unknown solver {name!r}; valid solvers: {', '.join(SOLVERS)}",
            "solver",
            name,
            tuple(SOLVERS),
        ) from None
