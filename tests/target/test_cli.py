"""``spotcal target``: the files it writes, the target read from a session, and what it refuses."""

import pytest
import yaml

from spotcal.cli import main
from spotcal.session.model import Plate
from spotcal.target.spec import block_text, checked_target, spec_from_session

CHARUCO = {"type": "charuco", "pattern": [5, 3], "square": 0.025, "marker": 0.018, "dictionary": "DICT_4X4_50"}


def test_writes_pdf_and_svg_beside_out(tmp_path, capsys):
    assert (
        main(["target", str(tmp_path / "board.pdf"), "--type", "circles", "--pattern", "7", "5", "--spacing", "0.02"])
        == 0
    )
    assert (tmp_path / "board.pdf").is_file() and (tmp_path / "board.svg").is_file()
    assert "print at 100 %" in capsys.readouterr().out


def test_target_from_a_session_yaml(tmp_path):
    folder = tmp_path / "rig"
    folder.mkdir()
    doc = {"format": "spotcal-session/2", "setup": "eye_in_hand", "target": {**CHARUCO, "mount_known": False}}
    (folder / "session.yaml").write_text(yaml.safe_dump(doc))
    spec, setup = spec_from_session(folder)
    assert (spec, setup) == (CHARUCO, "eye_in_hand")
    assert main(["target", str(tmp_path / "out"), "--session", str(folder)]) == 0
    assert (tmp_path / "out.svg").is_file()


def test_a_format_1_session_prints_its_plate(tmp_path):
    (tmp_path / "session.yaml").write_text("format: spotcal-session/1\nplate: {side: 0.08}\n")
    spec, _ = spec_from_session(tmp_path)
    assert spec == {"type": "four_dots", "side": 0.08}
    assert checked_target(spec).points_m[0, 0] == pytest.approx(Plate(side_m=0.08).dots_in_plate_m[0, 0])


def test_the_block_to_paste_loads_as_the_same_target():
    doc = yaml.safe_load(block_text(CHARUCO, "eye_to_hand"))
    assert doc["target"] == CHARUCO and doc["setup"] == "eye_to_hand"


@pytest.mark.parametrize(
    "args, message",
    [
        (["--type", "chessboard", "--pattern", "9", "6", "--square", "0.05"], "choose --paper A1"),
        (["--type", "chessboard", "--pattern", "9", "6"], "a chessboard target needs square"),
        (
            [
                "--type",
                "charuco",
                "--pattern",
                "5",
                "3",
                "--square",
                "0.02",
                "--marker",
                "0.03",
                "--dictionary",
                "DICT_4X4_50",
            ],
            "not smaller than the square",
        ),
        (["--type", "chessboard", "--pattern", "6", "6", "--square", "0.02"], "cols != rows"),
        (["--type", "four_dots", "--setup", "eye_in_hand"], "eye_to_hand only"),
    ],
)
def test_refusals_say_why_without_a_traceback(tmp_path, capsys, args, message):
    assert main(["target", str(tmp_path / "t"), *args]) == 2
    assert message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_a_points_target_is_refused(tmp_path, capsys):
    (tmp_path / "session.yaml").write_text("format: spotcal-session/2\ntarget: {type: points, points: p.csv}\n")
    assert main(["target", str(tmp_path / "t"), "--session", str(tmp_path)]) == 2
    assert "prints only boards" in capsys.readouterr().err
