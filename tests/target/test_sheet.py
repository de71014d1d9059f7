"""The printed target at scale: features where the spec puts them, in the SVG and in a PNG rendered at
a known dpi, and boards the project's own detector finds and numbers as the simulator's."""

import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import cv2
import numpy as np
import pytest

from spotcal.detect.boards import BoardView
from spotcal.detect.numbering import COLOUR_AGREEMENT, colour_agreement
from spotcal.session.targets import card_corners_m
from spotcal.target.sheet import PAPERS_MM, DoesNotFit, make_sheet, write_sheet
from spotcal.target.spec import checked_target

MM_PER_PT = 25.4 / 72
DPI = 100
SCALE = 0.005  # 0.5 %
SVG = "{http://www.w3.org/2000/svg}"
CHESSBOARD = {"type": "chessboard", "pattern": [6, 5], "square": 0.02}  # cols + rows odd: colours fix the ends
CHARUCO = {"type": "charuco", "pattern": [5, 3], "square": 0.025, "marker": 0.018, "dictionary": "DICT_4X4_50"}
CIRCLES = {"type": "circles", "pattern": [7, 5], "spacing": 0.02}
ASYMMETRIC = {"type": "asymmetric_circles", "pattern": [4, 11], "spacing": 0.015}


def sheet_of(spec, paper="A4"):
    return make_sheet(checked_target(spec), spec, paper=paper)


def svg_points_mm(svg, gid) -> np.ndarray:
    """The coordinates of the path in group ``gid``, in mm on the page (the viewBox is in pt)."""
    group = ET.parse(svg).getroot().find(f".//{SVG}g[@id='{gid}']")
    numbers = [float(n) for n in re.findall(r"-?\d+\.?\d*", group.find(f"{SVG}path").get("d"))]
    return np.array(numbers).reshape(-1, 2) * MM_PER_PT


def centre_mm(svg, gid) -> np.ndarray:
    points = svg_points_mm(svg, gid)
    return (points.min(axis=0) + points.max(axis=0)) / 2


def grey_png(sheet, tmp_path) -> np.ndarray:
    path = tmp_path / "sheet.png"
    sheet.figure.savefig(path, dpi=DPI)
    return cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)


def page_px(sheet, points_m) -> np.ndarray:
    """Where OpenCV sees target points in the PNG (pixel centres at integers)."""
    return sheet.page_mm(points_m) * DPI / 25.4 - 0.5


@pytest.mark.parametrize("side_m", [0.07, 0.09])
def test_plate_dots_and_scale_bar_measure_as_specified(tmp_path, side_m):
    spec = {"type": "four_dots", "side": side_m}
    pdf, svg = write_sheet(sheet_of(spec), tmp_path / "plate")
    assert pdf.read_bytes().startswith(b"%PDF")
    root = ET.parse(svg).getroot()
    assert float(root.get("width").removesuffix("pt")) * MM_PER_PT == pytest.approx(PAPERS_MM["A4"][0], rel=1e-6)
    centres = [centre_mm(svg, f"dot-{k}") for k in (1, 2, 3, 4)]
    for a, b in zip(centres, centres[1:] + centres[:1]):  # neighbours: the square's side a (thesis Fig. 7)
        assert np.linalg.norm(a - b) == pytest.approx(side_m * 1000, rel=SCALE)
    bar = svg_points_mm(svg, "scale-bar")
    assert np.linalg.norm(bar[-1] - bar[0]) == pytest.approx(100.0, rel=SCALE)


def test_pdf_page_is_the_paper(tmp_path):
    pdf, _ = write_sheet(sheet_of({"type": "four_dots"}, "letter"), tmp_path / "plate")
    box = re.search(rb"/MediaBox \[ 0 0 ([\d.]+) ([\d.]+) \]", pdf.read_bytes())
    assert np.array([float(box[1]), float(box[2])]) * MM_PER_PT == pytest.approx(PAPERS_MM["letter"], rel=1e-6)


def test_rewritten_sheet_is_byte_identical(tmp_path):
    first = [p.read_bytes() for p in write_sheet(sheet_of(CHARUCO), tmp_path / "a")]
    assert [p.read_bytes() for p in write_sheet(sheet_of(CHARUCO), tmp_path / "b")] == first


# Detected in a Python of its own, as a detect job runs (one target a process): OpenCV's
# findCirclesGrid misses this grid in a process that has run other board searches before (the
# intrinsics tests on the same worker; so at 60864a1 too), and finds it in a fresh one.
FRESH_DETECTION = """import json, sys
import cv2, numpy as np
sys.path.insert(0, sys.argv[4])
from spotcal.detect.boards import find_board
from target.test_sheet import sheet_of
view = find_board(cv2.imread(sys.argv[2], cv2.IMREAD_GRAYSCALE), sheet_of(json.loads(sys.argv[1])).target)
np.savez(sys.argv[3], status=view.status, ids=-np.ones(0) if view.ids is None else view.ids,
         pixels=np.zeros((0, 2)) if view.pixels_px is None else view.pixels_px)
"""


def detected_in_a_fresh_process(spec, png, tmp_path) -> BoardView:
    out = tmp_path / "view.npz"
    tests = str(Path(__file__).resolve().parents[1])
    subprocess.run([sys.executable, "-c", FRESH_DETECTION, json.dumps(spec), str(png), str(out), tests], check=True)
    found = np.load(out)
    ids = found["ids"].astype(int) if found["status"] == "ok" else None
    return BoardView(str(found["status"]), ids=ids, pixels_px=found["pixels"] if ids is not None else None)


@pytest.mark.parametrize("spec", [CHESSBOARD, CHARUCO, CIRCLES], ids=lambda s: s["type"])
def test_detector_finds_every_point_where_the_spec_puts_it(tmp_path, spec):
    sheet = sheet_of(spec)
    target = sheet.target
    grey_png(sheet, tmp_path)
    view = detected_in_a_fresh_process(spec, tmp_path / "sheet.png", tmp_path)
    assert view.status == "ok" and view.count == target.count
    cols = target.pattern[0]
    span_px = np.linalg.norm(view.pixels_px[cols - 1] - view.pixels_px[0])
    span_m = np.linalg.norm(target.points_m[cols - 1] - target.points_m[0])
    assert span_px * 25.4 / DPI == pytest.approx(span_m * 1000, rel=SCALE)
    expected = page_px(sheet, target.points_m[view.ids])
    # a chessboard or circle grid is found up to its symmetries; the ChArUco ids are physical
    candidates = [expected] if spec is CHARUCO else [expected, expected[::-1]]
    assert min(np.abs(view.pixels_px - c).max() for c in candidates) < 1.0


@pytest.mark.parametrize("spec", [CIRCLES, ASYMMETRIC], ids=lambda s: s["type"])
def test_every_circle_is_printed_where_the_spec_puts_it(tmp_path, spec):
    """The circles' own centroids, whatever OpenCV's grid finder makes of the print (it misses this
    asymmetric grid at 100 and 110 dpi, finds it from 50 to 90 and 120 to 200)."""
    sheet = sheet_of(spec)
    grey = grey_png(sheet, tmp_path)
    card = np.round(sheet.page_mm(card_corners_m(sheet.target)) * DPI / 25.4).astype(int)
    (u0, v0), (u1, v1) = card.min(axis=0) + 2, card.max(axis=0) - 2
    count, _, _, centroids = cv2.connectedComponentsWithStats((grey[v0:v1, u0:u1] < 128).astype(np.uint8))
    found = centroids[1:] + [u0, v0]  # pixel indices: centres at integers, as page_px
    assert count - 1 == sheet.target.count
    expected = page_px(sheet, sheet.target.points_m)
    distance = np.linalg.norm(expected[:, None] - found[None], axis=-1).min(axis=1)
    assert distance.max() < 0.5


def test_chessboard_colours_number_it_as_the_detector_does(tmp_path):
    """The square at point 0's corner is white (spotcal.detect.numbering), so a half turn is told apart."""
    sheet = sheet_of(CHESSBOARD)
    grey = grey_png(sheet, tmp_path)
    expected = page_px(sheet, sheet.target.points_m)
    assert colour_agreement(grey, sheet.target.pattern, expected) >= COLOUR_AGREEMENT
    assert colour_agreement(grey, sheet.target.pattern, expected[::-1]) <= 1 - COLOUR_AGREEMENT


def test_too_big_a_target_is_refused_naming_a_paper_that_fits():
    with pytest.raises(DoesNotFit, match=r"550 x 400 mm.*A4.*--paper A1"):
        sheet_of({"type": "chessboard", "pattern": [9, 6], "square": 0.05})


def test_a_board_too_wide_upright_goes_across():
    sheet = sheet_of({"type": "chessboard", "pattern": [9, 3], "square": 0.02})
    assert sheet.size_mm == PAPERS_MM["A4"][::-1]
