"""The user study of §4: design, rating form, collector, analysis and report.

The API lives in the submodules, in the order of a study: :mod:`study.design`
(pair outputs, counterbalance, write the form), :mod:`study.form`,
:mod:`study.collect` (HTTP collector, SQLite, CSV export), :mod:`study.analysis`
(screening, MOS with three intervals, tests), :mod:`study.report` (Table 1, the bar
chart), :mod:`study.simulate` (synthetic studies), :mod:`study.reference` (the
paper's numbers) and :mod:`study.cli` (``python -m study``). The package itself
exports nothing, so that importing one submodule loads only what it needs (the form
does not load the design, the tables do not load matplotlib).

References
----------
.. [1] TexSketch, §4 "Results and Comparison", Table 1 (tab:comparison) and
   Fig. 4 (fig:mean-rating-bars).
"""

__all__: list[str] = []
