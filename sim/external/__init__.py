"""External IK solvers as harness baselines: mink and ikpy behind the project's solver signature.

``solver(joints, target, *, obstacles=(), link_radius=0.0, **options) -> bezier_ik.IKResult``,
the signature of :data:`bezier_ik.SOLVERS`, validated and judged by the library's own
:func:`bezier_ik.problem.make_problem` and :func:`bezier_ik.problem.finish`, so that their
statuses and errors are measured the same way as every solver's. They live in the harness, not
in the numpy-only library, because they solve the arm's MuJoCo model (mink) or its joint ranges
(both): :mod:`sim.external.common`.

- ``"mink"``: differential IK on the MJCF, a QP per step (:mod:`sim.external.mink_ik`);
- ``"ikpy"``: SciPy's bounded least squares on an ikpy chain (:mod:`sim.external.ikpy_ik`).

Both are optional (extra ``baselines``); :func:`find` says why one is missing instead of
failing, and importing this package imports neither (nor MuJoCo).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from bezier_ik.errors import InvalidOptionError
from bezier_ik.result import IKResult
from bezier_ik.solvers import SOLVERS

__all__ = ["EXTERNAL", "EXTRA", "find", "get_solver", "solver_names"]

Solver = Callable[..., IKResult]

EXTERNAL = ("mink", "ikpy")
"""Names of the external solvers, in report order."""
EXTRA = "baselines"
"""The optional extra that installs them."""

_WHERE = {"mink": ("mink_ik", "mink_solve"), "ikpy": ("ikpy_ik", "ikpy_solve")}


def solver_names() -> tuple[str, ...]:
    """Every name the harness can run: :data:`bezier_ik.SOLVERS`, then :data:`EXTERNAL`."""
    return (*SOLVERS, *EXTERNAL)


def find(name: str) -> tuple[Solver | None, str]:
    """An external solver by name, or ``None`` and the one-line reason it cannot run.

    Raises:
        InvalidOptionError: ``name`` is not in :data:`EXTERNAL` (lists them).
    """
    if name not in _WHERE:
        raise InvalidOptionError(
            f"unknown external solver {name!r}; external solvers: {', '.join(EXTERNAL)}",
            "solver",
            name,
            EXTERNAL,
        )
    module, function = _WHERE[name]
    try:
        loaded = importlib.import_module(f"{__name__}.{module}")
    except ImportError as exc:
        return None, f"not installed (optional extra: pip install 'bezier-ik[{EXTRA}]'): {exc}"
    return getattr(loaded, function), "installed"


def get_solver(name: str) -> Solver:
    """A solver of :data:`bezier_ik.SOLVERS` or an external one, by name.

    Raises:
        InvalidOptionError: Unknown name (lists every valid one).
        ImportError: An external solver whose package is not installed (names the extra).
    """
    if name in SOLVERS:
        return SOLVERS[name]
    if name not in EXTERNAL:
        raise InvalidOptionError(
            f"unknown solver {name!r}; valid solvers: {', '.join(solver_names())}",
            "solver",
            name,
            solver_names(),
        )
    solver, why = find(name)
    if solver is None:
        raise ImportError(f"solver {name!r} is {why}")
    return solver
