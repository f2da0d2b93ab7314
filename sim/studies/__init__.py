"""Studies measure and return data; they write nothing (that is :mod:`sim.reports`' job).

Modules: ``bench`` (every solver on the seeded kinematic sets of :mod:`sim.problems`, no
physics), ``compare`` (every solver on the same seeded gymnasium episodes, in physics) and
``paper`` (the paper's experiments: Fig. 8, Fig. 10, the 100 tests, Table 1).

It may import :mod:`sim.gym`, :mod:`sim.pipeline`, :mod:`sim.problems`, :mod:`bezier_ik`,
``sim.reports.common`` (machine description, JSON conversion) and the libraries; only
``sim.reports`` and ``sim.commands`` import it.
"""
