"""The report library (spotcal.report) and the rendered notebook, on a hand-made results folder."""

import json
import re
from pathlib import Path

import pytest

from fixtures.reports import EXPORT_FILES, HOSTILE, KINDS, make_results
from spotcal.core.errors import SessionError
from spotcal.problems import Problem, record_problems
from spotcal.report import notebook
from spotcal.report.answerbox import answer_html
from spotcal.report.index import index_html, write_index
from spotcal.report.notebook import show_study, show_truth
from spotcal.report.results import (
    NOT_AVAILABLE,
    STUDY_DIR,
    SessionResults,
    frame_statuses,
    headline,
    manifests,
    truth_accuracy,
)


@pytest.fixture()
def mini(tmp_path):
    results, raw = make_results(tmp_path)
    return SessionResults.of("mini", results, raw)


def test_headline_numbers_come_from_the_stage_outputs(mini):
    h = headline(mini)
    assert (h["frames_ok"], h["frames_rejected"]) == (6, 2)
    assert h["camera_pose"] == "camera_in_base" and h["camera_position_m"] == pytest.approx([0.77, 0.0, 1.19])
    assert h["err_tot_mm"] == pytest.approx(19.9)  # the last step of Table 1's shape
    assert h["sigma_translation_mm"] == [0.4, 0.5, 0.9]
    assert h["poses_rejected"] == 1


def test_missing_stage_outputs_are_none_not_errors(tmp_path):
    h = headline(SessionResults.of("absent", tmp_path / "results", tmp_path / "raw"))
    assert h["frames_ok"] is None and h["camera_position_m"] is None and h["kind"] == "calibration"


def test_accuracy_against_truth(mini):
    acc = truth_accuracy(mini).set_index("quantity")["error"]
    assert acc["camera_in_base translation, pnp_centres"] == pytest.approx(1.0)  # mm
    assert acc["camera_in_base rotation, pnp_centres"] == pytest.approx(0.0, abs=1e-9)
    # dot 1 is 0.3 px off in every accepted frame, dots 2-4 exact: median 0, 95th percentile 0.3
    assert acc["dot centre, 95th percentile"] == pytest.approx(0.3)


def test_statuses_put_ok_first(mini):
    table = frame_statuses(mini.table("frames.csv"))
    assert table["status"].tolist()[0] == "ok" and table["frames"].sum() == 8


def test_manifest_with_a_file_outside_the_session_names_file_and_row(mini):
    path = mini.results_dir / "detect_figures.json"
    path.write_text(json.dumps([{"file": "plots/a.png", "title": "a"}, {"file": "../../x.png", "title": "b"}]))
    with pytest.raises(SessionError) as err:
        manifests(mini.results_dir)
    assert err.value.path == path and err.value.row == 2


def test_broken_manifest_json_is_a_session_error(mini):
    (mini.results_dir / "calibrate_figures.json").write_text("[{")
    with pytest.raises(SessionError, match="not valid JSON"):
        manifests(mini.results_dir)


def test_index_escapes_input_text_and_links_reports(mini, tmp_path):
    (mini.results_dir / "report.html").write_text("<html></html>")
    page = index_html([mini])
    assert 'href="mini/report.html"' in page and 'src="mini/plots/rig_thumbnail.png"' in page
    assert "<script" not in page


def _add_figure(mini, stage: str, file: str) -> None:
    from fixtures.reports import _png

    _png(mini.results_dir / file, 4)
    path = mini.results_dir / f"{stage}_figures.json"
    entries = json.loads(path.read_text()) if path.is_file() else []
    path.write_text(json.dumps([*entries, {"file": file, "title": f"{stage}: {file}"}]))


def _thumbnail_cell(page: str) -> str:
    return page[page.index('<tr id="session-') :].split("<td>")[1].split("</td>")[0]


def test_index_thumbnail_is_the_rig_drawn_for_its_size_and_links_the_report_and_the_full_figure(mini):
    (mini.results_dir / "report.html").write_text("<html></html>")
    cell = _thumbnail_cell(index_html([mini]))
    assert cell.startswith('<a href="mini/report.html"><img src="mini/plots/rig_thumbnail.png"')
    assert 'width="220"' in cell and 'alt="The rig: where the answer puts the camera"' in cell
    assert '<a class="small" href="mini/plots/rig.png">full size</a>' in cell


def _row(page: str, name: str) -> str:
    return page[page.index(f'<tr id="session-{name}">') :].split("</tr>")[0]


def test_the_index_row_gives_the_answer_at_its_precision_and_thesis_columns_only_to_the_plate(tmp_path):
    """Issue 28 item 3: mm and degrees ± 1σ, held-out median / p95, poses; err_tot only for four-dot sessions."""
    from fixtures.reports import make_board

    results, raw = make_results(tmp_path)
    make_board(tmp_path, "board", "eye_to_hand")
    sessions = [SessionResults.of(name, results, raw) for name in ("mini", "board")]
    for s in sessions:
        (s.results_dir / "report.html").write_text("<html></html>")
    page = index_html(sessions)
    plate, board = page.split('<h2 id="targets">')
    assert "err_tot" in plate and "err_tot" not in board and "dot search" not in page
    row = _row(page, "board")
    assert "x 770.00 ± 0.07, y 0.00 ± 0.14, z 1190.00 ± 0.11 mm" in row and "roll 180.000" in row
    assert "(1σ 0.005–0.008° about x, y, z)" in row
    assert "0.30 / 0.52 mm<br>0.46 / 0.73 px" in row and "3 used<br>1 rejected" in row
    assert 'data-status="warned"' in row and "Pose 2 moved the target by 4 mm" in row and HOSTILE not in page
    assert "770.0 ± 0.4" in _row(page, "mini") and "19.9 mm" in _row(page, "mini")
    strip = page[page.index('<nav class="strip">') :].split("</nav>")[0]
    assert 'data-session="mini"' in strip and 'data-session="board"' in strip and "1 ok, 1 warned" in page


def test_an_index_without_sessions_says_how_to_add_one():
    page = index_html([])
    assert "No session yet" in page and "make demo" in page and "docs/session-format.md" in page


def test_a_calibration_row_shows_its_validation_not_the_planner_curve(mini):
    """Issue 16: the lab row showed the planner's curve (the latest stage's figure)."""
    (mini.results_dir / "report.html").write_text("<html></html>")
    path = mini.results_dir / "calibrate_figures.json"
    path.write_text(json.dumps([e for e in json.loads(path.read_text()) if e["file"] != "plots/rig.png"]))
    _add_figure(mini, "plan", "plots/plan_convergence.png")
    assert 'src="mini/plots/calibrate.png"' in _thumbnail_cell(index_html([mini]))  # the planner's advice last
    _add_figure(mini, "calibrate", "plots/validation_per_pose.png")
    assert 'src="mini/plots/validation_per_pose.png"' in _thumbnail_cell(index_html([mini]))


def test_a_dot_search_row_shows_its_validation(tmp_path):
    """Issue 16: a static session's dot search (thesis Table 2) read "—" on the index."""
    results, raw = make_results(tmp_path, "search")
    search = SessionResults.of("search", results, raw)
    (raw / "search" / "session.yaml").write_text(
        json.dumps({"format": "spotcal-session/1", "kind": "static", "calibration": "lab"})
    )
    (search.results_dir / "calibration.json").unlink()
    (search.results_dir / "calibrate_figures.json").unlink()
    (search.results_dir / "incremental.csv").unlink()
    (search.results_dir / "report.html").write_text("<html></html>")
    (search.results_dir / "tables" / "table2_dot_search.csv").write_text(
        "pose,dx_m,dy_m,dz_m,dp_m\n0,0.001,0,0,0.001\n1,0,0.002,0,0.002\n2,0,0,0.004,0.004\n"
    )
    _add_figure(search, "dot_search", "plots/table2_dot_search.png")
    assert headline(search)["dot_search_mm"] == pytest.approx([2.0, 4.0])
    page = index_html([search])
    row = _row(page, "search")
    assert "Δp median 2.0 mm, largest 4.0 mm" in row and 'src="search/plots/table2_dot_search.png"' in row
    assert "the answer" not in page and "held-out" not in page  # no calibration of its own: no such columns


def test_rendered_report_shows_sections_without_code_and_escapes(rendered):
    page = (rendered / "mini" / "report.html").read_text()
    assert "from spotcal.report import notebook" not in page  # input cells hidden
    assert HOSTILE not in page and "&lt;script&gt;window.hostile" in page
    figures = re.findall(r'<img alt="([^"]*)"[^>]*src="data:image/png;base64', page)
    rig = "The rig: where the answer puts the camera"
    assert figures == [rig, "detect figure", rig, "calibrate figure", "thesis figure"]  # the box's, then stage order
    assert "Table 1: incremental calibration" in page and "not available" in page  # no localise stage here


def test_the_report_is_byte_identical_when_made_again(rendered, tmp_path):
    """Issue 15: no timestamps, durations or random cell ids in report.ipynb, hence report.html."""
    from spotcal.report.render import execute_notebook, render_html

    executed = rendered / "mini" / "report.ipynb"  # made again in its own place: papermill records the path
    before = executed.read_bytes()
    parameters = json.loads(before)["metadata"]["papermill"]["parameters"]
    execute_notebook(Path(__file__).resolve().parents[2] / "notebooks" / "report.py", executed, parameters)
    render_html(executed, tmp_path / "report.html")
    assert executed.read_bytes() == before
    assert (tmp_path / "report.html").read_bytes() == (rendered / "mini" / "report.html").read_bytes()
    cells = json.loads(before)["cells"]
    assert [c["id"] for c in cells] == [f"cell-{i}" for i in range(len(cells))]
    assert not re.search(r'"(start_time|end_time|duration|iopub\.[a-z_.]+)"', before.decode())


def test_the_index_lists_folders_that_are_not_analysed_with_why(mini):
    page = index_html([mini], {"bad name": f"skipped: session name {HOSTILE!r} may only contain letters"})
    row = page[page.index("<li>bad name") :].split("</li>")[0]
    assert "not analysed: skipped: session name" in row and HOSTILE not in page


def test_a_broken_results_file_is_named_on_the_index_not_a_crash(mini):
    (mini.results_dir / "detect_figures.json").write_text("{not json")
    (mini.results_dir / "report.html").write_text("<html></html>")
    page = index_html([mini])
    assert "problem:" in page and "detect_figures.json" in page and 'href="mini/report.html"' in page


def test_index_says_why_a_session_has_no_report(tmp_path):
    """Good session linked; broken one: the stage it failed at and its problems, escaped; absent: not run yet."""
    results, raw = make_results(tmp_path, "good")
    (results / "good" / "report.html").write_text("<html></html>")
    (results / "broken").mkdir()
    record_problems(
        results / "broken" / "problems.csv",
        "detect",
        [Problem("raw/broken/poses.csv", 4, "detect", f"column 'q3' is {HOSTILE}")],
    )
    write_index(results / "index.html", ["absent", "broken", "good"], results, raw)
    page = (results / "index.html").read_text()
    assert 'href="good/report.html"' in page and "report.html" not in page.replace('href="good/report.html"', "")
    broken = _row(page, "broken")
    assert "<td>broken</td><td colspan" in broken and 'data-status="failed"' in broken
    assert "failed</span> at detect" in broken and "raw/broken/poses.csv</code>, row 4" in broken
    assert HOSTILE not in page and "column &#x27;q3&#x27; is &lt;script&gt;" in page
    assert 'data-status="pending"' in _row(page, "absent") and "not run yet" in _row(page, "absent")


def test_a_warning_keeps_the_report_a_failure_shows_over_an_old_one(mini):
    (mini.results_dir / "report.html").write_text("<html></html>")
    record_problems(mini.results_dir / "problems.csv", "detect", [Problem("poses.csv", 2, "detect", "frame 1: glare")])
    page = index_html([mini])
    assert '<a href="mini/report.html">mini</a>' in page and 'data-status="failed"' not in page  # a warning only
    record_problems(
        mini.results_dir / "problems.csv", "localise", [Problem("frames.csv", None, "localise", "no frames")]
    )
    page = index_html([mini])
    assert "failed</span> at localise" in page and '(<a href="mini/report.html">previous report</a>)' in page
    assert "<code>frames.csv</code>: no frames" in page and "frame 1: glare" in page


def test_a_stage_that_stopped_is_named_not_the_one_before_it_in_its_job_that_warned(mini):
    """The calibration job runs the planner after the calibration (spotcal.jobs): where the planner
    stops, Snakemake removes the calibration's manifest too, and its warnings are no failure."""
    for removed in ("calibrate", "thesis", "plan"):  # every manifest of the failed job
        (mini.results_dir / f"{removed}_figures.json").unlink(missing_ok=True)
    warned = Problem("poses.csv", None, "calibrate", "warning: the poses turn the arm little")
    record_problems(mini.results_dir / "problems.csv", "calibrate", [warned])
    record_problems(mini.results_dir / "problems.csv", "plan", [Problem("session.yaml", None, "plan", "no robot")])
    page = index_html([mini])
    assert "failed</span> at plan" in page and "failed</span> at calibrate" not in page


def _study_folder(results, planner_8: float) -> None:
    from fixtures.reports import _png

    folder = results / STUDY_DIR
    _png(folder / "plots" / "plan_study.png", 3)
    (folder / "plan_study_figures.json").write_text(
        json.dumps([{"file": "plots/plan_study.png", "title": "study figure"}])
    )
    check = {
        "planner_8": planner_8,
        "random_17": 0.3,
        "no_worse": planner_8 <= 0.3,
        "ratio_95": [0.61, 1.27],
        "seeds_planner_better": 0.55,
    }
    (folder / "headline.json").write_text(json.dumps({"seeds": 20, "check": {"translation_error_mm": check}}))
    (folder / "tables").mkdir()
    (folder / "tables" / "plan_study.csv").write_text("strategy,poses,translation_error_mm_median\nplanner,8,0.25\n")


@pytest.mark.parametrize("planner_8, verdict", [(0.24, "yes"), (0.36, "NO")])
def test_the_planning_study_shows_its_figure_check_and_table(mini, monkeypatch, planner_8, verdict):
    shown = []
    monkeypatch.setattr(notebook, "_display_html", shown.append)
    _study_folder(mini.results_dir.parent, planner_8)
    show_study(mini)
    page = "".join(shown)
    assert 'alt="study figure"' in page and "base64" in page
    assert "median over 20 seeds" in page and f"<td>{verdict}</td>" in page
    assert f"<td>{planner_8 / 0.3:.4g}</td>" in page and "tables/plan_study.csv" in page
    assert "<td>0.61–1.27</td>" in page and "<td>0.55</td>" in page


def test_a_missing_planning_study_is_said_not_a_crash(mini, monkeypatch):
    shown = []
    monkeypatch.setattr(notebook, "_display_html", shown.append)
    show_study(mini)
    assert "planning study" in shown[0] and NOT_AVAILABLE in shown[0]


def _accuracy_json(folder, with_bias: bool) -> None:
    bound = {"trials": 200, "translation_rms_mm": 0.2, "rotation_rms_deg": 0.01, "noise": {"floor_px": 0.0}}
    doc = {
        "methods": {"maximum_likelihood": {"translation_error_mm": 0.3, "rotation_error_deg": 0.02}},
        "ideal": bound,
        "recommended_over_ideal": {"translation": 1.5, "rotation": 2.0},
    }
    if with_bias:
        doc["ideal_with_detector_bias"] = {**bound, "translation_rms_mm": 0.25, "noise": {"floor_px": 0.006}}
        doc["recommended_over_ideal_with_detector_bias"] = {"translation": 1.2, "rotation": 1.25}
    calibration = json.loads((folder / "calibration.json").read_text())
    (folder / "calibration.json").write_text(json.dumps({**calibration, "accuracy": doc}))


@pytest.mark.parametrize("with_bias", [True, False], ids=["both bounds", "an accuracy from before the second"])
def test_the_accuracy_section_shows_both_ideal_bounds_labelled(mini, monkeypatch, with_bias):
    shown = []
    monkeypatch.setattr(notebook, "_display_html", shown.append)
    _accuracy_json(mini.results_dir, with_bias)
    show_truth(mini)
    page = "".join(shown)
    assert "<td>ideal, bias-free (ML Monte-Carlo RMS)</td>" in page and "translation 1.5, rotation 2." in page
    assert ("per-pose bias (ML Monte-Carlo RMS)</td>" in page) == with_bias
    assert ("floor 0.006 px): translation 1.2, rotation 1.25." in page) == with_bias


def _page(rendered, name) -> str:
    return (rendered / name / "report.html").read_text(encoding="utf-8")


@pytest.mark.parametrize("name", KINDS)
def test_every_report_starts_with_the_way_back_and_contents_that_lead_somewhere(rendered, name):
    page = _page(rendered, name)
    top = page[: page.index("<h2")]
    assert 'href="../index.html"' in top and "Contents:" in top
    targets = re.findall(r'<a href="#([^"]+)"', top)
    assert targets and all(f'id="{target}"' in page for target in targets)


@pytest.mark.parametrize("name", [name for name in KINDS if name != "mini"])  # mini lacks localise and plan
def test_a_report_has_no_placeholder_for_what_its_kind_never_has(rendered, name):
    page = _page(rendered, name)
    assert NOT_AVAILABLE not in page
    headings = re.findall(r'<h2 id="([^"]+)"', page)
    assert len(headings) == len(set(headings)) >= 4


def test_a_static_report_has_no_answer_and_no_calibration_sections(rendered):
    page = _page(rendered, "still")
    assert 'id="answer"' not in page and "camera_in_base" not in page and "rejected by the calibration" not in page
    assert not {"calibrate", "methods", "plan", "exports", "camera"} & set(re.findall(r'<h2 id="([^"]+)"', page))
    assert "no camera pose is estimated" in page


def test_a_board_report_has_intrinsics_and_no_thesis_localisation(rendered):
    headings = set(re.findall(r'<h2 id="([^"]+)"', _page(rendered, "board")))
    assert {"camera", "calibrate", "methods", "exports"} <= headings and not {"localise", "plan"} & headings


def test_the_answer_box_replaces_the_four_digit_headline(rendered):
    page = _page(rendered, "mini")
    box = page[page.index('id="answer"') : page.index("</section>")]
    assert "770.0 ± 0.4" in box and "1190.0 ± 0.9" in box  # mm, at the precision of σ 0.4 and 0.9 mm
    assert "0.77, 0, 1.19" not in page and "phi_deg" not in page and "psi_deg" not in page


def test_the_answer_box_shows_the_warnings_validation_and_exports(rendered):
    page = _page(rendered, "board")
    box = page[page.index('id="answer"') : page.index("</section>")]
    assert "Pose 2 moved the target by 4 mm" in box and HOSTILE not in page
    assert 'alt="The rig: where the answer puts the camera"' in box and 'href="#fig-rig"' in box
    assert "predicts an unseen pose to 0.30 mm median, 0.52 mm in 95 % (0.46 px median, 0.73 px in 95 %)" in box
    assert 'href="#fig-validation_per_pose"' in box and "results/board/export/" in box
    exports = page[page.index('<h2 id="exports"') :]
    assert all(f'href="export/{name}"' in exports for name in EXPORT_FILES)


def test_the_arms_error_is_on_the_first_screen_and_in_a_section_of_its_own(rendered):
    page = _page(rendered, "board")
    box = page[page.index('id="answer"') : page.index("</section>")]
    shown = "positions are off by up to 3.1 mm across these 3 poses"
    assert shown in box and "plain answer in export/camera_pose.yaml" in box and 'href="#arm"' in box
    arm = page[page.index('<h2 id="arm"') : page.index('<h2 id="methods"')]
    assert shown in arm and "affine position ✓" in arm and 'id="fig-arm_correction"' in arm
    calibrate = page[page.index('<h2 id="calibrate"') : page.index('<h2 id="arm"')]
    assert 'id="fig-arm_correction"' not in calibrate and 'id="fig-validation_per_pose"' in calibrate


def test_an_eye_in_hand_report_gives_camera_in_effector(rendered):
    page = _page(rendered, "inhand")
    assert "The answer: camera_in_effector" in page and "The camera_in_effector of every method" in page
    assert "camera on the arm (eye-in-hand)" in page
    methods = page[page.index('<h2 id="methods"') : page.index('<h2 id="exports"')]
    assert "<td>65.00</td>" in methods and "<td>35.00</td>" in methods  # mm at 0.01 mm, not 4 digits


@pytest.mark.parametrize("name", KINDS)
def test_the_executed_notebook_and_page_name_no_folder_of_the_machine(rendered, name):
    """Issue 16 item 5: the notebook ran in its own folder on paths relative to it."""
    root = str(rendered.parent)  # the tmp folder that holds raw/ and results/
    for file in ("report.ipynb", "report.html"):
        text = re.sub(r"base64,[A-Za-z0-9+/=\\n]+", "", (rendered / name / file).read_text(encoding="utf-8"))
        assert root not in text and str(Path.home()) not in text and str(Path.cwd()) not in text, file
    meta = json.loads((rendered / name / "report.ipynb").read_text())["metadata"]["papermill"]
    assert meta["input_path"] == "notebooks/report.py" and meta["output_path"] == "report.ipynb"
    assert meta["parameters"]["results_dir"] == ".." and meta["parameters"]["raw_dir"] == "../../raw"


def test_the_warnings_show_in_the_answer_box_and_on_the_index(mini):
    """Issue 15: a fit that is not believable says so, in the answer and on the index (escaped)."""
    path = mini.results_dir / "calibration.json"
    found = json.loads(path.read_text())
    (mini.results_dir / "report.html").write_text("<html></html>")
    for warnings, index in (([], 'data-status="ok"'), ([f"Most likely {HOSTILE}", "second"], "<li>Most likely &lt;")):
        path.write_text(json.dumps({**found, "warnings": warnings}))
        box = answer_html(json.loads(path.read_text()))
        assert ("Do not use this answer" in box) == bool(warnings) and HOSTILE not in box
        assert index in index_html([mini])
    path.write_text(json.dumps(found))  # calibration.json from before the warnings
    assert headline(mini)["warnings"] is None and "Do not use" not in answer_html(found)


def test_the_methods_table_reads_as_a_table_for_people(rendered):
    """Issue 28 item 4: labelled columns, ✓ for the recommended one, no Python literals, captions as sentences."""
    page = _page(rendered, "board")
    methods = page[page.index('<h2 id="methods"') : page.index('<h2 id="exports"')]
    assert "<th>x (mm)</th>" in methods and "<th>from the recommended (mm)</th>" in methods
    assert re.search(r"<td>maximum likelihood with the noise model</td>\s*<td>✓</td>", methods)
    assert not re.search(r">(True|False|None|nan|NaN)<", methods) and "from_recommended" not in methods
    assert "rms_reprojection_px" not in methods and "loo_px_median" not in methods
    how = (
        "from the fit's Jacobian and its residuals grouped by pose (a cluster-robust sandwich, CR3), the fit unweighted"
    )
    assert how in methods
    assert "shifts along, and small rotations about, the base frame's x, y, z axes" in methods
    assert "spread over 20 resamplings of the poses (bootstrap)." in methods
