"""Every solver on the same seeded gymnasium episodes, in physics: success, error, collisions.

Episodes are drawn once from :class:`sim.gym.env.PlanarArmReachEnv`'s own distribution (episode
``i`` from ``reset(seed=seed + i)``) and replayed for every solver through ``reset(options=...)``,
so all solvers face exactly the same targets and obstacles. Each episode runs in two scenarios:
``free`` (the episode's target, no obstacles) and ``obstacles`` (the same target with 1..K drawn
obstacles). A solver drives the arm through :class:`sim.gym.policy.SolverPolicy`; MuJoCo, not the
solver, says where the tip ended up and what it touched.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium
import mujoco
from tqdm import tqdm

from bezier_ik.obstacles import Capsule
from bezier_ik.solvers import SOLVERS

from ..external import EXTERNAL, find, solver_names
from ..gym import ENV_ID
from ..gym.policy import MODES, SolverPolicy
from ..records import jsonable
from ..records import machine_info as _machine_info

__all__ = [
    "SCENARIOS",
    "Comparison",
    "Episode",
    "EpisodeResult",
    "Summary",
    "draw_episodes",
    "run_comparison",
]

SCENARIOS = ("free", "obstacles")
"""Scenario names: without obstacles, and with the episode's drawn obstacles."""


@dataclass(frozen=True)
class Episode:
    """One seeded episode: a target and the obstacles of its ``obstacles`` scenario.

    Attributes:
        index: Episode number.
        seed: Seed its target and obstacles were drawn with.
        target: Target (2,) [link units].
        obstacles: Obstacles of the ``obstacles`` scenario (the ``free`` one has none).
    """

    index: int
    seed: int
    target: tuple[float, float]
    obstacles: tuple[Capsule, ...]


@dataclass(frozen=True)
class EpisodeResult:
    """How one solver did on one episode in one scenario.

    Attributes:
        solver: Solver name.
        scenario: ``"free"`` or ``"obstacles"``.
        episode: Episode index.
        seed: Episode seed.
        success: The tip settled on the target (the env terminated on reach) with no collision.
        final_error: |tip - target| at the episode's last step, from MuJoCo [link units].
        collided: A collision ended the episode (or happened, with collision termination off).
        collision_kind: ``"obstacle"``, ``"floor"``, ``"self"`` or ``""``.
        steps: Steps the episode ran.
        steps_to_reach: Step at which the tip settled on the target, ``None`` if it never did.
        ik_time: Wall time spent in the solver over the episode [s].
        solves: Solver calls over the episode.
        tip_path: Length of the tip's path [link units].
        status: Status of the solver's last result (``bezier_ik.Status`` value).
        out_of_range: Steps at which a setpoint lay outside the actuator range.
    """

    solver: str
    scenario: str
    episode: int
    seed: int
    success: bool
    final_error: float
    collided: bool
    collision_kind: str
    steps: int
    steps_to_reach: int | None
    ik_time: float
    solves: int
    tip_path: float
    status: str
    out_of_range: int


@dataclass(frozen=True)
class Summary:
    """One solver in one scenario, over all episodes.

    Attributes:
        solver: Solver name.
        scenario: Scenario name.
        episodes: Number of episodes.
        success_rate: Fraction of successful episodes.
        median_error: Median final reach error [link units].
        max_error: Largest final reach error [link units].
        collision_rate: Fraction of episodes with a collision.
        mean_steps_to_reach: Mean steps to reach over the successful episodes (nan if none).
        ik_time_per_solve: Mean solver wall time per call [s].
        mean_tip_path: Mean tip path length [link units].
    """

    solver: str
    scenario: str
    episodes: int
    success_rate: float
    median_error: float
    max_error: float
    collision_rate: float
    mean_steps_to_reach: float
    ik_time_per_solve: float
    mean_tip_path: float


@dataclass(frozen=True)
class Comparison:
    """The whole comparison: settings, machine, per-episode results, summaries, skips.

    Attributes:
        settings: Episodes, seed, obstacle slots, mode, step limit and env settings.
        machine: Platform, CPU, Python and library versions.
        results: Every (solver, scenario, episode) result.
        summaries: One per (solver, scenario) that ran.
        skipped: Solver name -> why it did not run.
        episodes: The drawn episodes (targets and obstacles).
    """

    settings: Mapping[str, Any]
    machine: Mapping[str, Any]
    results: tuple[EpisodeResult, ...]
    summaries: tuple[Summary, ...]
    skipped: Mapping[str, str] = field(default_factory=dict)
    episodes: tuple[Episode, ...] = ()


def _make_env(obstacles: int, max_steps: int, env_kwargs: Mapping[str, Any]) -> Any:
    return gymnasium.make(
        ENV_ID,
        max_episode_steps=max_steps,
        obstacle_slots=obstacles,
        **{"horizon": max_steps, **dict(env_kwargs)},  # the collision penalty covers the limit
    )


def draw_episodes(
    episodes: int,
    seed: int,
    obstacles: int = 3,
    env_kwargs: Mapping[str, Any] | None = None,
) -> list[Episode]:
    """Draw the episodes from the env's distribution (1..``obstacles`` obstacles each).

    Raises:
        ValueError: ``episodes`` < 1 or ``obstacles`` < 1.
    """
    if episodes < 1 or obstacles < 1:
        raise ValueError(
            f"episodes and obstacles: expected integers >= 1, got {episodes}, {obstacles}"
        )
    kwargs = {**dict(env_kwargs or {}), "obstacle_count": (1, obstacles)}
    env = _make_env(obstacles, 1, kwargs)
    try:
        drawn = []
        for i in range(episodes):
            _, info = env.reset(seed=seed + i)
            target = tuple(float(v) for v in info["target"])
            drawn.append(Episode(i, seed + i, target, tuple(info["obstacles"])))  # type: ignore[arg-type]
        return drawn
    finally:
        env.close()


def _run_episode(env: Any, policy: Any, episode: Episode, scenario: str) -> EpisodeResult:
    obstacles = episode.obstacles if scenario == "obstacles" else ()
    policy.reset()
    obs, info = env.reset(
        seed=episode.seed, options={"target": episode.target, "obstacles": obstacles}
    )
    tip = info["chain"][-1]
    path, steps, out_of_range = 0.0, 0, 0
    collided, kind, reached_at = False, "", None
    while True:
        obs, _, terminated, truncated, info = env.step(policy(obs, info))
        steps += 1
        new_tip = info["chain"][-1]
        path += math.hypot(*(new_tip - tip))
        tip = new_tip
        out_of_range += info["out_of_range"] > 0
        if info["collided"] and not collided:
            collided, kind = True, info["collision_kind"]
        if info["settled"] and reached_at is None:
            reached_at = steps
        if terminated or truncated:
            break
    result = policy.result
    return EpisodeResult(
        solver=policy.name,
        scenario=scenario,
        episode=episode.index,
        seed=episode.seed,
        success=bool(terminated and info["settled"] and not collided),
        final_error=float(info["distance"]),
        collided=collided,
        collision_kind=kind,
        steps=steps,
        steps_to_reach=reached_at,
        ik_time=policy.ik_time,
        solves=policy.solves,
        tip_path=path,
        status=result.status.value if result is not None else "",
        out_of_range=int(out_of_range),
    )


def _summarise(results: Sequence[EpisodeResult]) -> Summary:
    errors = [r.final_error for r in results]
    reach = [r.steps_to_reach for r in results if r.success and r.steps_to_reach is not None]
    solves = sum(r.solves for r in results)
    return Summary(
        solver=results[0].solver,
        scenario=results[0].scenario,
        episodes=len(results),
        success_rate=sum(r.success for r in results) / len(results),
        median_error=float(statistics.median(errors)),
        max_error=float(max(errors)),
        collision_rate=sum(r.collided for r in results) / len(results),
        mean_steps_to_reach=float(statistics.fmean(reach)) if reach else math.nan,
        ik_time_per_solve=sum(r.ik_time for r in results) / solves if solves else math.nan,
        mean_tip_path=float(statistics.fmean(r.tip_path for r in results)),
    )


def _unavailable(name: str) -> str:
    """Why a solver outside ``bezier_ik.SOLVERS`` cannot run here ("" when it can)."""
    if name in EXTERNAL:
        solver, why = find(name)
        return "" if solver is not None else why
    return f"not in bezier_ik.SOLVERS nor external (available: {', '.join(solver_names())})"


def machine_info() -> dict[str, Any]:
    """Platform, CPU model and count, Python, numpy, MuJoCo and gymnasium versions."""
    return _machine_info(mujoco=mujoco.__version__, gymnasium=gymnasium.__version__)


def run_comparison(
    solvers: Iterable[str],
    *,
    episodes: int = 20,
    seed: int = 0,
    obstacles: int = 3,
    mode: str = "once",
    max_steps: int = 200,
    env_kwargs: Mapping[str, Any] | None = None,
    progress: bool = True,
) -> Comparison:
    """Run every solver on the same seeded episodes, with and without obstacles.

    Args:
        solvers: Names from ``bezier_ik.SOLVERS`` or :data:`sim.external.EXTERNAL` (mink and ikpy,
            with the arm model's joint ranges); unknown or uninstalled ones are skipped, with the
            reason.
        episodes: Episodes per scenario.
        seed: Seed of episode 0 (episode ``i`` uses ``seed + i``).
        obstacles: Obstacle slots K; each ``obstacles`` episode has 1..K obstacles.
        mode: :class:`sim.gym.policy.SolverPolicy` mode, one of ``MODES``.
        max_steps: Step limit per episode (``TimeLimit``).
        env_kwargs: Extra :class:`sim.gym.env.PlanarArmReachEnv` arguments.
        progress: Show a tqdm progress bar on stderr.

    Returns:
        The :class:`Comparison`.

    Raises:
        ValueError: Bad ``episodes``, ``obstacles``, ``max_steps`` or ``mode``.
    """
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {', '.join(MODES)}, got {mode!r}")
    if max_steps < 1:
        raise ValueError(f"max_steps: expected an integer >= 1, got {max_steps}")
    names = list(dict.fromkeys(solvers))
    skipped = {name: _unavailable(name) for name in names if name not in SOLVERS}
    skipped = {name: why for name, why in skipped.items() if why}
    runnable = [name for name in names if name not in skipped]
    env_kwargs = dict(env_kwargs or {})
    drawn = draw_episodes(episodes, seed, obstacles, env_kwargs)
    env = _make_env(obstacles, max_steps, env_kwargs)
    results: list[EpisodeResult] = []
    total = len(runnable) * len(SCENARIOS) * len(drawn)
    try:
        with tqdm(total=total, desc="compare", unit="ep", disable=not progress) as bar:
            for name in runnable:
                policy = SolverPolicy(name, mode, env=env)
                done: list[EpisodeResult] = []
                try:
                    for scenario in SCENARIOS:
                        for episode in drawn:
                            bar.set_postfix_str(f"{name} {scenario}")
                            done.append(_run_episode(env, policy, episode, scenario))
                            bar.update()
                except Exception as exc:
                    # One solver's crash must not cost the others their comparison; its partial
                    # results are dropped (they would bias its rates) and the error is reported.
                    skipped[name] = (
                        f"failed in {scenario} episode {episode.index} (seed {episode.seed}): "
                        f"{type(exc).__name__}: {exc}"
                    )
                    bar.update(len(SCENARIOS) * len(drawn) - len(done))
                    continue
                results.extend(done)
        unwrapped = env.unwrapped
        settings = {
            "episodes": episodes,
            "seed": seed,
            "obstacle_slots": obstacles,
            "mode": mode,
            "max_steps": max_steps,
            "dt": unwrapped.dt,
            "frame_skip": unwrapped.frame_skip,
            "reach_tolerance": unwrapped.reach_tolerance,
            "env_kwargs": jsonable(env_kwargs),
            "solvers": names,
        }
    finally:
        env.close()
    groups: dict[tuple[str, str], list[EpisodeResult]] = {}
    for r in results:
        groups.setdefault((r.solver, r.scenario), []).append(r)
    summaries = tuple(_summarise(group) for group in groups.values())
    return Comparison(settings, machine_info(), tuple(results), summaries, skipped, tuple(drawn))
