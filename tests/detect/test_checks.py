"""The detect stage's checks of a session's input (issue 7): bad frames at their poses.csv row."""

from dataclasses import replace

import pandas as pd

from fixtures.small import small_session
from spotcal.detect.checks import check_detected_frames
from spotcal.problems import Recorder


def test_bad_detection_statuses_are_listed_at_their_poses_csv_row_ordinary_rejections_are_not(tmp_path):
    session = small_session(tmp_path / "s", poses=2)
    session = replace(session, frames=session.frames.iloc[::-1])  # poses.csv need not be in frame order
    frames = pd.DataFrame(
        {
            "frame": [0, 1, 2, 3],
            "file": ["f/a.png", "f/b.png", "f/c.png", "f/d.png"],
            "status": ["unreadable", "upside_down", "missing_red", "unreadable"],
        }
    )
    found = Recorder("detect")
    check_detected_frames(session, frames, found, named={4})  # frame 0: check_session_input gave its reason
    assert [(p.row, p.message.split(":")[0]) for p in found.problems] == [
        (3, "frame 1 (f/b.png)"),
        (1, "frame 3 (f/d.png)"),
    ]
    assert "upside down" in found.problems[0].message and found.problems[0].file.endswith("s/poses.csv")
