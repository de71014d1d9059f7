"""Atomic, deterministic writers for everything under ``results/`` (docs/robustness.md), and the
checked readers of files (the CSV tables' writer and reader are `spotcal.core.tables`).

A result file is either absent or complete: each writer writes a temporary file in the target's
folder and then `os.replace`s it over the target, so an interrupted run never leaves half a file
for the next run to trust. Formatting is fixed so that the same data gives the same bytes: floats
with `FLOAT_FORMAT` significant digits, mapping keys sorted, "\\n" line endings, no timestamps.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import stat
import tempfile
from pathlib import Path

import numpy as np
import yaml

from .errors import SessionError

# 10 significant digits: 0.1 nm on a metre, 1e-10 rad; far below any noise we estimate, and
# short enough that the last bits of floating-point noise never reach the file.
FLOAT_FORMAT = ".10g"


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path`` (same suffix); on success it replaces ``path``.

    For writers that want a file name (``savefig``, ``cv2.imwrite``); the suffix is kept so they
    can infer the format from it. On an exception the temporary file is removed, ``path`` untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=f".part{path.suffix}")
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp makes the file private; results are meant to be read by others
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path, text: str) -> Path:
    """Write ``text`` as UTF-8 with "\\n" line endings, atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
    return Path(path)


def plain(value):
    """``value`` as plain Python data with floats at `FLOAT_FORMAT` and NaN/inf as None.

    numpy scalars and arrays, tuples and paths become numbers, lists and strings, so that JSON
    and YAML output do not depend on which type a stage happened to compute with.
    """
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [plain(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(format(value, FLOAT_FORMAT)) if math.isfinite(value) else None
    if isinstance(value, Path):
        return value.as_posix()
    return value


def write_json(path, data) -> Path:
    """JSON with sorted keys, two-space indent, fixed float precision, NaN written as null."""
    text = json.dumps(plain(data), indent=2, sort_keys=True, ensure_ascii=False, allow_nan=False)
    return write_text(path, text + "\n")


def write_yaml(path, data) -> Path:
    """YAML (safe subset) with sorted keys and fixed float precision."""
    text = yaml.safe_dump(plain(data), sort_keys=True, default_flow_style=None, allow_unicode=True, width=100)
    return write_text(path, text)


def not_found(hint: str) -> str:
    """The message of a missing file, with ``hint`` (e.g. which stage writes it) where there is one."""
    return f"file not found ({hint})" if hint else "file not found"


# Defaults of the checked readers, for files a stage reads (a session's own files have tighter
# limits, session/limits.py): far above any real session's, far below what would exhaust memory.
MAX_READ_BYTES = 256 * 2**20
MAX_YAML_VALUES = 1_000_000
_KINDS = {
    stat.S_IFDIR: "a folder",
    stat.S_IFIFO: "a FIFO",
    stat.S_IFCHR: "a device",
    stat.S_IFBLK: "a device",
    stat.S_IFSOCK: "a socket",
}


def check_regular_file(path, max_bytes: int = MAX_READ_BYTES) -> None:
    """`SessionError` unless ``path`` is a regular file of at most ``max_bytes``, found by ``os.stat``
    without opening it: opening a FIFO blocks until someone writes to it, a device may never end."""
    try:
        _check_regular(path, os.stat(path), max_bytes)
    except FileNotFoundError:
        raise SessionError(path, "file not found") from None
    except OSError as exc:
        raise SessionError(path, f"cannot read ({exc.strerror})") from None


def read_regular(path, max_bytes: int = MAX_READ_BYTES) -> bytes:
    """The bytes of ``path`` if it is a regular file of at most ``max_bytes``, else `SessionError`
    (`check_regular_file`, then again on the descriptor, opened without blocking)."""
    check_regular_file(path, max_bytes)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise SessionError(path, "file not found") from None
    except OSError as exc:
        raise SessionError(path, f"cannot read ({exc.strerror})") from None
    with os.fdopen(fd, "rb") as fh:
        _check_regular(path, os.fstat(fd), max_bytes)
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise SessionError(path, _too_big(len(data), max_bytes))
    return data


def _check_regular(path, found: os.stat_result, max_bytes: int) -> None:
    if not stat.S_ISREG(found.st_mode):
        raise SessionError(path, f"is {_KINDS.get(stat.S_IFMT(found.st_mode), 'a special file')}, not a regular file")
    if found.st_size > max_bytes:
        raise SessionError(path, _too_big(found.st_size, max_bytes))


def _too_big(size: int, max_bytes: int) -> str:
    return f"{size} bytes, more than the {max_bytes} bytes this file may have (docs/robustness.md, limits)"


class _LimitedLoader(yaml.SafeLoader):
    """`yaml.SafeLoader` that refuses documents of more than ``max_values`` values once aliases are
    expanded: PyYAML shares an aliased value, but whatever walks the result (the schema check,
    `plain`) visits every copy, so a few hundred bytes of nested aliases can cost gigabytes."""

    max_values = MAX_YAML_VALUES

    def get_single_node(self):
        node = super().get_single_node()
        if node is not None and _expanded_values(node, self.max_values) > self.max_values:
            raise _TooManyValues(self.max_values)
        return node


class _TooManyValues(Exception):
    pass


def _expanded_values(root, limit: int) -> int:
    """Values (scalars and collections) of the node graph with every alias expanded, counted up to
    just past ``limit``; a recursive alias counts as more than any limit. Each node is visited
    once (a shared node's count is reused), so a bomb costs no more than its text."""
    sizes, open_nodes, stack = {}, set(), [(root, False)]
    while stack:
        node, children_done = stack.pop()
        children = _children(node)
        if children_done:
            open_nodes.discard(id(node))
            sizes[id(node)] = min(1 + sum(sizes[id(c)] for c in children), limit + 1)
        elif id(node) not in sizes:
            if any(id(c) in open_nodes for c in children) or id(node) in {id(c) for c in children}:
                return limit + 1
            open_nodes.add(id(node))
            stack.append((node, True))
            stack.extend((c, False) for c in children if id(c) not in sizes)
    return sizes[id(root)]


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [item for pair in node.value for item in pair]
    return node.value if isinstance(node, yaml.SequenceNode) else []


def read_yaml(path, max_bytes: int = MAX_READ_BYTES, max_values: int = MAX_YAML_VALUES):
    """Safe YAML load with the file (and, where YAML says, the line) named in any error.

    Only a regular file of at most ``max_bytes`` is read (`read_regular`), and a document of more
    than ``max_values`` values once its aliases are expanded is refused before it is built.
    """
    data = read_regular(path, max_bytes)
    try:
        loader = _LimitedLoader(data.decode("utf-8"))
        loader.max_values = max_values
        try:
            return loader.get_single_data()
        finally:
            loader.dispose()
    except _TooManyValues:
        raise SessionError(
            path, f"more than {max_values} values once its YAML aliases are expanded (an alias bomb?); refused"
        ) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        row = mark.line + 1 if mark is not None else None
        raise SessionError(path, f"not valid YAML ({getattr(exc, 'problem', exc)})", row) from None
    except UnicodeDecodeError:
        raise SessionError(path, "not a UTF-8 text file") from None
    except (ValueError, OverflowError, RecursionError) as exc:  # e.g. a date like 2009-13-45
        raise SessionError(path, f"not valid YAML ({exc})") from None


def read_json(path, hint: str = ""):
    """The JSON document at ``path``; a missing file or bad JSON is a `SessionError` (with the line)."""
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except FileNotFoundError:
        raise SessionError(path, not_found(hint)) from None
    except json.JSONDecodeError as exc:
        raise SessionError(path, f"not valid JSON ({exc.msg})", exc.lineno) from None
