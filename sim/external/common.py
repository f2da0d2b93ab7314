"""What the external solvers share: the arm's MuJoCo model, its joint ranges, and the verdict.

Both adapters solve the same arm the harness simulates: the shipped MJCF of the paper's arm
when the chain is that arm (base at the origin, five unit links), else the scene that
:func:`sim.pipeline.scene.build_scene` builds for the chain. The joint ranges they respect are
that model's ``jnt_range`` (arm5: base +-100 deg, the others +-170 deg), on MuJoCo's joint
angles, which are the relative angles of :func:`bezier_ik.relative_angles` with the first
measured from straight up (:mod:`sim.pipeline.setpoints`).

The ``joint_limits`` option of both adapters:

- ``"model"`` (default): the model's ranges;
- ``None``: no limits (every joint free, as the library's solvers run by default);
- ``[(low, high), ...]``: one pair per link [rad] on those angles, ``-pi <= low <= high <= pi``
  (``(-pi, pi)`` leaves a joint free), the library's form of the option.

Rules: a start pose outside the limits is clipped into them before solving
(``info["start_clipped"]``); ``REACHED`` needs the final pose within the limits to
:data:`LIMIT_TOL` (a pose that reaches outside them is ``NOT_CONVERGED``,
``info["within_limits"] = False``); neither solver knows obstacles, so ``finish`` measures the
clearance and a pose that collides is ``BLOCKED``.
"""

from __future__ import annotations

import copy
import functools
import math
from typing import Any

import mujoco
import numpy as np

from bezier_ik.chain import link_lengths, relative_angles
from bezier_ik.errors import InvalidOptionError
from bezier_ik.problem import Problem, finish
from bezier_ik.result import IKResult
from bezier_ik.scenes import PAPER_JOINTS

from ..pipeline.scene import build_scene, load_arm5
from ..pipeline.setpoints import joint_positions

__all__ = [
    "LIMIT_TOL",
    "ChainKey",
    "Limits",
    "arm_model",
    "as_limits",
    "chain_key",
    "start_angles",
    "verdict",
]

LIMIT_TOL = 1e-9
"""How far [rad] a final angle may lie outside its range and still count as within it (the
rounding of positions computed from angles, not a slack the solvers may use)."""

_PAPER_LENGTHS = tuple(link_lengths(PAPER_JOINTS).tolist())

_KEY_DIGITS = 12

Limits = tuple[tuple[float, float], ...] | None
"""One ``(low, high)`` pair per link [rad], or ``None`` for no limits."""


ChainKey = tuple[tuple[float, float], tuple[float, ...]]
"""A chain as the models are cached by: its base and its link lengths."""


def chain_key(problem: Problem) -> ChainKey:
    """``problem``'s base and link lengths as plain tuples, to :data:`_KEY_DIGITS` digits.

    A pose that a solver returned has lengths off by ~1e-16 from the chain it started as:
    rounded, a tracked chain keeps finding its compiled model instead of compiling a new one.
    """

    def key(v: float) -> float:
        return float(f"{v:.{_KEY_DIGITS}g}")

    base = (key(problem.base[0]), key(problem.base[1]))
    return base, tuple(key(v) for v in problem.lengths.tolist())


@functools.lru_cache(maxsize=32)
def _model(key: ChainKey) -> mujoco.MjModel:
    base, lengths = key
    if base == (0.0, 0.0) and lengths == _PAPER_LENGTHS:
        return load_arm5()
    # build_scene reads only the base and the link lengths: the chain straight up will do.
    heights = np.concatenate([[0.0], np.cumsum(lengths)])
    return build_scene(np.asarray(base) + np.column_stack([np.zeros_like(heights), heights]))


@functools.lru_cache(maxsize=32)
def arm_model(key: ChainKey, limits: Limits) -> mujoco.MjModel:
    """The arm's model for a chain with ``limits`` as its joint ranges, compiled once.

    The shipped arm5 scene for the paper's arm, else :func:`sim.pipeline.scene.build_scene`;
    a copy whose ranges are ``limits`` (``jnt_limited`` off for ``None``) when they differ from
    the model's own. Cached: do not modify it.
    """
    model = _model(key)
    if limits is not None and np.all(model.jnt_limited) and np.array_equal(model.jnt_range, limits):
        return model
    edited = copy.copy(model)
    if limits is None:
        edited.jnt_limited[:] = 0
    else:
        edited.jnt_range[:] = np.asarray(limits, dtype=float)
        edited.jnt_limited[:] = 1
    return edited


def as_limits(solver: str, value: Any, problem: Problem) -> Limits:
    """The ``joint_limits`` option checked: the model's ranges, ``None``, or validated pairs.

    Raises:
        InvalidOptionError: Not ``"model"``, ``None`` or one pair of numbers per link with
            ``-pi <= low <= high <= pi``; the message says which pair and why.
    """
    if value is None:
        return None
    n = problem.n_links
    if isinstance(value, str):
        if value != "model":
            raise InvalidOptionError(
                f"{solver}: joint_limits expected 'model', None or {n} (low, high) pairs "
                f"[rad], got {value!r}",
                "joint_limits",
                value,
            )
        return tuple((float(lo), float(hi)) for lo, hi in _model(chain_key(problem)).jnt_range)
    try:
        pairs = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        pairs = None
    if pairs is None or pairs.shape != (n, 2):
        raise InvalidOptionError(
            f"{solver}: joint_limits expected {n} (low, high) pairs [rad], one per link, "
            f"got {value!r}",
            "joint_limits",
            value,
        )
    for k, (low, high) in enumerate(pairs.tolist()):
        if not (-math.pi <= low <= high <= math.pi):  # NaN fails too
            raise InvalidOptionError(
                f"{solver}: joint_limits[{k}] expected -pi <= low <= high <= pi [rad], "
                f"got ({low!r}, {high!r})",
                "joint_limits",
                value,
            )
    return tuple((low, high) for low, high in pairs.tolist())


def start_angles(problem: Problem, limits: Limits) -> tuple[np.ndarray, bool]:
    """The start pose's joint angles [rad], clipped into ``limits``, and whether they were."""
    angles = relative_angles(problem.joints)
    if limits is None:
        return angles, False
    low, high = np.asarray(limits).T
    clipped = np.clip(angles, low, high)
    return clipped, bool(np.any(clipped != angles))


def verdict(
    problem: Problem,
    angles: np.ndarray,
    limits: Limits,
    *,
    solver: str,
    iterations: int,
    tol: float,
    info: dict[str, Any],
) -> IKResult:
    """The result for a solver's final joint angles, by the library's one status rule.

    ``UNREACHABLE`` beyond the chain's length or inside its inner disc; ``NOT_CONVERGED`` when
    the tip is off by more than ``tol`` or an angle lies outside ``limits``; ``BLOCKED`` when a
    reaching pose collides; else ``REACHED``.
    """
    pose = joint_positions(angles, problem.lengths, base=problem.base)
    within = True
    if limits is not None:
        low, high = np.asarray(limits).T
        within = bool(np.all((angles >= low - LIMIT_TOL) & (angles <= high + LIMIT_TOL)))
    return finish(
        problem,
        pose,
        solver=solver,
        iterations=iterations,
        tol=tol,
        unreachable=problem.beyond_reach(tol) or problem.inside_inner_disc(tol),
        converged=within,
        info={**info, "within_limits": within},
    )
