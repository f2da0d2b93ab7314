"""Run a sweep: stream each finished trial, resume an interrupted one, stop when all fail.

:func:`run_sweep` hands the trials not yet in the stream to a pool (the local
:class:`~sim.pipeline.runner.ProcessPool` or :class:`~sim.sweeps.ray_pool.RayPool`), appends
each row to ``trials.jsonl`` the moment it comes back (and its trajectory to
``trajectories.jsonl`` when asked), and keeps nothing else of it: memory does not grow with
the number of trials. With ``resume``, the rows already in the stream are the trials done:
only the others run, and they are appended (a torn last line is cut first). A trial that
raised or whose worker died twice is an ``error`` row; when the first
:data:`EARLY_STOP` trials of a sweep all end so, the sweep stops with one line.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from tqdm import tqdm

from ..pipeline.runner import DIED
from .rows import ERROR, error_row
from .spec import SweepError, Trial
from .stream import (
    STREAM,
    TRAJECTORIES,
    StreamWriter,
    keep_only,
    read_rows,
    repair,
    write_manifest,
)
from .task import describe_error, run_task

__all__ = ["EARLY_STOP", "Pool", "SweepInterrupted", "SweepRun", "run_sweep"]

EARLY_STOP = 5
"""A sweep stops when this many trials (or all, if fewer) have finished and every one failed."""


class Pool(Protocol):
    """What runs the trials: ``imap(fn, items, *args)`` yields ``(index, kind, value)``."""

    def imap(self, fn: Callable[..., Any], items: Sequence[Any], *args: Any) -> Any:
        """Run ``fn(item, *args)`` over ``items``, yielding results as they finish."""


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep; ``str()`` is one line: what finished, and where it is."""


@dataclass
class SweepRun:
    """What a run of a sweep did.

    Attributes:
        stream: The stream file.
        total: Trials in the sweep.
        done_before: Trials already in the stream when the run started (``resume``).
        finished: Trials this run finished (rows written).
        errors: Of those, the failed ones (outcome ``"error"``).
        stopped: The line saying that every trial failed (and the run stopped early, when it
            did), or ``""``.
    """

    stream: Path
    total: int
    done_before: int = 0
    finished: int = 0
    errors: int = 0
    stopped: str = ""

    @property
    def done(self) -> int:
        """Trials in the stream now."""
        return self.done_before + self.finished


def _done(stream: Path, trials: Sequence[Trial]) -> tuple[set[str], int]:
    """Ids already in the stream, and how many of their rows are not errors."""
    repair(stream)
    ids: set[str] = set()
    ok = 0
    for row in read_rows(stream):
        ids.add(str(row["id"]))
        ok += row.get("outcome") != ERROR
    foreign = ids - {t.id for t in trials}
    if foreign:
        raise SweepError(
            f"--resume: {stream} holds {len(foreign)} trials that are not in this sweep (was it "
            "started with other options?); resume with the same options, or choose another --out"
        )
    return ids, ok


def run_sweep(
    trials: Sequence[Trial],
    out_dir: str | Path,
    pool: Pool,
    *,
    sweep: Mapping[str, Any] | None = None,
    resume: bool = False,
    trajectories: bool = False,
    progress: bool = True,
    task: Callable[..., dict[str, Any]] = run_task,
) -> SweepRun:
    """Run the trials of a sweep into ``out_dir/trials.jsonl``.

    Args:
        trials: The sweep's trials (:meth:`sim.sweeps.spec.Sweep.trials`).
        out_dir: Output folder, created if missing.
        pool: Runs the trials (``ProcessPool`` or ``RayPool``).
        sweep: The sweep's factors, for ``sweep.json``.
        resume: Keep the stream's rows and run only the trials it lacks; else start it anew.
        trajectories: Also stream each trial's recorded trajectory.
        progress: Show a progress bar on stderr.
        task: The function a worker runs per trial (tests swap it).

    Returns:
        What the run did.

    Raises:
        SweepError: ``resume`` with a stream that holds trials of another sweep.
        SweepInterrupted: Ctrl-C; the finished trials are in the stream.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    stream = out / STREAM
    done, ok_before = _done(stream, trials) if resume and stream.exists() else (set(), 0)
    todo = [t for t in trials if t.id not in done]
    write_manifest(out, sweep or {}, [t.id for t in trials])
    run = SweepRun(stream, len(trials), done_before=len(done))
    if resume:
        keep_only(out / TRAJECTORIES, done)  # a trial without its row runs again
    elif not trajectories:
        (out / TRAJECTORIES).unlink(missing_ok=True)  # an earlier run's, not this one's
    paths = StreamWriter(out / TRAJECTORIES, fresh=not resume) if trajectories else None
    bar = tqdm(total=len(trials), initial=len(done), desc="trials", unit="trial",
               disable=not progress)  # fmt: skip
    try:
        with StreamWriter(stream, fresh=not resume) as rows:
            for k, kind, value in pool.imap(task, todo, trajectories):
                row = _row(todo[k], kind, value)
                # The trajectory first: a trial whose row is in the stream has its trajectory.
                if paths is not None and kind == "ok" and value["trajectory"] is not None:
                    paths.write(value["trajectory"])
                rows.write(row)
                run.finished += 1
                run.errors += row["outcome"] == ERROR
                bar.update()
                if ok_before == 0 and run.errors == run.finished:
                    if run.finished == len(todo):
                        n, error = run.finished, row["error"]
                        run.stopped = f"every one of the {n} trials failed ({error})"
                    elif run.finished >= EARLY_STOP:
                        run.stopped = (
                            f"stopped: the first {run.finished} trials all failed "
                            f"({row['error']}); nothing else was run"
                        )
                        break
    except KeyboardInterrupt:
        raise SweepInterrupted(
            f"interrupted: {run.done} of {run.total} trials finished, in {stream} "
            "(--resume runs the rest)"
        ) from None
    finally:
        bar.close()
        if paths is not None:
            paths.close()
    return run


def _row(trial: Trial, kind: str, value: Any) -> dict[str, Any]:
    if kind == "ok":
        return value["row"]
    if kind == DIED:
        return error_row(trial, f"WorkerDied: {value} (killed, or out of memory?)")
    return error_row(trial, describe_error(value))
