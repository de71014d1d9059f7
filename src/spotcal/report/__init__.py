"""The lab report and the index page: ``results`` reads a session's results, ``notebook`` shows
them section by section, ``index`` writes results/index.html, ``render`` runs the notebook and
writes the HTML; ``stage`` is what the report rules call.

Offers: ``stage`` (the rules `report_session`, `index`), ``notebook`` (the `show_*` calls of
notebooks/report.py), ``results`` (`SessionResults`) and ``index`` (the index page, written by the
Snakefile's ``onerror`` too). No other package imports it.
"""
