"""The report library (spotcal.report) and the rendered notebook, on a hand-made results folder."""

import json
import re

import pytest

from spotcal import report
from spotcal.session import SessionError
from test_report_fixtures import HOSTILE, make_results, rendered  # noqa: F401  (fixture)


@pytest.fixture()
def mini(tmp_path):
    results, raw = make_results(tmp_path)
    return report.SessionResults.of("mini", results, raw)


def test_headline_numbers_come_from_the_stage_outputs(mini):
    h = report.headline(mini)
    assert (h["frames_ok"], h["frames_rejected"]) == (6, 2)
    assert h["camera_in_base_m"] == pytest.approx([0.77, 0.0, 1.19])
    assert h["err_tot_mm"] == pytest.approx(19.9)  # the last step of Table 1's shape
    assert h["sigma_translation_mm"] == [0.4, 0.5, 0.9]
    assert h["poses_rejected"] == 1


def test_missing_stage_outputs_are_none_not_errors(tmp_path):
    h = report.headline(report.SessionResults.of("absent", tmp_path / "results", tmp_path / "raw"))
    assert h["frames_ok"] is None and h["camera_in_base_m"] is None and h["kind"] == "calibration"


def test_accuracy_against_truth(mini):
    acc = report.truth_accuracy(mini).set_index("quantity")["error"]
    assert acc["camera_in_base translation, pnp_centres"] == pytest.approx(1.0)  # mm
    assert acc["camera_in_base rotation, pnp_centres"] == pytest.approx(0.0, abs=1e-9)
    # dot 1 is 0.3 px off in every accepted frame, dots 2-4 exact: median 0, 95th percentile 0.3
    assert acc["dot centre, 95th percentile"] == pytest.approx(0.3)


def test_statuses_put_ok_first(mini):
    table = report.frame_statuses(mini.table("frames.csv"))
    assert table["status"].tolist()[0] == "ok" and table["frames"].sum() == 8


def test_manifest_with_a_file_outside_the_session_names_file_and_row(mini):
    path = mini.results_dir / "detect_figures.json"
    path.write_text(json.dumps([{"file": "plots/a.png", "title": "a"}, {"file": "../../x.png", "title": "b"}]))
    with pytest.raises(SessionError) as err:
        report.manifests(mini.results_dir)
    assert err.value.path == path and err.value.row == 2


def test_broken_manifest_json_is_a_session_error(mini):
    (mini.results_dir / "calibrate_figures.json").write_text("[{")
    with pytest.raises(SessionError, match="not valid JSON"):
        report.manifests(mini.results_dir)


def test_index_escapes_input_text_and_links_reports(mini, tmp_path):
    page = report.index_html([mini])
    assert 'href="mini/report.html"' in page and 'src="mini/plots/calibrate.png"' in page
    assert "<script" not in page


def test_rendered_report_shows_sections_without_code_and_escapes(rendered):
    page = (rendered / "mini" / "report.html").read_text()
    assert "from spotcal import report" not in page  # input cells hidden
    assert HOSTILE not in page and "&lt;script&gt;window.hostile" in page
    figures = re.findall(r'<img alt="([^"]*)"[^>]*src="data:image/png;base64', page)
    assert figures == ["detect figure", "calibrate figure"]  # embedded, in stage order
    assert "Table 1: incremental calibration" in page and "not available" in page  # no localise stage here


def test_a_broken_results_file_is_named_on_the_index_not_a_crash(mini):
    (mini.results_dir / "detect_figures.json").write_text("{not json")
    page = report.index_html([mini])
    assert "problem:" in page and "detect_figures.json" in page and 'href="mini/report.html"' in page
