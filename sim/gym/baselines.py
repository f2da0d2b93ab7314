"""Scripted policies that bound what a learner should do, and a rollout that scores a policy.

:class:`HoldStill` keeps the start pose (the return of doing nothing); :class:`CrashIntoFloor`
drives the base joint to a limit, swinging the arm into the floor (the return of crashing on
purpose). ``scripts/bench_env.py --returns`` and the tests compare them with
``SolverPolicy("bezier", "plan")``: the reward is designed so that crash < hold still < plan.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..pipeline.setpoints import joint_angles

__all__ = ["CrashIntoFloor", "HoldStill", "Rollout", "rollout", "rollouts"]

Policy = Callable[[np.ndarray, Mapping[str, Any]], npt.ArrayLike]
"""``policy(obs, info) -> action``; an optional ``reset()`` is called at every episode start."""


class HoldStill:
    """Hold the pose the episode started in: setpoints = the start's joint angles."""

    def __init__(self) -> None:
        self._pose: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the pose: the next call reads it again."""
        self._pose = None

    def __call__(self, obs: npt.ArrayLike, info: Mapping[str, Any]) -> np.ndarray:
        """The start pose's joint angles [rad] (from ``info["chain"]`` at the first call)."""
        del obs
        if self._pose is None:
            self._pose = joint_angles(info["chain"]).astype(np.float32)
        return self._pose.copy()


class CrashIntoFloor:
    """Drive the base joint to its upper limit (the arm swings down to the floor), others 0.

    Args:
        high: Upper ends of the action box (n,) [rad] (``env.action_space.high``).
    """

    def __init__(self, high: npt.ArrayLike) -> None:
        self._action = np.zeros_like(np.asarray(high, dtype=np.float32))
        self._action[0] = np.asarray(high, dtype=np.float32)[0]

    def __call__(self, obs: npt.ArrayLike, info: Mapping[str, Any]) -> np.ndarray:
        """The same setpoints at every step [rad]."""
        del obs, info
        return self._action.copy()


@dataclass(frozen=True)
class Rollout:
    """One scored episode.

    Attributes:
        seed: Reset seed.
        episode_return: Sum of rewards [reward].
        steps: Env steps taken.
        collided: A collision happened.
        settled: The episode ended on the target, settled.
    """

    seed: int
    episode_return: float
    steps: int
    collided: bool
    settled: bool


def rollout(
    env: Any, policy: Policy, seed: int, options: Mapping[str, Any] | None = None
) -> Rollout:
    """Run one episode of ``env`` (with its ``TimeLimit``) under ``policy`` and score it."""
    if hasattr(policy, "reset"):
        policy.reset()
    obs, info = env.reset(seed=seed, options=None if options is None else dict(options))
    total, steps, collided = 0.0, 0, False
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        total += float(reward)
        steps += 1
        collided = collided or bool(info["collided"])
        if terminated or truncated:
            return Rollout(seed, total, steps, collided, bool(terminated and info["settled"]))


def rollouts(env: Any, policy: Policy, seeds: Sequence[int]) -> list[Rollout]:
    """:func:`rollout` for every seed, in order."""
    return [rollout(env, policy, seed) for seed in seeds]
