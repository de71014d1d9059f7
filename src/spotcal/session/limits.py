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
from ..core.io import MAX_READ_BYTES, check_regular_file
from ..core.tables import read_csv_checked

MIB = 2**20
MAX_SESSION_YAML_BYTES = 1 * MIB  # a hand-written settings file is a few kB
MAX_SESSION_YAML_VALUES = 100_000  # values once YAML aliases are expanded; a real one has ~100
MAX_SPOTS_CFG_BYTES = 1 * MIB
MAX_POSES_CSV_BYTES = 64 * MIB  # 100 000 rows of 16 pose or joint columns are ~20 MB
MAX_FRAMES = 100_000  # rows of poses.csv: 300 poses x 333 frames (thesis: 17 x 10)
# distinct pose ids: the calibration's cost grows with the square of the poses and more (its
# leave-one-pose-out refits; 100 poses took 66 s CPU, 300 over 800 s, docs/workflow.md
# "Speed"); 300 is what the engine is to calibrate within 5 minutes, six times jin2023's 51 poses
MAX_POSES = 300
MAX_URDF_BYTES = 16 * MIB
MAX_TRUTH_BYTES = 256 * MIB  # truth.yaml and truth_dots.csv of a simulated session of MAX_FRAMES frames
MAX_TRUTH_VALUES = 10_000_000
MAX_FRAME_BYTES = 256 * MIB  # one image file
MAX_FRAME_PIXELS = 50_000_000  # width x height of a frame and of the camera (a 45-Mpx sensor fits)
MAX_ID = 2**53  # frame and pose ids: whole numbers a float64 holds exactly, |id| < 2**53
MAX_OBSERVATIONS_BYTES = 256 * MIB  # observations.csv: 10**7 rows of ~25 bytes
MAX_OBSERVATIONS = 10_000_000  # its rows: 100 000 frames of a 100-point board
MAX_TARGET_POINTS_BYTES = 16 * MIB
MAX_TARGET_POINTS = 100_000  # rows of target_points.csv (a large ChArUco board has ~1000)
MAX_LAB_M = 100.0  # |x|, |y|, |z| of a point or an arm position, metres: no lab is larger (mm as m is 1000x)
PIXEL_MARGIN = 0.1  # a pixel may lie this fraction of the image's width (height) beyond its edges
MAX_PIXEL = 1_000_000  # |u|, |v| where no image size is known: beyond any sensor's side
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


def named_file(folder, name, key: str | None = None, max_bytes: int = MAX_READ_BYTES) -> Path:
    """``folder/name``, a file the session names, if it is a regular file of at most ``max_bytes``
    inside the session folder (`session_file`, then `spotcal.core.io.check_regular_file`: ``os.stat``
    only, so a FIFO is never opened), else `SessionError`.

    The one check of every file a session names (poses.csv, observations.csv, target_points.csv,
    a URDF; frames through `spotcal.session.frames.frame_problem`), before any reader, ours or a
    library's, opens it. ``key``: the session.yaml key that names the file; its errors then name
    session.yaml and the key (``observations: 'o.csv': is a FIFO, not a regular file``).
    """
    try:
        path = session_file(folder, name)
        check_regular_file(path, max_bytes)
    except SessionError as exc:
        if key is None:
            raise
        raise SessionError(Path(folder) / "session.yaml", f"{key}: {str(name)!r}: {exc.message}") from None
    return path


def read_named_table(
    path, columns, max_bytes: int, max_rows: int, rows: str = "rows", hint: str = "", empty: str = "", **read_csv_kwargs
) -> pd.DataFrame:
    """The CSV file ``path`` a session names (checked by `named_file`), read without blocking
    (`spotcal.core.tables.read_csv_checked`: a regular file of at most ``max_bytes``) with every one
    of ``columns`` and at most ``max_rows`` rows (one row past the limit is parsed, not the rest;
    ``rows`` says what they are in the message)."""
    table = read_csv_checked(path, columns, hint, max_bytes, empty, nrows=max_rows + 1, **read_csv_kwargs)
    if len(table) > max_rows:
        raise SessionError(path, f"more than {max_rows} {rows}; the limit keeps a session's analysis within hours")
    return table


def shown(value) -> str:
    """A cell as the user wrote it: pandas has already turned both '' and 'nan' into NaN."""
    if isinstance(value, str):
        return repr(value)
    return "empty or NaN" if pd.isna(value) else str(value)


def check_numbers(table: pd.DataFrame, columns, path, bounds=None, allow_missing: bool = False) -> None:
    """Each of ``columns`` as finite floats, in place, else `SessionError` at the first bad row (from 1).

    ``bounds``: {column: (low, high, why)} for values that must also lie in range (``why`` says
    whose range, e.g. "a lab's size"); ``allow_missing``: an empty cell stays NaN.
    """
    for col in columns:
        numbers = pd.to_numeric(table[col], errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(numbers) & ~(allow_missing & table[col].isna().to_numpy())
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise SessionError(path, f"column '{col}' is {shown(table[col].iloc[row])}, not a finite number", row + 1)
        if bounds and col in bounds:
            low, high, why = bounds[col]
            outside = (numbers < low) | (numbers > high)
            if outside.any():
                row = int(np.flatnonzero(outside)[0])
                raise SessionError(
                    path, f"column '{col}' is {numbers[row]:g}, outside {low:g}..{high:g} ({why})", row + 1
                )
        table[col] = numbers


def lab_bounds(columns) -> dict:
    """`check_numbers` bounds of coordinates in metres: within `MAX_LAB_M`."""
    why = f"metres; no lab is larger than {MAX_LAB_M:g} m: millimetres given as metres?"
    return {col: (-MAX_LAB_M, MAX_LAB_M, why) for col in columns}


def pixel_bounds(size: tuple[int, int] | None) -> dict:
    """`check_numbers` bounds of pixels u, v: the image of ``size`` (width, height) and
    `PIXEL_MARGIN` around it, or within ±`MAX_PIXEL` where the size is not known."""
    if size is None:
        why = "pixels; no image is that large"
        return {"u": (-MAX_PIXEL, MAX_PIXEL, why), "v": (-MAX_PIXEL, MAX_PIXEL, why)}
    width, height = size
    why = f"pixels of the {width}x{height} image and {PIXEL_MARGIN:.0%} around it"
    return {
        axis: (-PIXEL_MARGIN * side, (1 + PIXEL_MARGIN) * side, why) for axis, side in (("u", width), ("v", height))
    }


def optional_session_file(folder, name) -> Path | None:
    """`session_file` for a file a session may leave out: None when nothing is there (a link to
    nothing counts as something: the reader says it is not found)."""
    path = Path(folder) / name
    return session_file(folder, name) if os.path.lexists(path) else None


def check_pose_count(table: pd.DataFrame, path) -> None:
    """poses.csv (read within `MAX_FRAMES` rows by `read_named_table`) within `MAX_POSES` pose ids."""
    poses = table["pose"].nunique()
    if poses > MAX_POSES:
        raise SessionError(
            path,
            f"{poses} distinct poses, more than the limit of {MAX_POSES}: the calibration's time grows with the "
            "square of the poses, and 15-50 poses turned about two axes fix a camera; keep a well-spread subset",
        )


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
