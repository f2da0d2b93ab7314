#!/usr/bin/env python3
"""Peak memory of batch solving: each case in a fresh process, peak RSS against its baseline.

Cases (the paper's arm, targets uniform over its reachable disc, float64):
  baseline-*      numpy and bezier_ik imported, the targets built: what the next cases start
                  from (N targets for the stream, --whole for the others);
  stream          solve_batch_chunks over all N targets: the whole batch validated, then the
                  first --chunks chunks solved and dropped (each later chunk costs the same);
  solve_batch     solve_batch on --whole rows, the result held (186 bytes a row);
  fabrik_batch    the numpy batch FABRIK on --whole rows, the result held (138 bytes a row).

Prints one line per case: peak RSS [MB], peak over the baseline [MB], rows solved, seconds,
and the result's own arrays [MB]. Linux (ru_maxrss in kB). Usage:

    .venv/bin/python scripts/bench_batch_memory.py [--rows 10000000] [--chunk 16384]
        [--chunks 4] [--whole 100000]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

_CASE = r"""
import json, resource, sys, time
import numpy as np
import bezier_ik
from bezier_ik.batch import result_bytes
from sim.problems import annulus_points, stream
case, rows, chunk, chunks, whole = sys.argv[1], *map(int, sys.argv[2:6])
n = rows if case in ("baseline-stream", "stream") else whole
# bench_batch.batch_targets(0, n), drawn in blocks so that no temporaries raise the peak.
targets, rng = np.empty((n, 2)), stream(0, "batch")
for start in range(0, n, 65536):
    stop = min(n, start + 65536)
    targets[start:stop] = annulus_points(rng, stop - start, 0.0, 5.0)
joints = bezier_ik.scenes.PAPER_JOINTS
began = time.perf_counter()
solved, held = 0, 0
if case == "stream":
    for k, part in enumerate(bezier_ik.solve_batch_chunks(joints, targets, chunk_size=chunk)):
        solved += len(part)
        if k + 1 == chunks:
            break
elif case in ("solve_batch", "fabrik_batch"):
    result = getattr(bezier_ik, case)(joints, targets)
    solved, held = len(result), sum(a.nbytes for a in result.arrays().values())
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"case": case, "peak_mb": peak, "rows": len(targets), "solved": solved,
                  "seconds": time.perf_counter() - began, "result_mb": held / 2**20}))
"""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=10_000_000, help="streamed batch size")
    parser.add_argument("--chunk", type=int, default=16_384, help="rows per streamed chunk")
    parser.add_argument("--chunks", type=int, default=4, help="chunks solved when streaming")
    parser.add_argument("--whole", type=int, default=100_000, help="rows of the held results")
    args = parser.parse_args()
    numbers = [str(v) for v in (args.rows, args.chunk, args.chunks, args.whole)]
    baseline = 0.0
    cases = ("baseline-stream", "stream", "baseline-whole", "solve_batch", "fabrik_batch")
    for case in cases:
        done = subprocess.run(
            [sys.executable, "-c", _CASE, case, *numbers],
            check=True,
            capture_output=True,
            text=True,
        )
        row = json.loads(done.stdout)
        if case.startswith("baseline"):
            baseline = row["peak_mb"]
        print(
            f"{case:15s} targets {row['rows']:>10,d}  solved {row['solved']:>7,d}  "
            f"peak {row['peak_mb']:7.1f} MB  over baseline {row['peak_mb'] - baseline:6.1f} MB  "
            f"result {row['result_mb']:6.1f} MB  {row['seconds']:6.2f} s",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
