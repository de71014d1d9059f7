"""The layout's rules (docs/development.md): no import cycle among spotcal's modules, the core
imports no stage, no stage imports a stage that runs after it, only the planning study imports the
simulator, and no import of a spotcal module inside a function unless a comment there says it
keeps the command line fast., and every module in the module map."""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
# The stages in the order they run: a stage may import the ones before it, never one after it.
STAGES = ("session", "target", "detect", "intrinsics", "export", "calibrate", "localise", "thesis", "plan", "report")
SIM_IMPORTERS = {"spotcal.plan.study"}  # the simulated planning study renders its noise sessions
MODULES = {
    ".".join(p.relative_to(SRC).with_suffix("").parts).removesuffix(".__init__"): p
    for p in sorted((SRC / "spotcal").rglob("*.py"))
}


def _absolute(module: str, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    package = module if MODULES[module].name == "__init__.py" else module.rpartition(".")[0]
    for _ in range(node.level - 1):
        package = package.rpartition(".")[0]
    return f"{package}.{node.module}" if node.module else package


def imports(module: str, tree: ast.AST) -> list[tuple[str, ast.stmt]]:
    """(imported spotcal module, statement) for every import in ``tree``, nested ones included.

    ``from package import name`` is an import of the submodule ``package.name`` where that is a
    module, else of ``package`` itself.
    """
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(alias.name, node) for alias in node.names if alias.name.split(".")[0] == "spotcal"]
        elif isinstance(node, ast.ImportFrom):
            target = _absolute(module, node)
            if target.split(".")[0] != "spotcal":
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                found.append((sub if sub in MODULES else target, node))
    return found


def graph() -> dict[str, set[str]]:
    return {
        m: {t for t, _ in imports(m, ast.parse(p.read_text())) if t in MODULES and t != m} for m, p in MODULES.items()
    }


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected component with more than one module (Tarjan)."""
    index, low, stack, on_stack, found, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def test_the_graph_sees_the_imports_it_must():
    edges = graph()
    assert "spotcal.core.transforms" in edges["spotcal.core.robot"]
    assert "spotcal.localise.pnp" in edges["spotcal.localise.thesis"]  # `from .pnp import ...`
    assert "spotcal.core.nelder_mead" in edges["spotcal.localise.thesis"]  # `from ..core import nelder_mead`


def test_a_planted_cycle_is_found():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_cycle_among_spotcal_modules():
    assert cycles(graph()) == []


def test_the_core_imports_no_stage():
    edges = graph()
    core = [m for m in edges if m.startswith("spotcal.core")]
    assert {t for m in core for t in edges[m] if not t.startswith("spotcal.core")} == set()


def package(module: str) -> str:
    """The package of spotcal a module is in (``sim`` for ``spotcal.sim.scene`` and ``spotcal.sim``)."""
    return module.split(".")[1] if "." in module else ""


def sim_importers(edges: dict[str, set[str]]) -> list[str]:
    """The modules outside ``spotcal.sim`` that import it, but for `SIM_IMPORTERS`."""
    found = {m for m, targets in edges.items() if package(m) != "sim" and any(package(t) == "sim" for t in targets)}
    return sorted(found - SIM_IMPORTERS)


def later_stage_imports(edges: dict[str, set[str]]) -> list[tuple[str, str]]:
    """(module, imported module) where a stage imports one that runs after it (`STAGES`)."""
    rank = {stage: i for i, stage in enumerate(STAGES)}
    return sorted(
        (m, t)
        for m, targets in edges.items()
        for t in targets
        if package(m) in rank and package(t) in rank and rank[package(t)] > rank[package(m)]
    )


def test_a_planted_simulator_import_is_found():
    edges = {
        "spotcal.target.sheet": {"spotcal.sim.render", "spotcal.core.plate"},
        "spotcal.core.lab": {"spotcal.sim"},
        "spotcal.plan.study": {"spotcal.sim.scene"},
        "spotcal.sim.render": {"spotcal.sim.scene"},
    }
    assert sim_importers(edges) == ["spotcal.core.lab", "spotcal.target.sheet"]


def test_only_the_planning_study_imports_the_simulator():
    assert sim_importers(graph()) == []


def test_the_workflow_enters_the_simulator_by_its_stage_only():
    entries = {
        m
        for p in sorted((ROOT / "workflow" / "scripts").glob("*.py"))
        for m in re.findall(r'run\("([\w.]+):', p.read_text())
    }
    assert {m for m in entries if package(m) == "sim"} == {"spotcal.sim.stage"}
    assert entries <= set(MODULES)


def test_a_planted_later_stage_import_is_found():
    edges = {
        "spotcal.detect.points": {"spotcal.intrinsics.estimate", "spotcal.session.model", "spotcal.core.camera"},
        "spotcal.calibrate.stage": {"spotcal.intrinsics.outputs", "spotcal.problems"},
        "spotcal.calibrate.methods": {"spotcal.localise.pnp"},
        "spotcal.report.index": {"spotcal.plan.stage"},
    }
    assert later_stage_imports(edges) == [
        ("spotcal.calibrate.methods", "spotcal.localise.pnp"),
        ("spotcal.detect.points", "spotcal.intrinsics.estimate"),
    ]


def test_every_stage_of_the_order_is_a_package():
    assert {package(m) for m in MODULES} >= set(STAGES)


def test_no_stage_imports_a_stage_that_runs_after_it():
    assert later_stage_imports(graph()) == []


@pytest.mark.parametrize("module", sorted(MODULES))
def test_spotcal_imports_inside_functions_say_why(module):
    text = MODULES[module].read_text()
    lines = text.splitlines()
    tree = ast.parse(text)
    nested = {
        id(n)
        for f in ast.walk(tree)
        if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
        for n in ast.walk(f)
        if isinstance(n, (ast.Import, ast.ImportFrom))
    }
    unexplained = [
        node.lineno
        for _, node in imports(module, tree)
        if id(node) in nested and "command line" not in " ".join(lines[max(node.lineno - 3, 0) : node.lineno])
    ]
    assert unexplained == [], f"{module}: function-level spotcal imports without a reason at lines {unexplained}"


def test_the_calibration_engine_imports_neither_the_thesis_nor_its_positions():
    edges = graph()
    reached, todo = set(), ["spotcal.calibrate.point_pipeline"]
    while todo:
        module = todo.pop()
        if module not in reached:
            reached.add(module)
            todo += edges[module] | ({module.rpartition(".")[0]} & set(edges))  # a package's __init__ runs too
    assert {m for m in reached if m.startswith(("spotcal.thesis", "spotcal.localise"))} == set()


def module_map_rows(text: str) -> set[str]:
    """The module paths (relative to src/spotcal/) of the module map's table rows: ``| `core/io.py` | ...``."""
    section = text.split("## Module map", 1)[1].split("\n## ", 1)[0]
    return set(re.findall(r"^\| `([\w/]+\.py)` \|", section, flags=re.MULTILINE))


def test_the_module_map_reads_its_rows():
    text = (
        "## Module map\n\n| module | what |\n|---|---|\n| `cli.py` | one |\n| `core/io.py` | two |\n"
        "\n## Next\n| `x.py` | not in the map |\n"
    )
    assert module_map_rows(text) == {"cli.py", "core/io.py"}


def test_every_module_is_in_the_module_map():
    documented = module_map_rows((SRC.parent / "docs" / "development.md").read_text())
    modules = {path.relative_to(SRC / "spotcal").as_posix() for path in MODULES.values()}
    assert sorted(modules - documented) == [], "modules missing from docs/development.md's module map"
    assert sorted(documented - modules) == [], "docs/development.md's module map lists modules that do not exist"
