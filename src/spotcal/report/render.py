"""Rendering a session's report: the notebook executed by papermill, then one HTML page by nbconvert."""

from __future__ import annotations

import json
import os
import sys
import tempfile
from pathlib import Path

# nbformat imports jsonschema, whose check of the "iri" format (no notebook schema has one) builds
# the optional rfc3987_syntax's Lark grammars on import: a second of every report job. Without it,
# jsonschema works as when that package is not installed.
sys.modules.setdefault("rfc3987_syntax", None)

import jinja2  # noqa: E402
import jupytext  # noqa: E402
import nbformat  # noqa: E402
import papermill  # noqa: E402
from nbconvert import HTMLExporter  # noqa: E402

from ..core import io  # noqa: E402

KERNEL = "spotcal-python"


def execute_notebook(notebook, executed, parameters: dict, cwd=None) -> None:
    """Run a jupytext (.py) or .ipynb notebook with papermill in ``cwd``, by default ``executed``'s
    folder (relative paths in ``parameters`` are relative to it), logging each cell as it runs.

    The kernel is this interpreter, declared in a temporary kernelspec put first on JUPYTER_PATH:
    a user's own "python3" kernel (another Python, without spotcal) is never picked instead.
    ``executed`` is written atomically once the notebook has run, the same bytes for the same
    inputs (`reproducible`).
    """
    with tempfile.TemporaryDirectory() as tmp:
        source = Path(tmp) / (Path(notebook).stem + ".ipynb")  # papermill runs .ipynb (`reproducible` names the .py)
        jupytext.write(jupytext.read(str(notebook)), str(source))
        spec = Path(tmp) / "kernels" / KERNEL
        spec.mkdir(parents=True)
        argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
        (spec / "kernel.json").write_text(json.dumps({"argv": argv, "display_name": KERNEL, "language": "python"}))
        before = os.environ.get("JUPYTER_PATH")
        os.environ["JUPYTER_PATH"] = os.pathsep.join(filter(None, [tmp, before]))
        try:
            done = papermill.execute_notebook(
                str(source),
                None,  # written below, once, without what differs between runs
                parameters=dict(sorted(parameters.items())),  # injected in this order: same bytes however given
                kernel_name=KERNEL,
                progress_bar=False,
                log_output=True,
                cwd=str(Path(executed).resolve().parent if cwd is None else cwd),
            )
        finally:
            if before is None:
                os.environ.pop("JUPYTER_PATH")
            else:
                os.environ["JUPYTER_PATH"] = before
    io.write_text(executed, nbformat.writes(reproducible(done, notebook, executed)))


# What papermill and the kernel record of one execution: times, and a random id per cell.
_RUN_KEYS = ("start_time", "end_time", "duration")


def reproducible(notebook_node, notebook, executed):
    """The executed notebook without what differs between two runs on the same inputs: cells
    numbered ``cell-0, cell-1, ...`` instead of random ids, no start/end times or durations, and
    papermill's input path as the project names it (notebooks/report.py, not the temporary copy
    it ran nor any folder of the machine) and its output path as the file's own name."""
    meta = notebook_node.metadata.setdefault("papermill", {})
    for key in _RUN_KEYS:
        meta.pop(key, None)
    notebook = Path(notebook)
    meta.update(input_path=f"{notebook.resolve().parent.name}/{notebook.name}", output_path=Path(executed).name)
    for number, cell in enumerate(notebook_node.cells):
        cell.id = f"cell-{number}"
        cell.metadata.pop("execution", None)  # the kernel's iopub and shell timestamps
        for key in _RUN_KEYS:
            cell.metadata.get("papermill", {}).pop(key, None)
    return notebook_node


# nbconvert's lab page without what it would fetch: require.js, MathJax and mermaid from a CDN, the
# widgets' manager (the report has no math, diagrams or widgets); its CSS is inlined already.
OFFLINE_TEMPLATE = """{%- extends 'lab/index.html.j2' -%}
{%- block html_head_js -%}{%- endblock html_head_js -%}
{%- block html_head_js_mathjax -%}{%- endblock html_head_js_mathjax -%}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
{%- block jupyter_widgets -%}{%- endblock jupyter_widgets -%}
"""


def render_html(executed, html_path) -> None:
    """The executed notebook as one self-contained HTML page that requests nothing from the
    network, without the code cells."""
    exporter = HTMLExporter(
        extra_loaders=[jinja2.DictLoader({"spotcal_offline.html.j2": OFFLINE_TEMPLATE})],
        template_file="spotcal_offline.html.j2",
        exclude_input=True,
        exclude_input_prompt=True,
        exclude_output_prompt=True,
    )
    notebook = nbformat.read(str(executed), as_version=4)
    session = notebook.metadata.get("papermill", {}).get("parameters", {}).get("session", "")
    body, _ = exporter.from_notebook_node(notebook, resources={"metadata": {"name": f"spotcal lab report {session}"}})
    io.write_text(html_path, body)
