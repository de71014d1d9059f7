"""spotcal.core.tables: the CSV tables' fixed format and the checked reader's messages."""

import numpy as np
import pandas as pd
import pytest

from spotcal.core import tables
from spotcal.core.errors import SessionError


def test_csv_formats_floats_and_blanks_missing_values(tmp_path):
    table = pd.DataFrame({"frame": [0, 1], "u1": [1 / 3, np.nan], "status": ["ok", "unreadable"]})
    text = tables.write_csv(tmp_path / "frames.csv", table).read_bytes()
    assert text == b"frame,u1,status\n0,0.3333333333,ok\n1,,unreadable\n"


def test_checked_csv_names_the_file_and_what_is_wrong(tmp_path):
    path = tmp_path / "frames.csv"
    with pytest.raises(SessionError, match=r"frames\.csv: file not found \(run detect\)$"):
        tables.read_csv_checked(path, ["frame"], "run detect")
    path.write_text("frame,u1\n0,1\n")
    with pytest.raises(SessionError, match=r"frames\.csv: missing column\(s\) v1, pose$"):
        tables.read_csv_checked(path, ["frame", "v1", "pose"])
    path.write_bytes(b"frame\n\xff\xfe\n")
    with pytest.raises(SessionError, match="malformed CSV"):
        tables.read_csv_checked(path, ["frame"])
    path.write_text("frame, u1\n0, 1\n")
    assert list(tables.read_csv_checked(path, ["u1"], skipinitialspace=True)["u1"]) == [1]
