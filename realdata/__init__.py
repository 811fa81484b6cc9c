"""Real photographs in the loop: dataset layouts, ``waterline-eval``, external detectors.

Modules (imported on demand, nothing heavy here):

- :mod:`realdata.layouts` -- MaSTr1325, LaRS and generic image/mask folders;
- :mod:`realdata.evaluate` -- scoring detectors against the truth of the masks;
- :mod:`realdata.eval_cli` -- the ``waterline-eval`` command;
- :mod:`realdata.eval_report` -- its overlays and ``report.html``;
- :mod:`realdata.external` -- detectors run as external commands.

Imports :mod:`detector` and the array code of :mod:`groundtruth`, never :mod:`render`.
"""
