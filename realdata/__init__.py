"""Real photographs in the loop: dataset layouts, ``waterline-eval``, external detectors.

Modules (imported on demand, nothing heavy here):

- :mod:`realdata.layouts` -- MaSTr1325, LaRS and generic image/mask folders;
- :mod:`realdata.evaluate` -- scoring detectors against the truth of the masks;
- :mod:`realdata.eval_cli` -- the ``waterline-eval`` command;
- :mod:`realdata.eval_report` -- its overlays and ``report.html``;
- :mod:`realdata.external` -- detectors run as external commands;
- :mod:`realdata.stats` -- per-image sim-to-real statistics (pure array functions);
- :mod:`realdata.frames` -- real and synthetic frames for the comparison;
- :mod:`realdata.compare`, :mod:`realdata.compare_report` -- ``waterline-compare``;
- :mod:`realdata.export` -- ``export-dataset`` (MaSTr1325 / LaRS layouts).

Imports :mod:`detector` and the array code of :mod:`groundtruth`, never :mod:`render`.
"""
