"""Many trials at once: a process pool that survives dying workers, and :func:`run_trials`.

:class:`ProcessPool` runs a function over items in worker processes
(:class:`concurrent.futures.ProcessPoolExecutor`, "spawn" context: a forked child would inherit
MuJoCo and OpenGL state) and yields each result as it finishes, keeping only a few items in
flight. A worker that dies (killed, out of memory) breaks the whole executor, failing every
item in flight, and which one killed it is not known: those items are retried one at a time
in a fresh pool. One that kills its worker again, alone, is reported as died; the others go
on. (So two items that each kill a worker once, in flight together, are both reported as died:
the second one's own death comes on its retry.)
Workers ignore SIGINT: on Ctrl-C only the parent stops; it cancels what has not started and
terminates the workers of what still runs.
"""

from __future__ import annotations

import functools
import multiprocessing
import os
import signal
import threading
from collections import deque
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from tqdm import tqdm

from .result import TrialResult
from .trial import run_trial

__all__ = ["DIED", "WAKE_INTERVAL", "ProcessPool", "run_spec", "run_trials"]

DIED = "died"
"""What :meth:`ProcessPool.imap` yields for an item whose worker died on it twice."""


def run_spec(spec: Mapping[str, Any]) -> TrialResult:
    """Run one trial from a spec: ``target`` plus keywords of :func:`run_trial`."""
    options = dict(spec)
    target = options.pop("target")
    return run_trial(target, **options)


WAKE_INTERVAL = 0.2
"""How often the parent wakes while it waits for results [s]. The kernel may deliver Ctrl-C to
any of the parent's threads (the executor's, tqdm's); a main thread blocked in a lock without
a timeout would then never run Python's handler, and Ctrl-C would hang the run (seen here
under load: SIGINT sent, the parent still waiting 20 minutes later)."""

# A worker ignores SIGINT (Ctrl-C reaches the whole process group): only the parent stops.
# A partial of a builtin, so that a worker imports nothing to run it.
_IGNORE_SIGINT = functools.partial(signal.signal, signal.SIGINT, signal.SIG_IGN)


class ProcessPool:
    """Worker processes that run one function over many items, results as they finish.

    Args:
        processes: Worker processes, >= 1 (1: run in this process, no pool).
        retries: Runs of an item after its worker died, each alone in a fresh pool.
    """

    def __init__(self, processes: int, retries: int = 1) -> None:
        self.processes = processes
        self.retries = retries
        self._pool: ProcessPoolExecutor | None = None
        self._running: dict[Future[Any], int] = {}

    def _start(self) -> ProcessPoolExecutor:
        # Under "spawn" a worker process is started at a submit that finds none idle: submit
        # one trivial task per worker at once, with SIGINT ignored here for those few
        # milliseconds. A started process keeps an ignored signal ignored (and Python leaves
        # it so), so a Ctrl-C during a worker's imports, before its initializer, prints
        # nothing there; the parent handles Ctrl-C again as soon as the processes exist (one
        # pressed within those milliseconds, 3-30 ms here, is lost, not deferred).
        main = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
        try:
            self._pool = ProcessPoolExecutor(
                self.processes,
                mp_context=multiprocessing.get_context("spawn"),
                initializer=_IGNORE_SIGINT,
            )
            for _ in range(self.processes):
                self._pool.submit(int)
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)
        return self._pool

    def close(self) -> None:
        """Stop the workers and wait for them: cancel what has not started, end what runs.

        Items still running (after Ctrl-C, or when the caller stops early) end with their
        workers, terminated: nobody reads their results, and a long trial would hold up the
        exit. Waiting for the executor's thread before returning keeps its shutdown from
        racing the interpreter's exit (CPython 3.11's ``_python_exit`` may write to that
        thread's closed wakeup pipe, an ignored ``OSError`` traceback at exit, seen here after
        a Ctrl-C under load).
        """
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if any(not future.done() for future in self._running):
            terminate = getattr(pool, "terminate_workers", None)  # Python >= 3.14
            if terminate is not None:
                terminate()
            else:
                for process in list((getattr(pool, "_processes", None) or {}).values()):
                    process.terminate()
        pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> ProcessPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def imap(
        self, fn: Callable[..., Any], items: Sequence[Any], *args: Any
    ) -> Iterator[tuple[int, str, Any]]:
        """Run ``fn(item, *args)`` for every item.

        Yields:
            ``(index, "ok", value)``, ``(index, "raised", exception)`` or ``(index, DIED,
            message)`` for each item, in the order they finish.
        """
        if self.processes <= 1:
            for k, item in enumerate(items):
                try:
                    yield k, "ok", fn(item, *args)
                except Exception as exc:  # the caller decides what a raising item means
                    yield k, "raised", exc
            return
        pending = deque(range(len(items)))
        suspects: deque[int] = deque()
        deaths = [0] * len(items)
        running: dict[Future[Any], int] = {}
        self._running = running  # what close() finds still running
        pool = self._start()
        while pending or suspects or running:
            # After a death, the suspects run alone: a second death is then theirs alone.
            limit = 1 if suspects else 2 * self.processes
            queue = suspects if suspects else pending
            while queue and len(running) < limit:
                k = queue.popleft()
                running[pool.submit(fn, items[k], *args)] = k
            done: set[Future[Any]] = set()
            while not done:  # woken now and then, so that Ctrl-C is always handled
                done, _ = wait(running, timeout=WAKE_INTERVAL, return_when=FIRST_COMPLETED)
            broken = False
            for future in done:
                k = running.pop(future)
                try:
                    yield k, "ok", future.result()
                except BrokenProcessPool:
                    broken = True
                    running[future] = k  # counted with the others below
                except Exception as exc:
                    yield k, "raised", exc
            if broken:
                lost = sorted(running.values())
                running.clear()
                self.close()
                pool = self._start()
                for k in lost:
                    deaths[k] += 1
                    if deaths[k] > self.retries:
                        yield k, DIED, f"its worker process died {deaths[k]} times"
                    else:
                        suspects.append(k)


def run_trials(
    specs: Sequence[Mapping[str, Any]],
    *,
    processes: int | None = None,
    progress: bool = True,
) -> list[TrialResult]:
    """Run many trials, across processes, with a progress bar.

    Args:
        specs: One mapping per trial: ``target`` plus any keyword of :func:`run_trial`
            (solver names, not callables, when ``processes`` > 1: they cross processes).
        processes: Worker processes ("spawn" context); default: one per CPU, at most one per
            trial. 1 runs in this process.
        progress: Show a tqdm progress bar on stderr.

    Returns:
        The results, in the order of ``specs``.

    Raises:
        ValueError: A spec without ``target``, or ``processes`` < 1.
        RuntimeError: A trial's worker process died, also on its retry.
        Exception: The first exception a trial raised (for example
            ``bezier_ik.BezierIKError`` for a bad option); the other workers are stopped.
    """
    items = [dict(spec) for spec in specs]
    for k, spec in enumerate(items):
        if "target" not in spec:
            raise ValueError(f"specs[{k}]: expected a mapping with a 'target', got {spec!r}")
    if processes is not None and (isinstance(processes, bool) or processes < 1):
        raise ValueError(f"processes: expected an integer >= 1, got {processes!r}")
    workers = min(len(items), processes or os.cpu_count() or 1)
    results: list[TrialResult | None] = [None] * len(items)
    with (
        tqdm(total=len(items), desc="trials", unit="trial", disable=not progress) as bar,
        ProcessPool(workers) as pool,
    ):
        for k, kind, value in pool.imap(run_spec, items):
            if kind == "raised":
                raise value
            if kind == DIED:
                raise RuntimeError(f"specs[{k}]: {value} (killed, or out of memory?)")
            results[k] = value
            bar.update()
    return results  # type: ignore[return-value]
