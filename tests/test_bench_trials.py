"""scripts/bench_trials.py: the trial benchmark runs headless and reports what it simulated."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "bench_trials.py"


def test_the_trial_bench_runs_without_a_display_warning_and_counts_the_steps_it_simulated():
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}  # as a user starts it
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--repeats", "1"],
        capture_output=True, text=True, timeout=120, env=env, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "Warning" not in done.stderr, done.stderr  # sim chose the GL backend before mujoco
    counted = int(re.search(r"\((\d+) physics steps\)", done.stdout).group(1))
    simulated, ratio = re.search(
        r"physics steps simulated per trial: (\d+) \(([\d.]+) x", done.stdout
    ).groups()
    assert int(simulated) >= counted > 0  # a trial never ends past what was simulated
    assert abs(float(ratio) - int(simulated) / counted) < 0.01
    assert re.search(r"ratio: trial RTF / bare RTF \(paper scene\) = [\d.]+ CPU", done.stdout)
