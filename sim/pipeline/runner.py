"""Many trials at once: :func:`run_trials` spreads trial specs over worker processes."""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
from collections.abc import Mapping, Sequence
from typing import Any

from tqdm import tqdm

from .result import TrialResult
from .trial import run_trial

__all__ = ["run_spec", "run_trials"]


def run_spec(spec: Mapping[str, Any]) -> TrialResult:
    """Run one trial from a spec: ``target`` plus keywords of :func:`run_trial`."""
    options = dict(spec)
    target = options.pop("target")
    return run_trial(target, **options)


def _ignore_sigint() -> None:
    """Worker start-up: Ctrl-C is the parent's to handle (it stops the pool and reports)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _start_pool(context: Any, workers: int) -> Any:
    """A pool whose workers ignore Ctrl-C from their first instruction on.

    SIGINT is ignored in this process while the workers start, so that they inherit SIG_IGN
    and a Ctrl-C during their imports (before the initializer runs) prints nothing there.
    """
    if threading.current_thread() is not threading.main_thread():
        return context.Pool(workers, initializer=_ignore_sigint)
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        return context.Pool(workers, initializer=_ignore_sigint)
    finally:
        signal.signal(signal.SIGINT, previous)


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
    """
    items = [dict(spec) for spec in specs]
    for k, spec in enumerate(items):
        if "target" not in spec:
            raise ValueError(f"specs[{k}]: expected a mapping with a 'target', got {spec!r}")
    if processes is not None and (isinstance(processes, bool) or processes < 1):
        raise ValueError(f"processes: expected an integer >= 1, got {processes!r}")
    workers = min(len(items), processes or os.cpu_count() or 1)
    with tqdm(total=len(items), desc="trials", unit="trial", disable=not progress) as bar:
        if workers <= 1:
            results = []
            for spec in items:
                results.append(run_spec(spec))
                bar.update()
            return results
        # "spawn": a forked child would inherit MuJoCo and OpenGL state from the parent.
        context = multiprocessing.get_context("spawn")
        with _start_pool(context, workers) as pool:
            results = []
            chunk = max(1, len(items) // (4 * workers))
            for result in pool.imap(run_spec, items, chunksize=chunk):
                results.append(result)
                bar.update()
            return results
