"""Safety (issue 7 item 5): safe YAML only, no eval, shell placeholders quoted, input text escaped in HTML.

Session names are checked in tests/session/test_load.py (loader and discovery) and by the workflow's
wildcard constraint.
"""

import re
from pathlib import Path

import pytest
import yaml

from spotcal.report.index import index_html
from spotcal.report.notebook import figure_html
from spotcal.report.results import SessionResults

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted(
    p
    for d in ("src", "workflow", "benchmarks", "notebooks")
    for p in (ROOT / d).rglob("*")
    if p.suffix in (".py", ".smk")
)
SOURCES.append(ROOT / "Snakefile")

# Each pattern can run code or build arbitrary objects from input text.
UNSAFE = {
    "yaml.load without the safe loader": re.compile(r"\byaml\.(load|load_all)\s*\((?![^)]*SafeLoader)"),
    "unsafe yaml loader": re.compile(r"\b(unsafe_load|full_load|UnsafeLoader|FullLoader)\b|yaml\.Loader\b"),
    "eval/exec": re.compile(r"(?<![\w.])(eval|exec)\s*\("),
    "pickle": re.compile(r"\bpickle\.loads?\s*\("),
    "a shell command line": re.compile(r"shell\s*=\s*True|\bos\.system\s*\(|\bos\.popen\s*\("),
}


def _code(path: Path) -> str:
    """The source without comments and docstring-only lines, so prose may name what code must not do."""
    return "\n".join(line.split("#")[0] for line in path.read_text(encoding="utf-8").splitlines())


@pytest.mark.parametrize("what", UNSAFE)
def test_no_unsafe_loading_or_evaluation_in_the_source_tree(what):
    found = [
        f"{p.relative_to(ROOT)}:{i}"
        for p in SOURCES
        for i, line in enumerate(_code(p).splitlines(), 1)
        if UNSAFE[what].search(line)
    ]
    assert not found, f"{what}: {found}"


def test_the_scan_would_catch_each_pattern():
    samples = {
        "yaml.load without the safe loader": "yaml.load(fh)",
        "unsafe yaml loader": "yaml.unsafe_load(s)",
        "eval/exec": "x = eval(text)",
        "pickle": "pickle.load(fh)",
        "a shell command line": "run(cmd, shell=True)",
    }
    assert all(UNSAFE[k].search(v) for k, v in samples.items())
    assert not UNSAFE["yaml.load without the safe loader"].search("yaml.safe_load(fh)")
    assert not UNSAFE["eval/exec"].search("model.eval()")


def test_yaml_tags_that_build_python_objects_are_refused(tmp_path):
    from spotcal.core.errors import SessionError
    from spotcal.session.load import load_session

    folder = tmp_path / "tagged"
    folder.mkdir()
    (folder / "session.yaml").write_text("format: !!python/object/apply:os.system ['echo pwned']\n")
    with pytest.raises(SessionError, match="not valid YAML"):
        load_session(folder)


SHELL_BLOCK = re.compile(r"^\s*shell:\s*\n?((?:\s*(?:\"[^\"]*\"|'[^']*'|\"\"\"[\s\S]*?\"\"\")\s*\n?)+)", re.M)
PLACEHOLDER = re.compile(r"(?<!\{)\{(input|output|params|wildcards|log)\b([^{}]*)\}(?!\})")


def test_rule_shell_commands_quote_every_input_derived_placeholder():
    unquoted = []
    for path in [*(ROOT / "workflow" / "rules").glob("*.smk"), ROOT / "Snakefile"]:
        for block in SHELL_BLOCK.findall(path.read_text()):
            unquoted += [
                f"{path.name}: {{{m.group(1)}{m.group(2)}}}"
                for m in PLACEHOLDER.finditer(block)
                if not m.group(2).endswith(":q")
            ]
    assert not unquoted, f"use {{...:q}} in shell commands: {unquoted}"


def test_the_placeholder_check_would_catch_an_unquoted_one():
    block = SHELL_BLOCK.findall('rule x:\n    shell:\n        "spotcal detect {input.session:q} > {log}"\n')[0]
    assert [m.group(1) for m in PLACEHOLDER.finditer(block) if not m.group(2).endswith(":q")] == ["log"]


HOSTILE = '<script>alert("x")</script><img src=x onerror=alert(1)>'


def test_index_page_escapes_text_from_a_session_yaml(tmp_path):
    raw, results = tmp_path / "raw", tmp_path / "results"
    (raw / "evil").mkdir(parents=True)
    (results / "evil").mkdir(parents=True)
    (raw / "evil" / "session.yaml").write_text(yaml.safe_dump({"format": "spotcal-session/1", "kind": HOSTILE}))
    page = index_html([SessionResults.of("evil", results, raw)])
    assert "<script>" not in page and "<img src=x" not in page and "&lt;script&gt;" in page


def test_report_figures_escape_manifest_text(tmp_path):
    html = figure_html(tmp_path / "missing.png", {"file": HOSTILE, "title": HOSTILE, "caption": HOSTILE})
    assert "<script>" not in html and "<img" not in html
    (tmp_path / "f.png").write_bytes(b"\x89PNG")
    html = figure_html(tmp_path / "f.png", {"file": "f.png", "title": '"><script>', "caption": HOSTILE})
    assert "<script>" not in html and html.count("<img") == 1
