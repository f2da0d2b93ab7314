"""Functions for the process-pool tests, in a module that imports nothing heavy.

Spawned workers import the module of the function they run; this one keeps their start fast.
"""

import os
import signal
import time
from pathlib import Path


def square(x):
    return x * x


def fail_on_three(x):
    if x == 3:
        raise ValueError("three is bad")
    return x


def die_on(x, victims, marker_dir=None, delay=0.0):
    """Kill this worker process (as the OOM killer would) for the victims.

    With ``marker_dir``, a victim dies only the first time (its marker file says it died). The
    other items take ``delay`` seconds, so that they are in flight when a victim dies.
    """
    if x in victims:
        marker = None if marker_dir is None else Path(marker_dir) / f"died-{x}"
        if marker is None or not marker.exists():
            if marker is not None:
                marker.touch()
            os.kill(os.getpid(), signal.SIGKILL)
    else:
        time.sleep(delay)
    return x


def nap_after_marking(x, marker_dir, seconds):
    """Mark that item ``x`` started (a file ``started-x`` in ``marker_dir``), then sleep."""
    (Path(marker_dir) / f"started-{x}").touch()
    time.sleep(seconds)
    return x


def trial_or_death(trial, trajectory=False, victim=""):
    """A sweep's task that kills its worker on the trial ``victim`` (every time)."""
    if trial.id == victim:
        os.kill(os.getpid(), signal.SIGKILL)
    from sim.sweeps.task import run_task

    return run_task(trial, trajectory)
