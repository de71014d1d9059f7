"""What the report rules call (workflow/rules/report.smk): exactly their inputs and outputs."""

from __future__ import annotations

from pathlib import Path

from .index import write_index


def report_session(notebook, executed, html, session: str, results_dir, raw_dir, stages=(), truth=(), study=()) -> None:
    """The report notebook executed for ``session`` and rendered as one self-contained page, in one
    process (``stages``, ``truth``, ``study``: what it shows, inputs so that the report waits for them)."""
    # papermill and nbconvert only here: keeps the index rule, like the command line, fast
    from .render import execute_notebook, render_html

    execute_notebook(
        notebook,
        executed,
        {"session": session, "results_dir": str(Path(results_dir).resolve()), "raw_dir": str(Path(raw_dir).resolve())},
    )
    render_html(executed, html)


def index(page, sessions, results_dir, raw_dir, reports=()) -> None:
    """results/index.html over ``sessions`` (``reports``: their report.html, so that it comes last)."""
    write_index(page, sessions, results_dir, raw_dir)
