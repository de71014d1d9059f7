"""What a session may name and how big it may be (docs/robustness.md, "Limits and containment").

Every file a session names (session.yaml, spots.cfg, poses.csv, its frames, a URDF, truth.yaml,
truth_dots.csv) must be a regular file inside the session folder: a link is followed only when
it stays inside, and a FIFO or device is refused before anything opens it. Sizes and counts have
limits far above any real session's, so that a hostile or broken one is refused in seconds with
a message naming the limit instead of exhausting memory or running for hours.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pandas as pd

from ..core.errors import SessionError

MIB = 2**20
MAX_SESSION_YAML_BYTES = 1 * MIB  # a hand-written settings file is a few kB
MAX_SESSION_YAML_VALUES = 100_000  # values once YAML aliases are expanded; a real one has ~100
MAX_SPOTS_CFG_BYTES = 1 * MIB
MAX_POSES_CSV_BYTES = 64 * MIB  # 100 000 rows of 16 pose or joint columns are ~20 MB
MAX_FRAMES = 100_000  # rows of poses.csv: 1000 poses x 100 frames (thesis: 17 x 10)
MAX_POSES = 10_000  # distinct pose ids
MAX_URDF_BYTES = 16 * MIB
MAX_TRUTH_BYTES = 256 * MIB  # truth.yaml and truth_dots.csv of a simulated session of MAX_FRAMES frames
MAX_TRUTH_VALUES = 10_000_000
MAX_FRAME_BYTES = 256 * MIB  # one image file
MAX_FRAME_PIXELS = 50_000_000  # width x height of a frame and of the camera (a 45-Mpx sensor fits)
MAX_ID = 2**53  # frame and pose ids: whole numbers a float64 holds exactly, |id| < 2**53
NAME_PATTERN = re.compile(r"[A-Za-z0-9_-]+")
# Snakemake refuses a wildcard value that ends in this many copies of one part (its PeriodicWildcardError,
# snakemake.io.PeriodicityDetector: min_repeat=20), taking it for a rule that feeds on its own output
PERIODIC_REPEATS = 20


def periodic_suffix(name: str) -> str | None:
    """The shortest part that ``name`` ends with `PERIODIC_REPEATS` copies of, or None.

    Snakemake raises PeriodicWildcardError while it builds the DAG for any job with such a
    wildcard value (``cell1_run_00000000000000000000``: twenty '0's), which stops every session of
    the run before any job starts; this is its rule (a suffix ``(.+)\\1{19,99}$``), tested against it.
    """
    for length in range(1, len(name) // PERIODIC_REPEATS + 1):
        if name.endswith(name[-length:] * PERIODIC_REPEATS):
            return name[-length:]
    return None


def check_session_name(name: str, path=None) -> str:
    """``name`` if it is a valid session name (letters, digits, ``_``, ``-``, not ending in
    `PERIODIC_REPEATS` copies of one part), else `SessionError`.

    Names become folder names under results/ and Snakemake wildcards, so nothing else is allowed:
    no path separators, no ``..``, nothing a shell would interpret, nothing Snakemake refuses.
    """
    if not NAME_PATTERN.fullmatch(str(name)):
        raise SessionError(path or name, f"session name {str(name)!r} may only contain letters, digits, '_' and '-'")
    part = periodic_suffix(str(name))
    if part is not None:
        raise SessionError(
            path or name,
            f"session name {str(name)!r} ends in {part!r} repeated {PERIODIC_REPEATS} times or more, which "
            "Snakemake refuses in a wildcard (PeriodicWildcardError: it would stop every session of the run); "
            "rename the folder so that it ends otherwise (e.g. add '_a')",
        )
    return str(name)


def session_file(folder, name) -> Path:
    """``folder/name`` if it leads to a file inside the session folder, else `SessionError`.

    Links are resolved: one that leads out of the folder is refused without reading what it
    points to. Whether the file exists and is a regular file is for the reader to check
    (`spotcal.core.io.read_regular`), so that a missing file keeps its own message.
    """
    path = Path(folder) / name
    if "\0" in str(name):
        raise SessionError(Path(folder), f"file name {str(name)!r} contains a NUL character")
    root, target = Path(folder).resolve(), path.resolve()
    if target != root and root not in target.parents:
        # a plain relative name can only leave the folder through a link on the way
        plain = not Path(name).is_absolute() and ".." not in Path(name).parts
        kind = "a link to a file" if plain else "a file"
        raise SessionError(path, f"is {kind} outside the session folder; a session may only name its own files")
    return path


def optional_session_file(folder, name) -> Path | None:
    """`session_file` for a file a session may leave out: None when nothing is there (a link to
    nothing counts as something: the reader says it is not found)."""
    path = Path(folder) / name
    return session_file(folder, name) if os.path.lexists(path) else None


def check_frame_count(table: pd.DataFrame, path) -> None:
    """poses.csv within `MAX_FRAMES` rows and `MAX_POSES` pose ids."""
    if len(table) > MAX_FRAMES:
        raise SessionError(
            path, f"more than {MAX_FRAMES} rows (frames); the limit keeps a session's analysis within hours"
        )
    poses = table["pose"].nunique()
    if poses > MAX_POSES:
        raise SessionError(path, f"{poses} distinct poses, more than the limit of {MAX_POSES}")


def check_ids(values: pd.Series, column: str, path) -> pd.Series:
    """The whole-number ids of ``column`` (floats, finite) as int64, else `SessionError` at the first bad row.

    Ids beyond ±2**53 are refused: a float64 cannot tell such neighbours apart, and beyond the
    int64 range two different ids would become one.
    """
    numbers = values.to_numpy(dtype=float)
    fraction, huge = numbers != np.round(numbers), np.abs(numbers) >= MAX_ID
    if fraction.any():
        row = int(np.flatnonzero(fraction)[0])
        raise SessionError(path, f"column '{column}' must be a whole number, got {values.iloc[row]}", row + 1)
    if huge.any():
        row = int(np.flatnonzero(huge)[0])
        raise SessionError(
            path,
            f"column '{column}' is {values.iloc[row]}: ids must be whole numbers within ±2**53 (±{MAX_ID})",
            row + 1,
        )
    return values.astype(np.int64)


def check_pixels(width: int, height: int) -> str | None:
    """Why an image of ``width`` x ``height`` pixels is too large to decode, or None."""
    if width * height > MAX_FRAME_PIXELS:
        return f"{width}x{height} = {width * height} pixels, more than the limit of {MAX_FRAME_PIXELS}"
    return None
