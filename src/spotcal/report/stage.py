"""What the report rules call (workflow/rules/report.smk): exactly their inputs and outputs."""

from __future__ import annotations

import os
from pathlib import Path

from ..problems import guard
from .index import write_index


def report_session(notebook, executed, html, session: str, results_dir, raw_dir, stages=(), truth=(), study=()) -> None:
    """The report notebook executed for ``session`` and rendered as one self-contained page, in one
    process (``stages``, ``truth``, ``study``: what it shows, inputs so that the report waits for
    them; ``study`` also says whether it has the planning study). A failure is a problem of the
    session (`guard`).

    The notebook runs in the report's own folder and is given its paths relative to it: the
    executed report.ipynb names no folder of the machine that made it, and reruns where it lies."""
    # papermill and nbconvert only here: keeps the index rule, like the command line, fast
    from .render import execute_notebook, render_html

    here = Path(executed).resolve().parent
    parameters = {
        "session": session,
        "results_dir": os.path.relpath(Path(results_dir).resolve(), here),
        "raw_dir": os.path.relpath(Path(raw_dir).resolve(), here),
        "study": bool(study),
    }
    with guard("report", Path(html).parent / "problems.csv", session):
        execute_notebook(notebook, executed, parameters)
        render_html(executed, html)


def index(page, sessions, results_dir, raw_dir, reports=(), skipped=None) -> None:
    """results/index.html over ``sessions`` (``reports``: their report.html, so that it comes last;
    ``skipped``: the raw folder's folders that are not analysed, name -> why)."""
    write_index(page, sessions, results_dir, raw_dir, skipped)
