"""The one writer of session folders (session/write.py): what it writes, in either form."""

import pandas as pd

from spotcal.session.write import write_session_files

POSES = pd.DataFrame({"frame": [0], "pose": [0], "file": ["frames/0000.png"], "x": [0.1234567891234]})


def test_files_are_written_as_the_stages_write_theirs_unless_asked_to_keep_them_as_given(tmp_path):
    document = {"kind": "calibration", "format": "spotcal-session/1"}
    write_session_files(tmp_path / "a", document, POSES, {"notes.txt": "hello\n", "truth.yaml": {"b": 1, "a": 2}})
    assert (tmp_path / "a" / "session.yaml").read_text() == "{format: spotcal-session/1, kind: calibration}\n"
    assert (tmp_path / "a" / "poses.csv").read_text().splitlines()[1] == "0,0,frames/0000.png,0.1234567891"
    assert (tmp_path / "a" / "truth.yaml").read_text() == "{a: 2, b: 1}\n"
    assert (tmp_path / "a" / "notes.txt").read_text() == "hello\n"
    write_session_files(tmp_path / "b", document, POSES, as_given=True)  # the simulator's form
    assert (tmp_path / "b" / "session.yaml").read_text() == "{kind: calibration, format: spotcal-session/1}\n"
    assert (tmp_path / "b" / "poses.csv").read_text().splitlines()[1] == "0,0,frames/0000.png,0.123456789"


def test_only_the_files_given_are_written(tmp_path):
    write_session_files(tmp_path, extra={"import_report.txt": "read 3 lines\n"})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["import_report.txt"]
