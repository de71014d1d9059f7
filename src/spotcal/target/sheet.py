"""A target on a sheet of paper at exact scale: the target as the simulator draws it and the
detector expects it (the plate's outline, dots and paint of `spotcal.core.plate`; boards as
`spotcal.sim.board_render.paper` inks them), its frame's arrows, a
scale bar to check the print with a ruler, and a caption with the session.yaml block.

The figure's data units are millimetres on the page, origin at the top-left corner, y down, so that
a figure saved at the paper's size prints 1:1 at 100 %.
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrow, Polygon, Rectangle

from ..core.plate import DOT_RADIUS_M, GREEN_DOT, PLATE, RED_DOT, bgr, plate_outline_in_plate_m
from ..session.model import Plate
from ..session.targets import CIRCLE_DIAMETER, Target, card_corners_m, charuco_board, charuco_origin_in_board_m, pitch_m
from .spec import block_text, describe, frame_words

PAPERS_MM = {  # portrait (width, height)
    "A5": (148.0, 210.0),
    "A4": (210.0, 297.0),
    "A3": (297.0, 420.0),
    "A2": (420.0, 594.0),
    "A1": (594.0, 841.0),
    "A0": (841.0, 1189.0),
    "letter": (215.9, 279.4),
    "legal": (215.9, 355.6),
    "tabloid": (279.4, 431.8),
}
MARGIN_MM = 10.0  # most printers leave 3-6 mm of every edge blank
FRAME_MM = 10.0  # above and left of the target: its frame's arrows
SCALE_BAR_MM = 100.0
TEXT_PT, TITLE_PT = 7.0, 9.0
LINE_MM = 3.0  # one caption line at TEXT_PT
CHAR_MM = 0.6 * TEXT_PT * 25.4 / 72  # a character's width, about: 0.6 em
SCALE_BAND_MM = 10.0
CHARUCO_PX_PER_MM = 10  # OpenCV's board image, embedded at 254 dpi: every edge within 0.05 mm
CUT_GREY = "0.75"
MM_PER_M = 1000.0


class DoesNotFit(ValueError):
    """The target and its caption need more than the paper has."""


@dataclass
class Sheet:
    figure: Figure
    paper: str
    size_mm: tuple[float, float]  # (width, height) as printed
    origin_mm: np.ndarray  # where the target frame's origin lies on the page (x right, y down)
    target: Target

    def page_mm(self, points_m: np.ndarray) -> np.ndarray:
        """Target-frame points (N, 3) in metres -> page (N, 2) in mm."""
        return self.origin_mm + to_page_mm(self.target, points_m)


def to_page_mm(target: Target, points_m: np.ndarray) -> np.ndarray:
    """Target frame to page offsets. A board's printed face is seen with x right and y down (z into
    the page); the plate's z comes out of its face, so y is up, and the plate is turned 45° so that
    its square stands upright on the page (red dot 1 at the top right)."""
    xy = np.asarray(points_m, float)[:, :2] * MM_PER_M
    if target.type != "four_dots":
        return xy
    turned = np.column_stack([xy[:, 0] - xy[:, 1], xy[:, 0] + xy[:, 1]]) / math.sqrt(2)
    return turned * [1.0, -1.0]


def plate_outline_m(target: Target) -> np.ndarray:
    """The simulator's black square, widened with the dot spacing where that is not the thesis's."""
    side_m = float(np.linalg.norm(target.points_m[0] - target.points_m[1]))
    return plate_outline_in_plate_m() * max(1.0, side_m / Plate().side_m)


def outline_m(target: Target) -> np.ndarray:
    return plate_outline_m(target) if target.type == "four_dots" else card_corners_m(target)


def caption_lines(target: Target, spec: dict, setup: str, width_mm: float) -> tuple[list[str], list[str]]:
    """(prose lines, session.yaml lines) wrapped to the page."""
    chars = int(width_mm / CHAR_MM)
    prose = [
        describe(target),
        frame_words(target),
        f"Print at 100 % (actual size, no 'fit to page'): the bar below must measure {SCALE_BAR_MM:g} mm. "
        "Paste into session.yaml:",
    ]
    return [w for p in prose for w in textwrap.wrap(p, chars)], block_text(spec, setup).splitlines()


def _room_mm(caption_mm: float, size_mm) -> np.ndarray:
    """(width, height) the target may take on a page of ``size_mm``."""
    frame = 2 * MARGIN_MM + FRAME_MM
    return np.array([size_mm[0] - frame, size_mm[1] - frame - caption_mm])


def _fits(extent_mm, caption_mm: float, size_mm) -> bool:
    return bool(np.all(np.asarray(extent_mm) <= _room_mm(caption_mm, size_mm)))


def _caption_mm(prose: list[str], block: list[str]) -> float:
    return (len(prose) + len(block) + 2) * LINE_MM + SCALE_BAND_MM


def layout(target: Target, spec: dict, setup: str, extent_mm, paper: str):
    """(page size, prose, block, caption height): portrait if the target fits, else landscape, the
    caption wrapped to the page; `DoesNotFit` names a paper that would do."""
    width, height = PAPERS_MM[paper]
    rooms = []
    for size in ((width, height), (height, width)):
        prose, block = caption_lines(target, spec, setup, size[0] - 2 * MARGIN_MM)
        caption_mm = _caption_mm(prose, block)
        if _fits(extent_mm, caption_mm, size):
            return size, prose, block, caption_mm
        rooms.append(_room_mm(caption_mm, size))
    bigger = [name for name, size in PAPERS_MM.items() if _fits(extent_mm, caption_mm, size)]
    hint = f"--paper {bigger[0]}" if bigger else "a smaller target"
    raise DoesNotFit(
        f"the target is {extent_mm[0]:.0f} x {extent_mm[1]:.0f} mm (card and margin); {paper} holds at most "
        f"{rooms[0][0]:.0f} x {rooms[0][1]:.0f} mm upright or {rooms[1][0]:.0f} x {rooms[1][1]:.0f} mm across, "
        f"beside its {MARGIN_MM:g} mm margins and the caption: choose {hint}, or smaller squares or spacing"
    )


def make_sheet(target: Target, spec: dict, setup: str = "eye_to_hand", paper: str = "A4") -> Sheet:
    """The printable sheet of ``target`` (``spec``: its session.yaml block) on ``paper``."""
    corners = to_page_mm(target, outline_m(target))
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    size, prose, block, caption_mm = layout(target, spec, setup, hi - lo, paper)
    origin = MARGIN_MM + FRAME_MM + _room_mm(caption_mm, size) / 2 - (lo + hi) / 2
    figure = Figure(figsize=(size[0] / 25.4, size[1] / 25.4))
    ax = figure.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, size[0])
    ax.set_ylim(size[1], 0)
    ax.axis("off")
    sheet = Sheet(figure, paper, size, origin, target)
    DRAW[target.type](ax, sheet)
    _draw_frame(ax, sheet)
    _draw_caption(ax, sheet, prose, block, size[1] - MARGIN_MM - caption_mm)
    return sheet


def _rgb(hsv_deg) -> tuple[float, float, float]:
    b, g, r = bgr(hsv_deg) / 255.0
    return float(r), float(g), float(b)


def _draw_plate(ax, sheet: Sheet) -> None:
    target = sheet.target
    ax.add_patch(Polygon(sheet.page_mm(plate_outline_m(target)), closed=True, color=_rgb(PLATE), lw=0))
    for k, centre in enumerate(sheet.page_mm(target.points_m)):
        colour = RED_DOT if k == 0 else GREEN_DOT
        ax.add_patch(Circle(centre, DOT_RADIUS_M * MM_PER_M, color=_rgb(colour), lw=0, gid=f"dot-{k + 1}"))


def _card(ax, sheet: Sheet) -> None:
    corners = sheet.page_mm(card_corners_m(sheet.target))
    ax.add_patch(Polygon(corners, closed=True, fill=False, ec=CUT_GREY, lw=0.3, ls=(0, (4, 4)), gid="card"))


def _draw_chessboard(ax, sheet: Sheet) -> None:
    """Black where `board_render.paper` has ink: square (i, j) from point 0's corner, i + j odd."""
    _card(ax, sheet)
    cols, rows = sheet.target.pattern
    side = sheet.target.square_m * MM_PER_M
    for j in range(-1, rows):
        for i in range(-1, cols):
            if (i + j) % 2 == 1:
                ax.add_patch(Rectangle(sheet.origin_mm + [i * side, j * side], side, side, color="black", lw=0))


def _draw_circles(ax, sheet: Sheet) -> None:
    _card(ax, sheet)
    radius = CIRCLE_DIAMETER * pitch_m(sheet.target) * MM_PER_M / 2
    for centre in sheet.page_mm(sheet.target.points_m):
        ax.add_patch(Circle(centre, radius, color="black", lw=0))


def _draw_charuco(ax, sheet: Sheet) -> None:
    """OpenCV's own drawing of the board, placed so that its chessboard corner 0 is point 0."""
    _card(ax, sheet)
    target = sheet.target
    cols, rows = target.pattern
    board = charuco_board(target.pattern, target.square_m, target.marker_m, target.dictionary, target.legacy)
    per_square = int(round(target.square_m * MM_PER_M * CHARUCO_PX_PER_MM))
    image = board.generateImage(((cols + 1) * per_square, (rows + 1) * per_square), marginSize=0, borderBits=1)
    left, top = sheet.origin_mm - charuco_origin_in_board_m(board)[:2] * MM_PER_M
    right, bottom = left + (cols + 1) * target.square_m * MM_PER_M, top + (rows + 1) * target.square_m * MM_PER_M
    ax.imshow(image, cmap="gray", vmin=0, vmax=255, extent=(left, right, bottom, top), interpolation="none")


DRAW = {
    "four_dots": _draw_plate,
    "chessboard": _draw_chessboard,
    "charuco": _draw_charuco,
    "circles": _draw_circles,
    "asymmetric_circles": _draw_circles,
}


def _arrow(ax, start, direction, label: str) -> None:
    start, direction = np.asarray(start, float), np.asarray(direction, float)
    ax.add_patch(FancyArrow(*start, *direction, width=0.25, head_width=1.6, head_length=2.0, color="black", lw=0))
    end = start + direction * (1 + 3.0 / np.linalg.norm(direction))
    ax.text(*end, label, fontsize=TEXT_PT, ha="center", va="center")


def _draw_frame(ax, sheet: Sheet) -> None:
    """The frame's axes where they cannot disturb the detector: beyond the plate's corners (its
    diagonals cross at the origin), or along the card's edges from point 0."""
    target = sheet.target
    if target.type == "four_dots":
        corners = sheet.page_mm(plate_outline_m(target))
        for corner, label in zip(corners[:2], ("x", "y")):
            away = (corner - sheet.origin_mm) / np.linalg.norm(corner - sheet.origin_mm)
            _arrow(ax, corner + away, away * (FRAME_MM - 4), label)
        return
    lo = sheet.page_mm(card_corners_m(target)).min(axis=0)
    length = max(2 * pitch_m(target) * MM_PER_M, 15.0)
    x0, y0 = sheet.origin_mm
    _arrow(ax, (x0, lo[1] - FRAME_MM / 2), (length, 0), "x")
    _arrow(ax, (lo[0] - FRAME_MM / 2, y0), (0, length), "y")
    ax.plot([x0, x0], [lo[1] - FRAME_MM / 2 - 2, lo[1]], color="black", lw=0.3)
    ax.plot([lo[0] - FRAME_MM / 2 - 2, lo[0]], [y0, y0], color="black", lw=0.3)


def _draw_caption(ax, sheet: Sheet, prose: list[str], block: list[str], top_mm: float) -> None:
    x = MARGIN_MM
    ax.text(x, top_mm, "spotcal target", fontsize=TITLE_PT, fontweight="bold", va="top")
    y = top_mm + 1.4 * LINE_MM
    for line in prose:
        ax.text(x, y, line, fontsize=TEXT_PT, va="top")
        y += LINE_MM
    for line in block:
        ax.text(x + 4, y, line, fontsize=TEXT_PT, va="top", family="monospace")
        y += LINE_MM
    bar_y = sheet.size_mm[1] - MARGIN_MM - SCALE_BAND_MM / 2
    ax.plot([x, x + SCALE_BAR_MM], [bar_y, bar_y], color="black", lw=0.8, solid_capstyle="butt", gid="scale-bar")
    for tick in np.arange(0, SCALE_BAR_MM + 1, 10):
        ax.plot([x + tick, x + tick], [bar_y, bar_y - (3 if tick % 50 == 0 else 1.5)], color="black", lw=0.3)
    ax.text(x + SCALE_BAR_MM + 3, bar_y, f"{SCALE_BAR_MM:g} mm", fontsize=TEXT_PT, va="center")


def write_sheet(sheet: Sheet, stem: Path) -> list[Path]:
    """stem.pdf and stem.svg, byte-stable (no dates, fixed SVG ids)."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    written = [stem.with_name(stem.name + ".pdf"), stem.with_name(stem.name + ".svg")]
    with matplotlib.rc_context({"svg.hashsalt": "spotcal-target", "pdf.fonttype": 42}):
        sheet.figure.savefig(written[0], metadata={"CreationDate": None, "ModDate": None})
        sheet.figure.savefig(written[1], metadata={"Date": None})
    return written
