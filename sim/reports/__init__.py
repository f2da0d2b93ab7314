"""Report writers: they only write. Every report has one form, ``write(data, out_dir) -> Path``.

Modules: ``common`` (machine description, JSON/CSV/markdown writers, figures), ``trials``
(a sequence of :class:`~sim.pipeline.result.TrialResult`), ``bench`` (the mapping of
:func:`sim.studies.bench.run_bench`), ``compare`` (:class:`sim.studies.compare.Comparison`) and
``paper`` (:class:`sim.studies.paper.PaperStudy`). Each ``write`` returns the path of the
report's markdown file.

It may import :mod:`sim.studies`, :mod:`sim.render` (to sample curves), :mod:`sim.pipeline`,
:mod:`sim.problems`, :mod:`bezier_ik`, numpy and matplotlib; only ``sim.commands`` imports it.
"""
