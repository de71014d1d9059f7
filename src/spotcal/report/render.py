"""Rendering a session's report: the notebook executed by papermill in this process, then one HTML
page by nbconvert."""

from __future__ import annotations

import asyncio
import builtins
import contextlib
import functools
import os
import sys
import tempfile
from pathlib import Path

# nbformat imports jsonschema, whose check of the "iri" format (no notebook schema has one) builds
# the optional rfc3987_syntax's Lark grammars on import: 2.5 s of CPU of every report job (3.8-4.3 s
# with this, 6.4-6.7 s without; docs/workflow.md, "Speed"). Without it,
# jsonschema works as when that package is not installed. The kernel's debugger (debugpy) is never
# used here and would warn in every log about frozen modules.
sys.modules.setdefault("rfc3987_syntax", None)
sys.modules.setdefault("debugpy", None)

import jinja2  # noqa: E402
import jupytext  # noqa: E402
import nbformat  # noqa: E402
import papermill  # noqa: E402
from ipykernel.inprocess.blocking import BlockingInProcessKernelClient  # noqa: E402
from ipykernel.inprocess.ipkernel import InProcessInteractiveShell, InProcessKernel  # noqa: E402
from ipykernel.inprocess.manager import InProcessKernelManager  # noqa: E402
from nbconvert import HTMLExporter  # noqa: E402

from ..core import io  # noqa: E402


class _Client(BlockingInProcessKernelClient):
    def wait_for_ready(self, timeout=None):
        """Ready once made: the kernel answers each request before the call that sends it returns
        (the blocking client's own wait polls with 0.2 s to 1 s timeouts)."""


class _Kernel(InProcessKernel):
    async def execute_request(self, stream, ident, parent):
        """A cell run, with what it prints sent as its output before the kernel says it is idle.
        The in-process kernel gives the request's header, and flushes after it, to this process's
        own streams, not to those the cell prints to: nbclient dropped the cell's text."""
        for out in (self.stdout, self.stderr):
            out.set_parent(parent)
        await super().execute_request(stream, ident, parent)
        for out in (self.stdout, self.stderr):
            out.flush()


async def _cancel_tasks() -> None:
    """Cancel every other task of the running loop."""
    for task in asyncio.all_tasks() - {asyncio.current_task()}:
        task.cancel()


class _KernelManager(InProcessKernelManager):
    """An IPython kernel in this process, with the calls nbclient makes of a kernel manager: no
    kernel process to start, and what the notebook imports that this process has imported already
    is not imported again. Each notebook gets a shell of its own (fresh names, no history file
    written): the shell, a process-wide singleton, is dropped when the kernel shuts down."""

    def start_kernel(self, **kwargs):
        self.config.HistoryManager.enabled = False
        self.kernel = _Kernel(parent=self, session=self.session)

    def shutdown_kernel(self, now=False, restart=False):
        # ipykernel's IOPubThread.stop cancels the thread's clean-up task only after its loop has
        # stopped, which leaves the task pending ("Task was destroyed but it is pending!" on exit):
        # cancelled first in the running loop, it ends before the loop stops.
        loop = self.kernel.iopub_thread.io_loop.asyncio_loop
        asyncio.run_coroutine_threadsafe(_cancel_tasks(), loop).result()
        super().shutdown_kernel()
        InProcessInteractiveShell.clear_instance()

    def client(self, **kwargs):
        return _Client(parent=self, kernel=self.kernel, session=self.session, **kwargs)


@contextlib.contextmanager
def _process_restored():
    """This process as it was before an IPython shell ran in it: the shell sets environment
    variables for a pager and colours (inherited by any later subprocess), makes its namespace
    ``__main__`` and adds ``display`` and ``__IPYTHON__`` to the builtins, all for good."""
    environ, main, names = dict(os.environ), sys.modules["__main__"], set(vars(builtins))
    try:
        yield
    finally:
        for name in set(os.environ) - set(environ):
            del os.environ[name]
        os.environ.update(environ)
        sys.modules["__main__"] = main
        for name in set(vars(builtins)) - names:
            delattr(builtins, name)


def execute_notebook(notebook, executed, parameters: dict, cwd=None) -> None:
    """Run a jupytext (.py) or .ipynb notebook with papermill in ``cwd``, by default ``executed``'s
    folder (relative paths in ``parameters`` are relative to it), logging each cell as it runs.

    The kernel is an IPython kernel in this process (`_KernelManager`): the notebook runs in this
    interpreter, never a user's own "python3" kernel (another Python, without spotcal), and shares
    its imported modules. ``executed`` is written atomically once the notebook has run, the same
    bytes for the same inputs (`reproducible`).
    """
    with tempfile.TemporaryDirectory() as tmp:
        source = Path(tmp) / (Path(notebook).stem + ".ipynb")  # papermill runs .ipynb (`reproducible` names the .py)
        jupytext.write(jupytext.read(str(notebook)), str(source))
        with _process_restored():
            done = papermill.execute_notebook(
                str(source),
                None,  # written below, once, without what differs between runs
                parameters=dict(sorted(parameters.items())),  # injected in this order: same bytes however given
                kernel_name="python3",  # for papermill's parameter syntax: the kernel is `_KernelManager`'s
                language="python",
                kernel_manager_class=_KernelManager,
                progress_bar=False,
                log_output=True,
                cwd=str(Path(executed).resolve().parent if cwd is None else cwd),
            )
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


@functools.cache
def _html_exporter() -> HTMLExporter:
    """One exporter for every page this process renders: its templates are compiled once."""
    return HTMLExporter(
        extra_loaders=[jinja2.DictLoader({"spotcal_offline.html.j2": OFFLINE_TEMPLATE})],
        template_file="spotcal_offline.html.j2",
        exclude_input=True,
        exclude_input_prompt=True,
        exclude_output_prompt=True,
    )


def render_html(executed, html_path) -> None:
    """The executed notebook as one self-contained HTML page that requests nothing from the
    network, without the code cells."""
    notebook = nbformat.read(str(executed), as_version=4)
    io.write_text(html_path, page(notebook))


def page(notebook) -> str:
    """The HTML page of an executed notebook (`render_html`)."""
    session = notebook.metadata.get("papermill", {}).get("parameters", {}).get("session", "")
    body, _ = _html_exporter().from_notebook_node(
        notebook, resources={"metadata": {"name": f"spotcal lab report {session}"}}
    )
    return body
