"""The thesis analysis (`thesis_analysis`) on small rendered sessions: every file it writes and its manifest.

The calibration it reads is an engine-like calibration.json made here from the truth (the engine's
fields: camera_in_base, plate_in_effector, method, methods[method].poses_used), so these tests do
not depend on which engine wrote it."""

import json
import shutil

import pandas as pd
import pytest
import yaml

from spotcal.detect.stage import detect
from spotcal.paths import rule_files
from spotcal.problems import EXIT_BAD_INPUT, read_problems
from spotcal.session.truth import load_truth
from spotcal.thesis.metrics import INCREMENTAL_COLUMNS
from spotcal.thesis.stage import thesis_analysis

THESIS_METHODS = ["method1_pose_based", "method2_point_pairs", "method3_centres_pnp"]
KEPT = [0, 1, 2, 3, 4, 5, 7, 8]  # pose 6 left out, as if the engine had rejected it


def files(session, results, **more):
    """The keyword paths of a thesis rule (the integrator's workflow/rules names them)."""
    return {
        "session_yaml": session / "session.yaml",
        "frames": results / "frames.csv",
        "positions": results / "positions.csv",
        "pose_positions": results / "pose_positions.csv",
        "figures": results / "thesis_figures.json",
        **more,
    }


def engine_like_calibration(session, path, name="lab"):
    """calibration.json with the engine's fields, the answer the truth's."""
    truth = load_truth(session)
    entry = {"camera_in_base": truth.camera_in_base.matrix.tolist(), "rms_reprojection_px": 0.1, "poses_used": KEPT}
    document = {
        "session": name,
        "camera_in_base": truth.camera_in_base.matrix.tolist(),
        "plate_in_effector": truth.plate_in_effector.matrix.tolist(),
        "method": "maximum_likelihood",
        "methods": {"maximum_likelihood": entry},
    }
    path.write_text(json.dumps(document))
    return path


@pytest.fixture(scope="module")
def lab(make_session, tmp_path_factory):
    session = make_session("lab", 5, poses=9, frames=3)
    results = tmp_path_factory.mktemp("thesis") / "lab"
    detect(**{**rule_files("detect", session, results), "figures": None})
    calibration = engine_like_calibration(session, results / "calibration.json")
    written = thesis_analysis(
        **files(session, results),
        incremental=results / "incremental.csv",
        thesis=results / "thesis.json",
        calibration=calibration,
        truth=[session / "truth.yaml", session / "truth_dots.csv"],
    )
    return session, results, written


def test_a_calibration_session_gets_every_file_and_one_manifest(lab):
    _, results, written = lab
    names = ["positions.csv", "pose_positions.csv", "incremental.csv", "thesis.json", "thesis_figures.json"]
    assert sorted(p.name for p in written) == sorted(names)
    manifest = json.loads((results / "thesis_figures.json").read_text())
    assert [m["file"] for m in manifest] == [
        "plots/localise_accuracy.png",
        "plots/fig22_positions.png",
        "plots/fig23_drift.png",
        "plots/fig24_errors.png",
        "plots/fig25_error_vs_position.png",
    ]
    assert all((results / m["file"]).stat().st_size > 0 and m["title"] and m["caption"] for m in manifest)
    for table in ("table1_errors", "table1_methods", "fig25_error_vs_position", "thesis_accuracy", "localise_accuracy"):
        assert len(pd.read_csv(results / "tables" / f"{table}.csv")), table


def test_methods_1_to_3_run_on_the_poses_the_engine_kept(lab):
    _, results, _ = lab
    thesis = json.loads((results / "thesis.json").read_text())
    assert sorted(thesis["methods"]) == THESIS_METHODS and thesis["poses_used"] == KEPT
    assert all(m["poses_used"] == KEPT for m in thesis["methods"].values())
    assert thesis["recommended"]["method"] == "maximum_likelihood"
    steps = pd.read_csv(results / "incremental.csv")
    assert list(steps.columns) == INCREMENTAL_COLUMNS and steps["poses"].tolist() == list(range(4, len(KEPT) + 1))
    assert thesis["incremental"]["err_tot_m"] == pytest.approx(steps["err_tot_m"].iloc[-1])
    for name in THESIS_METHODS:  # a few millimetres from the truth on 8 poses
        assert thesis["accuracy"][name]["translation_error_mm"] < 20
    table = pd.read_csv(results / "tables" / "table1_methods.csv")
    assert table["method"].tolist() == [*THESIS_METHODS, "maximum_likelihood"]
    assert table["source"].tolist() == ["thesis.json"] * 3 + ["calibration.json"]
    accuracy = pd.read_csv(results / "tables" / "thesis_accuracy.csv")
    assert accuracy["estimator"].tolist() == THESIS_METHODS


def test_a_pose_the_engine_used_but_frames_csv_lacks_is_refused(lab, tmp_path):
    session, results, _ = lab
    calibration = json.loads((results / "calibration.json").read_text())
    calibration["methods"]["maximum_likelihood"]["poses_used"] = [*KEPT, 42]
    (tmp_path / "calibration.json").write_text(json.dumps(calibration))
    shutil.copy(results / "frames.csv", tmp_path / "frames.csv")
    with pytest.raises(SystemExit) as stop:
        thesis_analysis(
            **files(session, tmp_path),
            incremental=tmp_path / "incremental.csv",
            thesis=tmp_path / "thesis.json",
            calibration=tmp_path / "calibration.json",
        )
    assert stop.value.code == EXIT_BAD_INPUT
    [problem] = read_problems(tmp_path / "problems.csv")
    assert problem.stage == "thesis" and "uses pose 42" in problem.message


@pytest.fixture(scope="module")
def dot_search(make_session, tmp_path_factory):
    session = make_session("dot_search", 22, poses=2, frames=3)
    results = tmp_path_factory.mktemp("thesis") / "dot_search"
    detect(**{**rule_files("detect", session, results), "figures": None})
    return session, results


def test_a_dot_search_gets_table_2_with_the_named_calibration(lab, dot_search):
    (_, lab_results, _), (session, results) = lab, dot_search
    assert yaml.safe_load((session / "session.yaml").read_text())["calibration"] == "lab"
    written = thesis_analysis(**files(session, results), named_calibration=[lab_results / "calibration.json"])
    assert sorted(p.name for p in written) == ["pose_positions.csv", "positions.csv", "thesis_figures.json"]
    table = pd.read_csv(results / "tables" / "table2_dot_search.csv")
    assert len(table) == 2 and (table["dp_m"] < 0.03).all()  # ruler ±0.5 cm, thesis Table 2: 1-2.5 cm
    manifest = json.loads((results / "thesis_figures.json").read_text())
    assert [m["file"] for m in manifest] == ["plots/table2_dot_search.png"]
    assert not (results / "thesis.json").exists() and not (results / "incremental.csv").exists()


def test_a_dot_search_naming_no_calibration_of_the_run_says_so(dot_search, tmp_path):
    session, results = dot_search
    with pytest.raises(SystemExit) as stop:
        thesis_analysis(
            **{**files(session, results), "figures": tmp_path / "thesis_figures.json"}, named_calibration=[]
        )
    assert stop.value.code == EXIT_BAD_INPUT
    [problem] = read_problems(tmp_path / "problems.csv")
    assert problem.message.startswith("calibration: 'lab' is not a calibration session of this run")
