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

import jupytext  # noqa: E402
import nbformat  # noqa: E402
import papermill  # noqa: E402
from nbconvert import HTMLExporter  # noqa: E402

from ..core import io  # noqa: E402

KERNEL = "spotcal-python"


def execute_notebook(notebook, executed, parameters: dict, cwd=None) -> None:
    """Run a jupytext (.py) or .ipynb notebook with papermill, logging each cell as it runs.

    The kernel is this interpreter, declared in a temporary kernelspec put first on JUPYTER_PATH:
    a user's own "python3" kernel (another Python, without spotcal) is never picked instead.
    """
    with tempfile.TemporaryDirectory() as tmp:
        source = Path(tmp) / (Path(notebook).stem + ".ipynb")  # a path, not a node: papermill records it
        jupytext.write(jupytext.read(str(notebook)), str(source))
        spec = Path(tmp) / "kernels" / KERNEL
        spec.mkdir(parents=True)
        argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
        (spec / "kernel.json").write_text(json.dumps({"argv": argv, "display_name": KERNEL, "language": "python"}))
        before = os.environ.get("JUPYTER_PATH")
        os.environ["JUPYTER_PATH"] = os.pathsep.join(filter(None, [tmp, before]))
        try:
            papermill.execute_notebook(
                str(source),
                str(executed),
                parameters=parameters,
                kernel_name=KERNEL,
                progress_bar=False,
                log_output=True,
                cwd=None if cwd is None else str(cwd),
            )
        finally:
            if before is None:
                os.environ.pop("JUPYTER_PATH")
            else:
                os.environ["JUPYTER_PATH"] = before


def render_html(executed, html_path) -> None:
    """The executed notebook as one self-contained HTML page, without the code cells."""
    exporter = HTMLExporter(exclude_input=True, exclude_input_prompt=True, exclude_output_prompt=True)
    notebook = nbformat.read(str(executed), as_version=4)
    session = notebook.metadata.get("papermill", {}).get("parameters", {}).get("session", "")
    body, _ = exporter.from_notebook_node(notebook, resources={"metadata": {"name": f"spotcal lab report {session}"}})
    io.write_text(html_path, body)
