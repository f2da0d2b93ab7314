"""Vector envs of ``BezierIK/PlanarArmReach-v0``, with worker processes *spawned*, not forked.

A forked worker inherits the parent's OpenGL state: once the parent has rendered (an EGL or
OSMesa context exists), async workers started with ``fork`` (Linux's default) can deadlock on
their first render or reset. Spawned workers start a fresh interpreter, import ``sim`` (which
registers the env and picks the GL backend) and build their own model, so they work whatever
the parent did. :func:`make_vec` defaults to ``spawn``; with gymnasium directly::

    gymnasium.make_vec(sim.ENV_ID, num_envs=4, vectorization_mode="async",
                       vector_kwargs={"context": "spawn"})
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import gymnasium

from . import ENV_ID

__all__ = ["VECTOR_CONTEXT", "make_vec"]

VECTOR_CONTEXT = "spawn"
"""Start method of async vector workers (see the module doc for why not ``fork``)."""


def make_vec(
    num_envs: int = 2,
    vectorization_mode: str = "async",
    *,
    context: str = VECTOR_CONTEXT,
    vector_kwargs: Mapping[str, Any] | None = None,
    wrappers: Sequence[Callable[[gymnasium.Env], gymnasium.Wrapper]] | None = None,
    **env_kwargs: Any,
) -> gymnasium.vector.VectorEnv:
    """``num_envs`` copies of the env in one vector env, async workers spawned by default.

    Args:
        num_envs: Number of sub-environments, >= 1.
        vectorization_mode: ``"async"`` (one process each) or ``"sync"`` (in this process).
        context: Start method of async workers (``"spawn"``, ``"forkserver"`` or ``"fork"``).
        vector_kwargs: Further arguments of the vector env (``context`` is added for async).
        wrappers: Wrappers applied to each sub-environment.
        **env_kwargs: Arguments of :class:`sim.gym.env.PlanarArmReachEnv` (and
            ``max_episode_steps``).

    Returns:
        A gymnasium ``VectorEnv``.

    Raises:
        ValueError: ``num_envs`` < 1, or an unknown mode.
    """
    if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
        raise ValueError(f"num_envs: expected an integer >= 1, got {num_envs!r}")
    if vectorization_mode not in ("async", "sync"):
        raise ValueError(
            f"vectorization_mode: expected 'async' or 'sync', got {vectorization_mode!r}"
        )
    options = dict(vector_kwargs or {})
    if vectorization_mode == "async":
        options.setdefault("context", context)
    return gymnasium.make_vec(
        ENV_ID,
        num_envs=num_envs,
        vectorization_mode=vectorization_mode,
        vector_kwargs=options,
        wrappers=wrappers,
        **env_kwargs,
    )
