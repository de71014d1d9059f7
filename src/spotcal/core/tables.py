"""The stages' CSV tables: `write_csv` (through `spotcal.core.io`'s atomic writer, floats at
`FLOAT_FORMAT`) and `read_csv_checked`. Apart from `spotcal.core.io` so that a job that writes no
table (the export) does not import pandas, a third of a second of its start-up.
"""

from __future__ import annotations

from io import BytesIO
from pathlib import Path

import pandas as pd

from . import io
from .errors import SessionError
from .io import FLOAT_FORMAT, not_found


def write_csv(path, table: pd.DataFrame) -> Path:
    """CSV without the index; floats at `FLOAT_FORMAT`, missing values as empty fields.

    Row order is the caller's: sort the table by its key columns first.
    """
    text = table.to_csv(index=False, float_format=f"%{FLOAT_FORMAT}", lineterminator="\n")
    return io.write_text(path, text)  # the one writer (tests interrupt it there)


def read_csv_checked(
    path, required_columns, hint: str = "", max_bytes: int = io.MAX_READ_BYTES, empty: str = "", **read_csv_kwargs
) -> pd.DataFrame:
    """``path`` as a table that has every one of ``required_columns``, else `SessionError`.

    Only a regular file of at most ``max_bytes`` is read (`spotcal.core.io.read_regular`: a FIFO
    or a folder is refused by name, never opened to block or fail); ``hint`` says what to do when
    it is missing (e.g. which stage writes it), ``empty`` what it should hold when it is empty;
    ``read_csv_kwargs`` go to `pandas.read_csv`.
    """
    try:
        data = io.read_regular(path, max_bytes)
    except SessionError as exc:
        if exc.message == "file not found":
            raise SessionError(path, not_found(hint)) from None
        raise
    try:
        table = pd.read_csv(BytesIO(data), **read_csv_kwargs)
    except pd.errors.EmptyDataError as exc:
        message = f"empty file: expected {empty}" if empty else f"malformed CSV ({str(exc).strip()})"
        raise SessionError(path, message) from None
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise SessionError(path, f"malformed CSV ({str(exc).strip()})") from None
    missing = [c for c in required_columns if c not in table.columns]
    if missing:
        raise SessionError(path, f"missing column(s) {', '.join(missing)}")
    return table


def dots_as_rows(table: pd.DataFrame, kept: list[str], per_dot: dict[str, str], dots: int = 4) -> pd.DataFrame:
    """One row per dot of every row of ``table`` (the four-dot plate's tables: a column per dot and
    quantity, ``u1..u4``): its ``kept`` columns, ``point`` (dot k as point k - 1, as the detector
    numbers them) and, for each ``per_dot`` name, the column its pattern names for the dot
    (``{k}``, from 1); dot after dot, each in the table's order."""
    parts = [
        pd.DataFrame(
            {
                **{name: table[name] for name in kept},
                "point": k,
                **{name: table[pattern.format(k=k + 1)] for name, pattern in per_dot.items()},
            }
        )
        for k in range(dots)
    ]
    return pd.concat(parts, ignore_index=True)
