"""One trial of a sweep, as a worker runs it: a row back, never an exception.

:func:`run_task` is what the local process pool and the Ray tasks call. A trial that raises
(a bad option, a MuJoCo warning turned error, a solver bug) comes back as an error row with
the exception's type and message; the sweep goes on. Only the row, and the trajectory when
asked, cross back to the parent: never the whole :class:`~sim.pipeline.result.TrialResult`.
"""

from __future__ import annotations

from typing import Any

from .rows import error_row, trajectory_row, trial_row
from .spec import Trial

__all__ = ["describe_error", "run_task"]


def describe_error(exc: BaseException) -> str:
    """One line for an exception: its type and message."""
    text = " ".join(str(exc).split()) or "(no message)"
    return f"{type(exc).__name__}: {text}"


def run_task(trial: Trial, trajectory: bool = False) -> dict[str, Any]:
    """Run one trial.

    Args:
        trial: The sweep's trial.
        trajectory: Also return the recorded trajectory.

    Returns:
        ``{"row": row, "trajectory": trajectory row or None}``.
    """
    from ..pipeline.runner import run_spec  # noqa: PLC0415 (MuJoCo: in the worker only)

    try:
        result = run_spec(trial.spec)
    except Exception as exc:  # a failed trial is a row of the sweep, not the sweep's end
        return {"row": error_row(trial, describe_error(exc)), "trajectory": None}
    return {
        "row": trial_row(result, trial),
        "trajectory": trajectory_row(trial.id, result) if trajectory else None,
    }
