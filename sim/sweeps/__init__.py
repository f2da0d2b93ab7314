"""Sweeps of reach trials at scale: described once, streamed, resumable, local or on Ray.

- :mod:`~sim.sweeps.spec`: :class:`Sweep` (solvers x problem sets x motions x options, seeded;
  from TOML or the command line) and its :class:`Trial` list, each with a stable id.
- :mod:`~sim.sweeps.rows`: a trial's row (what the stream and the report hold), its units.
- :mod:`~sim.sweeps.stream`: the JSON-lines stream: appended and flushed per trial, read back
  whole after any crash (a torn last line is dropped), sorted without holding it in memory.
- :mod:`~sim.sweeps.task`: one trial in a worker; a trial that raises is a failed row.
- :mod:`~sim.sweeps.ray_pool`: the same trials as Ray tasks (extra ``bezier-ik[ray]``).
- :mod:`~sim.sweeps.engine`: :func:`run_sweep`: resume, progress, streaming, early stop.

Layer: above :mod:`sim.pipeline` and :mod:`sim.problems`, beside :mod:`sim.studies`; the
trials report (:mod:`sim.reports.trials`) reads its rows.
"""
