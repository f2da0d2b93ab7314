"""Ending a curve family's Newton search on its last step, without the walk that confirms it.

The parabola's and the blend's searches (:mod:`bezier_ik.quadratic`, :mod:`bezier_ik.blend`)
find one number, P1's height or the conic's mid-height, by Newton's method on the tip's curve
parameter, each evaluation a walk of the chain along the curve. Newton stops once its next step
is below rounding, so its last walk, at a height already within rounding of the root, only
confirms it. Every walk also gives each joint's derivative ``d t / d h`` (implicit
differentiation along the walk, which Newton needs for the tip anyway), and that is enough to
carry the last walk's joints to the new height: each joint's curve parameter is then off by
about ``t'' step^2 / 2``. :func:`last_step` says where that is below rounding, measuring ``t''``
from the last two walks (where both were valid); there the search ends one walk early.

The scalar test and its array form (:func:`last_step_rows`, for :mod:`bezier_ik.batch_quadratic`
and :mod:`bezier_ik.batch_blend`) compute the same floats in the same order, so a row of a
batch ends where ``solve`` ends, on the same bits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .frame import EPS

__all__ = [
    "LAST_GAP",
    "LAST_MOVE",
    "LAST_STEP",
    "PREDICT_STEP",
    "carried",
    "last_step",
    "last_step_rows",
    "predicted",
    "predicted_rows",
    "predicts",
]

LAST_STEP = 1e-6
"""Largest Newton step, relative to the new height, that may end a search without a walk: the
joints' ``t''`` is measured over the step before, so it must be well ahead of this one."""

LAST_MOVE = 1e-5
"""Largest move of a joint's curve parameter that a carry may make (a walk that is nearly
degenerate can have huge slopes whose difference is still small)."""

LAST_GAP = 1e-2
"""Largest height between the last two walks, relative to the new height, over which their
slopes measure ``t''`` (a secant over a bisection or a long first step is not local)."""

PREDICT_STEP = 0.1
"""Largest height change, relative to the new height, over which a walk's steps are moved
along their slopes to start the next walk (:func:`predicts`); beyond it they start as they
were (a doubling step or a bisection is no small change)."""


def last_step(
    step: float, h: float, gap: float, slopes: Sequence[float], before: Sequence[float]
) -> bool:
    """Whether Newton's ``step`` to ``h`` carries the joints to within rounding of their walk's.

    Args:
        step: This Newton step's size, ``|h - h_walk|`` (above the search's own stopping size).
        h: The height Newton steps to.
        gap: The height between the last walk and the one before it, where both were valid;
            0 where the one before was not (nothing measured: no shortcut).
        slopes: Each joint's ``d t / d h`` from the last walk (the tip's included).
        before: The same from the walk before it.

    ``|slopes - before| / gap`` measures ``t''``; the error left in each joint's curve
    parameter, ``t'' step^2 / 2``, must be at most ``EPS / 2``, with ``gap`` at most
    :data:`LAST_GAP` of the height (a local secant) and no joint moving by more than
    :data:`LAST_MOVE`. The tip is a joint: its parameter lands within ``EPS / 2`` of 1, so the
    pose is the walk at ``h`` to rounding, although ``h`` itself may be off the root by up to
    ``EPS / (2 |t_tip'|)`` (more than the search's own stopping size where the tip moves
    slowly with the height). The carried joints' validity is not checked again: the walk's
    crossings were valid and none moves by more than :data:`LAST_MOVE`.
    """
    if gap == 0.0 or step > LAST_STEP * abs(h) or gap > LAST_GAP * abs(h):
        return False
    square, wide = step * step, EPS * gap
    return all(
        abs(a - b) * square <= wide and abs(a) * step <= LAST_MOVE
        for a, b in zip(slopes, before, strict=True)
    )


def last_step_rows(
    step: np.ndarray,
    h: np.ndarray,
    gap: np.ndarray,
    slopes: Sequence[np.ndarray],
    before: Sequence[np.ndarray],
) -> np.ndarray:
    """:func:`last_step` over rows (arrays (k,); the same floats): a mask."""
    size = np.abs(h)
    done = (gap != 0.0) & (step <= LAST_STEP * size) & (gap <= LAST_GAP * size)
    square, wide = step * step, EPS * gap
    with np.errstate(invalid="ignore", over="ignore"):
        for a, b in zip(slopes, before, strict=True):
            done &= np.abs(a - b) * square <= wide
            done &= np.abs(a) * step <= LAST_MOVE
    return done


def carried(ts: Sequence[float], slopes: Sequence[float], dh: float) -> list[float]:
    """The joints' curve parameters ``ts`` carried by ``dh`` along their ``slopes``."""
    return [t + s * dh for t, s in zip(ts, slopes, strict=True)]


def predicts(dh: float, h: float) -> bool:
    """Whether a walk's steps are moved by ``dh`` to start the walk at ``h`` (:func:`predicted`)."""
    return abs(dh) <= PREDICT_STEP * abs(h)


def predicted(steps: Sequence[float], slopes: Sequence[float], dh: float) -> list[float]:
    """A walk's ``steps`` moved by ``dh`` along their slopes: the next walk's Newton starts.

    A step is the difference of two joints' parameters, so its slope is the difference of
    theirs; the start is then off by about ``step''  dh^2 / 2`` instead of ``step' dh``. A
    start that is not positive and finite is 0, a cold start (as a walk's first).
    """
    moved = (s + (b - a) * dh for s, a, b in zip(steps, slopes, slopes[1:], strict=False))
    return [p if 0.0 < p < math.inf else 0.0 for p in moved]


def predicted_rows(
    steps: Sequence[Any], slopes: Sequence[np.ndarray], dh: np.ndarray, h: np.ndarray, valid
) -> list[Any]:
    """:func:`predicted` over rows, the same floats, where ``valid`` and :func:`predicts` hold.

    ``valid``: whether each row's last walk was valid. The other rows' steps are kept.
    """
    moving = valid & (np.abs(dh) <= PREDICT_STEP * np.abs(h))
    if not moving.any():
        return list(steps)
    out = []
    for s, a, b in zip(steps, slopes, slopes[1:], strict=False):
        moved = s + (b - a) * dh
        with np.errstate(invalid="ignore"):
            moved = np.where((moved > 0.0) & (moved < np.inf), moved, 0.0)
        out.append(np.where(moving, moved, s))
    return out
