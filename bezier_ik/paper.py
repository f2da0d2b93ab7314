"""The paper's own algorithm, as its pseudo-code gives it (steps 6-10): discrete, in its frame.

Reproduced faithfully, including where it falls short; the exact mode (:mod:`bezier_ik.bezier`)
is the repair. The algorithm, in the paper's world frame:

1. P0 is the base, P2 the target, P1 starts at the current end effector.
2. ``k`` levels ``y_P = linspace(y_P0, y_P1, k)`` for P1's y coordinate (its x stays at the end
   effector's x).
3. For a level, the curve is sampled at ``n`` equally spaced parameters ``t`` (step 6); each
   interior joint is snapped to the first sample, after the previous joint's sample, whose
   distance from the previous joint reaches the link length (step 8: linear scan, or binary
   search over the remaining samples).
4. P1's level is lowered until the last link fits, ``|T - j_(m-1)| = d_(m-1)`` (step 10: linear
   scan from the top level down, or the paper's binary search starting at the top level within
   the upper half of the levels and extending to the lower half when needed).

Interpretations where the pseudo-code is loose, each stated here once: exact equality of
distances never happens between samples, so a search stops at the first sample at or beyond the
link length (linear and binary agree on it), and the level search stops where the mismatch
changes sign, keeping the better of the two levels around the change; the binary joint search
runs over the samples after the previous joint (over the whole curve it could find points behind
it); a level whose curve is too short to place every joint counts as "last link too short".

The end effector is put on the ray from the last interior joint toward the target at the last
link's length, so the pose is a chain and ``IKResult.error`` is the paper's figure, the
mismatch ``| |T - j_(m-1)| - d_(m-1) |``; interior links are off by up to one sample spacing,
reported as ``IKResult.link_error``. ``iterations`` counts sample-distance evaluations (the
unit of the paper's formulas ``k (m-2) n`` and ``log2(k) (m-2) log2(n)``); ``info`` has the P1
levels evaluated.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np
import numpy.typing as npt

from .errors import InvalidOptionError
from .families import straight_candidate
from .problem import (
    LIMIT_OPTIONS,
    Problem,
    finish,
    limit_options,
    make_problem,
    option,
    unknown_options,
)
from .result import IKResult

__all__ = [
    "PAPER_BINARY",
    "PAPER_LINEAR",
    "solve_paper",
    "solve_paper_binary",
    "solve_paper_linear",
]

PAPER_LINEAR = {"n": 4101, "k": 800}
"""The paper's settings for linear search (section IV)."""

PAPER_BINARY = {"n": 5001, "k": 900}
"""The paper's settings for binary search (section IV)."""

_OPTIONS = ("n", "k", "search", "tol", "max_levels", "min_clearance", "p1_shift")
_DEFAULT_TOL = 2e-3
"""Default REACHED tolerance of the paper modes, as a fraction of the chain's length (1e-2 on
the paper's arm: a few curve-sample spacings)."""
_MAX_N = 100_000
_MAX_K = 10_000


class _Curve:
    """One level's curve, sampled lazily at ``t_j = j / (n - 1)``."""

    __slots__ = ("n", "p0", "p1", "p2", "samples")

    def __init__(
        self,
        p0: tuple[float, float],
        p1: tuple[float, float],
        p2: tuple[float, float],
        n: int,
        dense: bool,
    ) -> None:
        self.n, self.p0, self.p1, self.p2 = n, p0, p1, p2
        self.samples = None
        if dense:
            t = np.linspace(0.0, 1.0, n)[:, None]
            self.samples = (
                (1 - t) ** 2 * np.asarray(p0)
                + 2 * t * (1 - t) * np.asarray(p1)
                + t**2 * np.asarray(p2)
            )

    def point(self, j: int) -> tuple[float, float]:
        t = j / (self.n - 1)
        a, b, c = (1 - t) * (1 - t), 2 * t * (1 - t), t * t
        return (
            a * self.p0[0] + b * self.p1[0] + c * self.p2[0],
            a * self.p0[1] + b * self.p1[1] + c * self.p2[1],
        )


def _place_linear(curve: _Curve, lengths: list[float]) -> tuple[list[int] | None, int]:
    """Step 8a: scan forward from the previous joint's sample. Returns (indices, evaluations)."""
    samples = curve.samples
    idx, indices, count = 0, [0], 0
    for d in lengths:
        rest = samples[idx + 1 :]
        dist = np.hypot(rest[:, 0] - samples[idx, 0], rest[:, 1] - samples[idx, 1])
        hits = np.flatnonzero(dist >= d)
        if hits.size == 0:
            return None, count + len(rest)
        count += int(hits[0]) + 1
        idx += int(hits[0]) + 1
        indices.append(idx)
    return indices, count


def _place_binary(curve: _Curve, lengths: list[float]) -> tuple[list[int] | None, int]:
    """Step 8b: binary search over the samples after the previous joint's."""
    idx, indices, count = 0, [0], 0
    last = curve.n - 1
    for d in lengths:
        cx, cy = curve.point(idx)
        px, py = curve.point(last)
        count += 1
        if math.hypot(px - cx, py - cy) < d:
            return None, count
        low, up = idx, last
        while up - low > 1:
            mid = (low + up) // 2
            mx, my = curve.point(mid)
            count += 1
            if math.hypot(mx - cx, my - cy) >= d:
                up = mid
            else:
                low = mid
        idx = up
        indices.append(idx)
    return indices, count


class _Level:
    """The outcome of one P1 level: joint samples and the last-link mismatch."""

    __slots__ = ("curve", "indices", "mismatch", "y")

    def __init__(self, y: float, curve: _Curve, indices: list[int] | None, mismatch: float) -> None:
        self.y, self.curve, self.indices, self.mismatch = y, curve, indices, mismatch


def _evaluate(
    problem: Problem, x1: float, y: float, n: int, search: str, counter: list[int]
) -> _Level:
    p0 = tuple(problem.base.tolist())
    p2 = tuple(problem.target.tolist())
    curve = _Curve(p0, (x1, y), p2, n, dense=search == "linear")
    interior = problem.lengths.tolist()[:-1]
    place = _place_linear if search == "linear" else _place_binary
    indices, count = place(curve, interior)
    counter[0] += count
    counter[1] += 1
    if indices is None:
        return _Level(y, curve, None, -math.inf)  # curve too short: last link "too short"
    jx, jy = curve.point(indices[-1])
    mismatch = math.hypot(p2[0] - jx, p2[1] - jy) - problem.lengths[-1]
    return _Level(y, curve, indices, mismatch)


def _better(a: _Level | None, b: _Level) -> _Level:
    if a is None or a.indices is None:
        return b
    if b.indices is None:
        return a
    return a if abs(a.mismatch) <= abs(b.mismatch) else b


def _search_linear(
    problem: Problem, x1: float, levels: np.ndarray, n: int, counter: list[int]
) -> _Level:
    """Step 10a: lower P1 level by level from the top until the last link fits."""
    previous = None
    for y in levels[::-1]:
        level = _evaluate(problem, x1, float(y), n, "linear", counter)
        if level.mismatch <= 0.0:
            return _better(previous, level)
        previous = level
    return previous


def _search_binary(
    problem: Problem, x1: float, levels: np.ndarray, n: int, max_levels: int, counter: list[int]
) -> _Level:
    """Step 10b: the paper's binary search over the levels, upper half first.

    The search starts at the top level within ``[y_mid, y_P1]``; if the last link is still too
    long at the lower bound, the levels are laid anew from ``y_P0`` to that bound (the paper's
    "extend the lower bound to y_P0") and the search goes on there.
    """
    k = len(levels)
    low, up = (k - 1) // 2, k - 1
    mid = up  # "mid = y_P1": the first evaluation is at the top level
    low_known = False  # whether the level at `low` has been evaluated (and was too short)
    best: _Level | None = None
    while counter[1] < max_levels:
        level = _evaluate(problem, x1, float(levels[mid]), n, "binary", counter)
        best = _better(best, level)
        if level.mismatch == 0.0:
            return level
        if level.mismatch > 0.0:  # last link too long: lower P1
            if mid == low:
                if low == 0:
                    return best  # nothing lower to try
                levels = np.linspace(levels[0], levels[low], k)
                low, up, low_known = 0, k - 1, False
                mid = (low + up) // 2
                continue
            up = mid
        else:
            low, low_known = mid, True
        if up - low <= 1:
            if not low_known:
                mid = low
                continue
            return best
        mid = (low + up) // 2
    return best


def solve_paper(
    problem: Problem,
    *,
    n: int,
    k: int,
    search: str,
    tol: float | None = None,
    max_levels: int | None = None,
    min_clearance: float = 0.0,
    p1_shift: float = 0.0,
    solver: str = "bezier-paper",
) -> IKResult:
    """Run the paper's algorithm on a validated problem (see the module doc)."""
    tol = _DEFAULT_TOL * problem.total if tol is None else tol
    if problem.distance >= problem.total:
        return finish(
            problem,
            straight_candidate(problem).joints,
            solver=solver,
            iterations=0,
            tol=tol,
            unreachable=problem.beyond_reach(tol),
            min_clearance=min_clearance,
            curve="straight",
        )
    x1, y1 = problem.joints[-1].tolist()
    x1 += p1_shift  # the paper's shift of P1 along x (section III.D, Fig. 5 and target (2, 2))
    y0 = float(problem.base[1])
    levels = np.linspace(y0, y1, k)
    counter = [0, 0]  # sample-distance evaluations, P1 levels evaluated
    budget = max_levels if max_levels is not None else 4 * k
    if search == "linear":
        level = _search_linear(problem, x1, levels, n, counter)
    else:
        level = _search_binary(problem, x1, levels, n, budget, counter)
    info: dict[str, Any] = {
        "p1_levels": counter[1],
        "n": n,
        "k": k,
        "search": search,
        "weights": (1.0, 1.0, 1.0),
    }
    if level is None or level.indices is None:
        joints = straight_candidate(problem).joints
        info["reason"] = "no level of P1 gave a curve long enough for the chain"
        return finish(
            problem,
            joints,
            solver=solver,
            iterations=counter[0],
            tol=tol,
            unreachable=problem.inside_inner_disc(tol),
            converged=False,
            min_clearance=min_clearance,
            curve=None,
            info=info,
        )
    curve = level.curve
    points = [curve.point(j) for j in level.indices]
    jx, jy = points[-1]
    tx, ty = problem.target.tolist()
    gap = math.hypot(tx - jx, ty - jy)
    d_last = float(problem.lengths[-1])
    tip = (jx + d_last * (tx - jx) / gap, jy + d_last * (ty - jy) / gap) if gap > 0 else (tx, ty)
    joints = np.array([*points, tip])
    info["p1"] = (x1, level.y)
    info["last_link_mismatch"] = level.mismatch
    return finish(
        problem,
        joints,
        solver=solver,
        iterations=counter[0],
        tol=tol,
        unreachable=problem.inside_inner_disc(tol),
        min_clearance=min_clearance,
        control_points=np.array([curve.p0, curve.p1, curve.p2]),
        curve="quadratic",
        info=info,
    )


def _parse(name: str, defaults: dict[str, int], options: dict[str, Any]) -> dict[str, Any]:
    unknown_options(name, options, (*_OPTIONS, *LIMIT_OPTIONS))
    out: dict[str, Any] = {
        "n": option(name, "n", options.get("n", defaults["n"]), int, low=3, high=_MAX_N),
        "k": option(name, "k", options.get("k", defaults["k"]), int, low=2, high=_MAX_K),
    }
    search = options.get("search", name.rsplit("-", 1)[-1])
    if search not in ("linear", "binary"):
        raise InvalidOptionError(
            f"{name}: search expected 'linear' or 'binary', got {search!r}",
            "search",
            search,
            ("linear", "binary"),
        )
    out["search"] = search
    if "tol" in options:
        out["tol"] = option(name, "tol", options["tol"], float, low=0.0, low_open=True)
    if options.get("max_levels") is not None:
        out["max_levels"] = option(name, "max_levels", options["max_levels"], int, low=1)
    if "min_clearance" in options:
        out["min_clearance"] = option(
            name, "min_clearance", options["min_clearance"], float, low=0.0
        )
    if "p1_shift" in options:
        out["p1_shift"] = option(name, "p1_shift", options["p1_shift"], float)
    return out


def solve_paper_linear(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] = (),
    link_radius: float = 0.0,
    **options: Any,
) -> IKResult:
    """The paper's algorithm with linear searches, at its n = 4101, k = 800.

    Args:
        joints: Current joint positions (m, 2) [link units].
        target: Target (2,) [link units].
        obstacles: Obstacles; measured (clearance, BLOCKED) but not avoided, as in the
            paper's reach tests.
        link_radius: Radius of the link capsules [link units].
        **options: ``n`` (curve samples), ``k`` (P1 levels), ``tol`` (REACHED tolerance for the
            tip and every link [link units], default 2e-3 times the chain's length: 1e-2 on the
            paper's arm, a few sample spacings),
            ``max_levels`` (budget of P1 levels), ``min_clearance``, ``p1_shift`` (shift of P1
            along x from the end effector, the paper's remedy in its critical zone [link units]),
            ``joint_limits`` and ``base_angle`` (as for every solver: the paper's algorithm
            does not search for an in-limit pose, a pose outside the limits is ``BLOCKED``).

    Raises:
        BezierIKError: Bad input or options.
    """
    problem = make_problem(joints, target, obstacles, link_radius, **limit_options(options))
    return solve_paper(
        problem,
        solver="bezier-paper-linear",
        **_parse("bezier-paper-linear", PAPER_LINEAR, options),
    )


def solve_paper_binary(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] = (),
    link_radius: float = 0.0,
    **options: Any,
) -> IKResult:
    """The paper's algorithm with binary searches, at its n = 5001, k = 900.

    Same arguments as :func:`solve_paper_linear`.
    """
    problem = make_problem(joints, target, obstacles, link_radius, **limit_options(options))
    return solve_paper(
        problem,
        solver="bezier-paper-binary",
        **_parse("bezier-paper-binary", PAPER_BINARY, options),
    )
