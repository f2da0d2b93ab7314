"""Every seeded problem set of the harness, in one place: targets, scenes, sweeps, episodes.

numpy only. All sets start from the paper's arm (five unit links standing straight up from the
origin) unless a chain is given. Each set draws from its own random stream (:func:`stream`),
seeded by the seed and the set's name, point by point, so that a set's first ``k`` problems are
the same whatever its size and whatever other sets were drawn with the same seed.

- **Benchmark sets** (:func:`bench_sets`): ``random`` (tips of forward kinematics of uniformly
  random joint angles), ``near-base`` (uniform over the disc of radius 1.5), ``near-boundary``
  (0.97-0.999 of full reach), ``unreachable`` (1.05-2 times full reach) and ``obstacles`` (the
  paper's two scenes, then seeded random discs near the base-target line).
- **In-limit targets** (:func:`limit_targets`): tips of forward kinematics of random angles
  within given joint limits, so that an in-limit pose exists by construction.
- **Moving-target sweeps** (:func:`sweep_paths` on :data:`SWEEP_CHAINS`): small steps along
  radial lines and circles through every curve family's region, on six chains.
- **Trial sets** (:func:`trial_targets`, :func:`trial_scenes`): reachable targets over the upper
  half disc for ``bezier-ik trials --targets random:N``, and disc scenes near the straight path
  from the home tip to a target for ``--scene random:N``.
- **The paper's 100 tests** (:func:`paper_targets`): the quarter annulus its nine targets span.
- **Capsules on a pose** (:func:`capsule_scenes`): capsules dropped on the default pose's links.
- **Episodes** (:class:`EpisodeSampler`): the gymnasium env's target and obstacle distribution.
- **Map obstacles** (:func:`map_obstacles`): discs scattered over the workspace for
  ``bezier-ik map --scene random:N``.

Modules: ``draw`` (streams, points, reachable tips, :class:`Case`), ``bench`` (the static
benchmark sets, the paper's tests, capsules), ``sweeps`` (moving targets), ``scenes`` (trial
sets, map obstacles, episodes).
"""

from __future__ import annotations

from .bench import BENCH_SET_NOTES, BENCH_SETS, bench_sets, capsule_scenes, paper_targets
from .draw import MAX_DRAWS, Case, annulus_points, fk_targets, limit_targets, stream
from .scenes import EpisodeSampler, map_obstacles, trial_scenes, trial_targets
from .sweeps import (
    CIRCLE_FRACTIONS,
    QUICK_SWEEP_CHAINS,
    SWEEP_CHAINS,
    SWEEP_STEP,
    SweepChain,
    circle_sweep,
    radial_sweep,
    sweep_chain,
    sweep_paths,
)

__all__ = [
    "BENCH_SETS",
    "BENCH_SET_NOTES",
    "CIRCLE_FRACTIONS",
    "MAX_DRAWS",
    "QUICK_SWEEP_CHAINS",
    "SWEEP_CHAINS",
    "SWEEP_STEP",
    "Case",
    "EpisodeSampler",
    "SweepChain",
    "annulus_points",
    "bench_sets",
    "capsule_scenes",
    "circle_sweep",
    "fk_targets",
    "limit_targets",
    "map_obstacles",
    "paper_targets",
    "radial_sweep",
    "stream",
    "sweep_chain",
    "sweep_paths",
    "trial_scenes",
    "trial_targets",
]
