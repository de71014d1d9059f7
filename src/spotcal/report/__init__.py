"""The lab report and the index page: ``results`` reads a session's results, ``notebook`` shows
them section by section, ``index`` writes results/index.html, ``render`` runs the notebook and
writes the HTML; ``stage`` is what the report rules call."""
