"""The stages' CSV tables: `write_csv` (through `spotcal.core.io`'s atomic writer, floats at
`FLOAT_FORMAT`) and `read_csv_checked`. Apart from `spotcal.core.io` so that a job that writes no
table (the export) does not import pandas, a third of a second of its start-up.
"""

from __future__ import annotations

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


def read_csv_checked(path, required_columns, hint: str = "", **read_csv_kwargs) -> pd.DataFrame:
    """``path`` as a table that has every one of ``required_columns``, else `SessionError`.

    ``hint`` says what to do when the file is missing (e.g. which stage writes it);
    ``read_csv_kwargs`` go to `pandas.read_csv`.
    """
    try:
        table = pd.read_csv(path, **read_csv_kwargs)
    except FileNotFoundError:
        raise SessionError(path, not_found(hint)) from None
    except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise SessionError(path, f"malformed CSV ({str(exc).strip()})") from None
    missing = [c for c in required_columns if c not in table.columns]
    if missing:
        raise SessionError(path, f"missing column(s) {', '.join(missing)}")
    return table
