"""Results computed once per configuration rather than once per results folder: kept in the user's
cache folder, keyed by everything they depend on.

An entry is a table (CSV, floats written exactly) and a JSON document, under
``<cache>/<kind>/<key digest>/``; the key holds the caller's parameters, a digest of the source of
the spotcal modules that compute it (`source_digest`) and the versions of the numerical libraries,
so that changing any of them computes afresh. The cache folder is ``$SPOTCAL_CACHE``, else
``$XDG_CACHE_HOME/spotcal``, else ``~/.cache/spotcal``; ``SPOTCAL_CACHE=off`` turns it off.

An entry for the default parameters may also ship with the package (same files, its key.json
holding only the parameters), so that a fresh machine never computes it: a test computes it anew
and compares, which keeps it honest.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import json
import logging
import os
import shutil
import tempfile
from importlib import metadata
from pathlib import Path
from typing import Callable

import pandas as pd

log = logging.getLogger("spotcal.cache")
LIBRARIES = ("numpy", "scipy", "pandas", "opencv-python-headless", "pin")


def cache_root() -> Path | None:
    """The cache folder, or None when ``SPOTCAL_CACHE=off``."""
    chosen = os.environ.get("SPOTCAL_CACHE")
    if chosen == "off":
        return None
    if chosen:
        return Path(chosen)
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "spotcal"


def _is_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ModuleNotFoundError, AttributeError):  # a name inside a module, not a submodule
        return False


def _imported(module: str, tree: ast.AST) -> set[str]:
    """The spotcal modules (or packages) ``module``'s source imports, nested imports included."""
    is_package = Path(importlib.util.find_spec(module).origin).name == "__init__.py"
    package = module if is_package else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            relative = "." * node.level + (node.module or "")
            base = importlib.util.resolve_name(relative, package) if node.level else node.module
            found |= {base} | {f"{base}.{alias.name}" for alias in node.names}
    return {name for name in found if name.split(".")[0] == "spotcal" and _is_module(name)}


def source_digest(module: str) -> str:
    """sha256 over the source of ``module``, of every spotcal module it imports directly or not, and
    of the package's data files (robot models, schema)."""
    seen, todo = set(), [module]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        source = Path(importlib.util.find_spec(name).origin).read_text(encoding="utf-8")
        todo += sorted(_imported(name, ast.parse(source)) - seen)
    files = [Path(importlib.util.find_spec(name).origin) for name in sorted(seen)]
    package = Path(importlib.util.find_spec("spotcal").origin).parent
    files += sorted(p for p in package.rglob("*") if p.suffix in (".urdf", ".yaml"))
    digest = hashlib.sha256()
    for path in files:
        digest.update(path.relative_to(package).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def library_versions() -> dict[str, str]:
    return {name: metadata.version(name) for name in LIBRARIES}


def read_entry(folder: Path) -> tuple[pd.DataFrame, dict]:
    table = pd.read_csv(folder / "table.csv")
    return table, json.loads((folder / "document.json").read_text(encoding="utf-8"))


def write_entry(folder: Path, key: dict, table: pd.DataFrame, document: dict) -> None:
    """The entry written beside its final place, then moved there in one step (a concurrent run that
    got there first wins; both computed the same)."""
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}."))
    try:
        table.to_csv(tmp / "table.csv", index=False, lineterminator="\n")  # floats as repr: exact
        (tmp / "document.json").write_text(json.dumps(document, indent=1, sort_keys=True) + "\n", encoding="utf-8")
        (tmp / "key.json").write_text(json.dumps(key, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        os.chmod(tmp, 0o755)  # mkdtemp's folder is private; an entry is for anyone to read
        os.replace(tmp, folder)
    except OSError:
        log.info("cache entry %s written by another run meanwhile", folder)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def cached(
    kind: str,
    parameters: dict,
    module: str,
    compute: Callable[[], tuple[pd.DataFrame, dict]],
    shipped: Path | None = None,
) -> tuple[pd.DataFrame, dict]:
    """``compute()``'s (table, document): the ``shipped`` entry's when it was made with these
    ``parameters``, else read from the cache when computed before with the same ``parameters``, the
    same source of ``module`` (and what it imports) and the same libraries."""
    if shipped is not None and json.loads((shipped / "key.json").read_text())["parameters"] == parameters:
        log.info("%s: the entry shipped in %s", kind, shipped)
        return read_entry(shipped)
    root = cache_root()
    if root is None:
        return compute()
    key = {"parameters": parameters, "code": source_digest(module), "libraries": library_versions()}
    folder = root / kind / hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:32]
    try:
        found = read_entry(folder)
        log.info("%s: from the cache, %s", kind, folder)
        return found
    except (OSError, ValueError, pd.errors.ParserError):
        pass
    table, document = compute()
    write_entry(folder, key, table, document)
    log.info("%s: computed and cached in %s", kind, folder)
    return table, document
