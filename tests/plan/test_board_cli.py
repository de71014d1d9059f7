"""`spotcal plan` on a session of a board (issue 27): a rendered ChArUco eye-in-hand twin session,
and the refusal where there is no arm to plan for."""

import pandas as pd
import pytest

from fixtures.boards import CAMERA, write_board_session
from fixtures.stages import calibrate_session
from spotcal.cli import main
from spotcal.core.io import read_json
from spotcal.problems import EXIT_BAD_INPUT


@pytest.mark.slow
def test_plan_on_a_charuco_eye_in_hand_session(make_session, tmp_path, capsys):
    folder = make_session("charuco", 1, poses=8, frames=1, setup="eye_in_hand")
    out = tmp_path / "results" / folder.name
    calibrate_session(folder, out, bootstrap=5)
    assert main(["plan", str(folder), "--results-dir", str(tmp_path / "results"), "--count", "3"]) == 0
    said = capsys.readouterr().out
    assert "camera_in_effector" in said and "URDF joint limits" in said
    table = pd.read_csv(out / "plan.csv")
    assert list(table["source"]) == ["session"] * 8 + ["plan"] * 3
    assert table.loc[table["source"] == "plan", "q1"].notna().all()
    assert (table["sigma_tx_mm"].diff().dropna() <= 1e-9).all()
    assert (out / "plots" / "plan_convergence.png").is_file()
    assert read_json(out / "plan_figures.json")


def test_plan_refuses_a_board_session_without_an_arm_to_plan_for(tmp_path, capsys):
    folder = tmp_path / "rig"
    write_board_session(folder, "chessboard", camera=CAMERA, frames=3)
    poses = pd.read_csv(folder / "poses.csv")
    poses[["frame", "pose", "file"]].assign(q1=0.1, q2=0.2).to_csv(folder / "poses.csv", index=False)
    with pytest.raises(SystemExit) as stop:
        main(["plan", str(folder), "--results-dir", str(tmp_path / "results")])
    assert stop.value.code == EXIT_BAD_INPUT
    assert "robot: {urdf: ...}" in capsys.readouterr().err
