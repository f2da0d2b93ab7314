"""Every solver under one signature, by name.

``SOLVERS[name](joints, target, *, obstacles=(), link_radius=0.0, **options) -> IKResult``
"""

from __future__ import annotations

import types
from collections.abc import Callable, Mapping

from .result import IKResult

__all__ = ["SOLVERS", "Solver", "get_solver"]

Solver = Callable[..., IKResult]

_REGISTRY: dict[str, Solver] = {}

SOLVERS: Mapping[str, Solver] = types.MappingProxyType(_REGISTRY)


def get_solver(name: str) -> Solver:
    """Look a solver up by name.

    Raises:
        InvalidOptionError: Unknown name, listing the valid ones.
    """
    from .errors import InvalidOptionError

    try:
        return SOLVERS[name]
    except KeyError:
        raise InvalidOptionError(
            f"unknown solver {name!r}; valid solvers: {', '.join(SOLVERS)}",
            "solver",
            name,
            tuple(SOLVERS),
        ) from None
