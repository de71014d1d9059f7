"""Readings paired with the wrong images are named before every view is called inconsistent
(spotcal.detect.pairing, issue 29): shifted by one pose, or rows in file-name order."""

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from scipy.spatial.transform import Rotation

from spotcal.core.errors import SessionError
from spotcal.core.transforms import Transform
from spotcal.detect.numbering import TOLERANCE_DEG, consistent_across_views
from spotcal.detect.pairing import check_pairing, name_order

POSES = 12


def session_of(readings, files):
    """What check_pairing reads of a session: its rows (one frame a pose) and their readings."""
    frames = pd.DataFrame({"frame": range(len(files)), "pose": range(len(files)), "file": files})
    effector = [Transform.from_rotation_translation(r, np.zeros(3), "effector", "base") for r in readings]
    return SimpleNamespace(frames=frames, effector_in_base=effector, folder=Path("s"))


def views_of(truth, seed=0):
    """Board rotations as a fixed camera sees a board on the effector: A · E_i · B (the angles
    between two views' rotations are those between their readings, whatever A and B)."""
    a, b = Rotation.random(2, random_state=seed).as_matrix()
    return np.array([a @ e @ b for e in truth])


def check(readings, board, files):
    rows = list(range(len(files)))
    agree = consistent_across_views(board, readings, False)[1] <= TOLERANCE_DEG
    check_pairing(session_of(readings, files), rows, board, agree, False)


TRUTH = Rotation.random(POSES, random_state=1).as_matrix()
PADDED = [f"frames/{i:04d}.png" for i in range(POSES)]


def test_readings_as_read_pass():
    check(TRUTH, views_of(TRUTH), PADDED)


def test_readings_one_pose_late_are_named_at_the_first_row():
    late = np.concatenate([TRUTH[1:], TRUTH[:1]])  # row i holds the reading of pose i + 1
    with pytest.raises(SessionError, match=r"[01] of 12 views agree .* 11 of 11 when each image belongs to") as e:
        check(late, views_of(TRUTH), PADDED)
    assert e.value.row == 1 and "the pose before it: move every reading one pose later" in e.value.message


def test_rows_in_file_name_order_are_named_with_two_files_out_of_order():
    names = sorted(f"frames/frame_{i}.png" for i in range(POSES))  # frame_10 before frame_2
    taken = np.array([int(n.split("_")[1].split(".")[0]) for n in names])
    board = views_of(TRUTH[taken])  # row i shows image number taken[i]; its reading is TRUTH[i]
    with pytest.raises(SessionError, match=r"in file-name order \(frames/frame_11.png before frames/frame_2.png\)"):
        check(TRUTH, board, names)


def test_one_bad_reading_is_not_called_a_pairing():
    wrong = TRUTH.copy()
    wrong[4] = Rotation.random(random_state=9).as_matrix()
    check(wrong, views_of(TRUTH), PADDED)


def test_the_name_order_is_the_rank_of_each_image_number():
    assert name_order(["f_0.png", "f_1.png", "f_10.png", "f_2.png"]).tolist() == [0, 1, 3, 2]
    assert name_order(PADDED) is None  # already in order
    assert name_order(["a.png", "f_1.png"]) is None and name_order(["f_1.png", "g_1.png"]) is None
