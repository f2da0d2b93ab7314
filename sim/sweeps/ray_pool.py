"""The same trials as Ray tasks: a local Ray instance by default, a cluster by address.

:class:`RayPool` has the interface of :class:`sim.pipeline.runner.ProcessPool`: ``imap(fn,
items, *args)`` yields ``(index, kind, value)`` as tasks finish (``ray.wait``), with a few
tasks in flight per CPU of the cluster. Ray retries a task whose worker died
(``max_retries=1``); a task that dies again is yielded as :data:`~sim.pipeline.runner.DIED`.
Every node of a cluster needs the same ``bezier-ik`` installed (``pip install
bezier-ik[ray]``), since tasks call :func:`sim.sweeps.task.run_task` by name.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ..pipeline.runner import DIED, WAKE_INTERVAL

__all__ = ["RayPool", "RayUnavailable"]


class RayUnavailable(RuntimeError):
    """Ray is not installed, or no cluster answers at the address."""


def _ray() -> Any:
    try:
        import ray  # noqa: PLC0415 (an extra: bezier-ik[ray])
    except ImportError as exc:
        raise RayUnavailable(
            "--executor ray needs Ray: pip install 'bezier-ik[ray]' (or pip install ray)"
        ) from exc
    return ray


class RayPool:
    """Ray tasks over many items.

    Args:
        address: A running cluster's address (``ray start --head`` prints it; ``"auto"``
            finds the local one); ``None`` starts a local instance for this run.
        processes: CPUs of the local instance (default: all); ignored with an address.

    Raises:
        RayUnavailable: Ray is missing or the cluster cannot be reached.
    """

    def __init__(self, address: str | None = None, processes: int | None = None) -> None:
        self.ray = _ray()
        self._started = False
        if not self.ray.is_initialized():
            kwargs: dict[str, Any] = {"include_dashboard": False, "logging_level": logging.ERROR}
            if address is None:
                kwargs["num_cpus"] = processes
            try:
                self.ray.init(address=address, **kwargs)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                raise RayUnavailable(f"--address {address}: no Ray cluster there ({exc})") from exc
            self._started = True
        self.cpus = max(1, int(self.ray.cluster_resources().get("CPU", 1)))

    def close(self) -> None:
        """Shut down the Ray instance this pool started (a cluster's own instance stays)."""
        if self._started and self.ray.is_initialized():
            self.ray.shutdown()
        self._started = False

    def __enter__(self) -> RayPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def imap(
        self, fn: Callable[..., Any], items: Sequence[Any], *args: Any
    ) -> Iterator[tuple[int, str, Any]]:
        """Run ``fn(item, *args)`` for every item as Ray tasks; results as they finish."""
        ray = self.ray
        task = ray.remote(max_retries=1, retry_exceptions=False)(fn)
        pending = iter(range(len(items)))
        running: dict[Any, int] = {}
        limit = 2 * self.cpus
        try:
            while True:
                while len(running) < limit and (k := next(pending, -1)) >= 0:
                    running[task.remote(items[k], *args)] = k
                if not running:
                    return
                done: list[Any] = []
                while not done:  # woken now and then, so that Ctrl-C is always handled
                    done, _ = ray.wait(list(running), num_returns=1, timeout=WAKE_INTERVAL)
                for ref in done:
                    k = running.pop(ref)
                    try:
                        yield k, "ok", ray.get(ref)
                    except (ray.exceptions.WorkerCrashedError, ray.exceptions.NodeDiedError):
                        yield k, DIED, "its Ray worker died twice"
                    except ray.exceptions.RayTaskError as exc:
                        yield k, "raised", exc.as_instanceof_cause()
        finally:
            for ref in running:
                ray.cancel(ref, force=True)
