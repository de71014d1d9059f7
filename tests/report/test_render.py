"""Notebooks executed on the in-process kernel (spotcal.report.render.execute_notebook)."""

import builtins
import os
import sys

import nbformat
import pytest

from spotcal.report.render import execute_notebook

FIRST = """# %% tags=["parameters"]
value = 0

# %%
leaked = value
print(f"value {value}")
"""

SECOND = """# %%
print("leaked" in globals())
"""

FAILING = """# %%
raise ValueError("from the notebook")
"""


def printed(executed) -> str:
    cells = nbformat.read(str(executed), as_version=4).cells
    return "".join(o.get("text", "") for c in cells if c.cell_type == "code" for o in c.outputs)


def test_each_notebook_has_fresh_names_and_leaves_the_process_as_it_was(tmp_path):
    (tmp_path / "first.py").write_text(FIRST)
    (tmp_path / "second.py").write_text(SECOND)
    environ, main, names = dict(os.environ), sys.modules["__main__"], set(vars(builtins))

    execute_notebook(tmp_path / "first.py", tmp_path / "first.ipynb", {"value": 7})
    execute_notebook(tmp_path / "second.py", tmp_path / "second.ipynb", {})

    assert printed(tmp_path / "first.ipynb") == "value 7\n"  # the injected parameter, not the default
    assert printed(tmp_path / "second.ipynb") == "False\n"
    # IPython's pager and colour variables would reach every later subprocess
    assert dict(os.environ) == environ
    assert sys.modules["__main__"] is main and set(vars(builtins)) == names


def test_a_failing_cell_fails_the_execution(tmp_path):
    (tmp_path / "failing.py").write_text(FAILING)
    with pytest.raises(Exception, match="from the notebook"):
        execute_notebook(tmp_path / "failing.py", tmp_path / "failing.ipynb", {})
    assert not (tmp_path / "failing.ipynb").exists()
