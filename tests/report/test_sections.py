"""A page per session kind (spotcal.report.sections): each kind's report has the sections of the
stages its kind runs (workflow/rules/common.smk, session_stages), and no others."""

import pytest

from spotcal.report.notebook import SHOWS
from spotcal.report.sections import SHORT, sections
from spotcal.session.outline import Outline

DOTS_CALIBRATION = ["answer", "frames", "detect", "calibrate", "arm", "methods", "thesis", "plan", "exports", "tables"]
POINTS_CALIBRATION = ["answer", "frames", "detect", "camera", "calibrate", "arm", "methods", "exports", "tables"]
POINTS_PLANNED = [*POINTS_CALIBRATION[:7], "plan", *POINTS_CALIBRATION[7:]]


@pytest.mark.parametrize(
    "found, study, ids",
    [
        (Outline(kind="static"), False, ["frames", "detect", "thesis", "tables"]),
        (
            Outline(kind="static", calibration="lab", names_calibration=True, truth=True),
            False,
            ["frames", "detect", "thesis", "tables", "truth"],
        ),
        (Outline(kind="static", target="chessboard"), False, ["frames", "detect", "camera", "tables"]),
        (Outline(kind="calibration", robot=True), False, DOTS_CALIBRATION),
        (Outline(kind="calibration"), False, [s for s in DOTS_CALIBRATION if s != "plan"]),  # no robot: not planned
        (Outline(kind="calibration", robot=True), True, [*DOTS_CALIBRATION[:8], "study", *DOTS_CALIBRATION[8:]]),
        (Outline(kind="calibration", target="charuco"), True, POINTS_CALIBRATION),  # no URDF, no readings: no plan
        (
            Outline(kind="calibration", target="charuco", cartesian=True),
            True,
            POINTS_PLANNED,  # the planner stays near the recorded readings (plan.general)
        ),
        (Outline(kind="calibration", target="charuco", robot=True), False, POINTS_PLANNED),
    ],
    ids=[
        "static",
        "static naming a calibration",
        "static board",
        "calibration",
        "no robot",
        "with study",
        "board",
        "board with readings",
        "board with a URDF",
    ],
)
def test_each_kind_has_the_sections_of_its_stages(found, study, ids):
    assert [section.id for section in sections(found, study)] == ids


def test_every_section_has_something_to_show_and_a_name_in_the_contents():
    every = {"answer"} | set(SHOWS)
    for kind in ("static", "calibration"):
        for target in ("four_dots", "points"):
            found = Outline(kind=kind, target=target, calibration="lab", names_calibration=True, truth=True)
            assert {section.id for section in sections(found, True)} <= every
    assert set(SHORT) == every
