"""Moving-target sweeps: the target walks small steps along radial lines and circles.

The kinematic benchmark's moving-target section (:mod:`sim.studies.bench_moving`) tracks these
paths, each solve warm-started from the previous pose, and measures the joint jumps. Radial
lines cross every curve family's region of distance (the paper's parabola far out, the blend,
the arc near the base, the bridge for a dominant link); circles sweep the direction at a fixed
distance. numpy only; see :mod:`sim.problems` for the seeding rule.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from .draw import stream

__all__ = [
    "CIRCLE_FRACTIONS",
    "QUICK_SWEEP_CHAINS",
    "SWEEP_CHAINS",
    "SWEEP_STEP",
    "SweepChain",
    "circle_sweep",
    "radial_sweep",
    "sweep_chain",
    "sweep_paths",
]

SWEEP_STEP = 0.005
"""Distance the target moves between frames [link units]."""

CIRCLE_FRACTIONS = (0.15, 0.4, 0.65, 0.9)
"""Radii of the sweep circles, as fractions of the way from the inner to the outer radius."""


@dataclass(frozen=True)
class SweepChain:
    """A chain of the sweeps: it starts standing straight up from its base.

    Attributes:
        name: Label in reports.
        base: Base position (2,) [link units].
        lengths: Link lengths [link units].
    """

    name: str
    base: tuple[float, float]
    lengths: tuple[float, ...]

    def start(self) -> np.ndarray:
        """The start pose (m, 2) [link units]: the chain straight up from its base."""
        offsets = np.concatenate([[0.0], np.cumsum(self.lengths)])
        return np.array(self.base) + offsets[:, None] * np.array([0.0, 1.0])

    @property
    def reach(self) -> tuple[float, float]:
        """Inner and outer radius of the reachable annulus [link units]."""
        total = math.fsum(self.lengths)
        return max(0.0, 2.0 * max(self.lengths) - total), total


SWEEP_CHAINS = (
    SweepChain("paper", (0.0, 0.0), (1.0,) * 5),
    SweepChain("uneven", (0.0, 0.0), (1.5, 0.5, 1.2, 0.3, 0.8)),
    SweepChain("dominant", (0.0, 0.0), (0.5, 2.5, 0.6, 0.4)),
    SweepChain("offset-base", (1.5, -0.7), (1.0,) * 5),
    SweepChain("3-links", (0.0, 0.0), (1.2, 1.0, 0.8)),
    SweepChain("8-links", (0.0, 0.0), (0.8, 0.5, 0.7, 0.6, 0.4, 0.9, 0.5, 0.6)),
)
"""The chains of the full sweeps: the paper's arm, uneven links, a dominant link (an inner
unreachable disc: the bridge family), an offset base, 3 and 8 links."""

QUICK_SWEEP_CHAINS = ("paper", "dominant")
"""The chains of a short run (``bezier-ik bench --quick``)."""


def sweep_chain(name: str) -> SweepChain:
    """A chain of :data:`SWEEP_CHAINS` by name.

    Raises:
        ValueError: Unknown name (lists the valid ones).
    """
    for chain in SWEEP_CHAINS:
        if chain.name == name:
            return chain
    names = ", ".join(c.name for c in SWEEP_CHAINS)
    raise ValueError(f"sweep chain: expected one of {names}, got {name!r}")


def _positive_step(step: float) -> float:
    if not (isinstance(step, int | float) and math.isfinite(step) and step > 0):
        raise ValueError(f"step: expected a finite number > 0 [link units], got {step!r}")
    return float(step)


def radial_sweep(
    chain: SweepChain, phi: float, *, step: float = SWEEP_STEP, inward: bool = False
) -> np.ndarray:
    """Targets on the ray from the base at angle ``phi`` [rad], ``step`` apart (k, 2).

    From one step outside the inner disc (``r_min + step``; ``step`` for chains without one)
    to full reach (the last frame exactly at the chain's length), or back with ``inward``.
    """
    step = _positive_step(step)
    r_min, total = chain.reach
    radii = np.append(np.arange(r_min + step, total, step), total)
    if inward:
        radii = radii[::-1]
    return np.array(chain.base) + radii[:, None] * np.array([math.cos(phi), math.sin(phi)])


def circle_sweep(
    chain: SweepChain, radius: float, phi0: float, *, step: float = SWEEP_STEP
) -> np.ndarray:
    """Targets once around the circle of ``radius`` about the base, counter-clockwise (k, 2).

    From angle ``phi0`` [rad] back to it (first = last), at most ``step`` apart along the circle.
    """
    step = _positive_step(step)
    n = max(8, math.ceil(2.0 * math.pi * radius / step))
    phi = phi0 + 2.0 * math.pi * np.arange(n + 1) / n
    return np.array(chain.base) + radius * np.column_stack([np.cos(phi), np.sin(phi)])


def sweep_paths(
    chain: SweepChain,
    *,
    step: float = SWEEP_STEP,
    seed: int = 0,
    radials: int = 4,
    circles: Sequence[float] = CIRCLE_FRACTIONS,
) -> Iterator[tuple[str, np.ndarray]]:
    """Every sweep of one chain: ``(label, targets (k, 2))``, seeded.

    ``radials`` radial lines at seeded random directions (the first half outward, the rest
    inward) cross every family's region of distance; one circle per fraction of
    ``circles`` (of the way from the inner to the outer radius, but at least 0.25 from the
    base, where one step turns the base angle by at most 1.2 deg by geometry alone) sweeps the
    direction at a fixed distance. The directions come from the chain's own stream, so a
    chain's paths do not depend on which other chains are swept.
    """
    rng = stream(seed, f"sweeps-{chain.name}")
    for k in range(radials):
        phi = float(rng.uniform(-math.pi, math.pi))
        inward = k >= (radials + 1) // 2
        label = f"radial {'in' if inward else 'out'} {math.degrees(phi):+.0f} deg"
        yield label, radial_sweep(chain, phi, step=step, inward=inward)
    r_min, total = chain.reach
    for fraction in circles:
        radius = max(0.25, r_min + fraction * (total - r_min))
        phi0 = float(rng.uniform(-math.pi, math.pi))
        yield f"circle r={radius:.3f}", circle_sweep(chain, radius, phi0, step=step)
