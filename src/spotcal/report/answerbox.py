"""The answer box at the top of a calibration session's report: the pose in the units and conventions
robot software takes, each number at the precision its 1σ supports.

The rotation 1σ of calibration.json are not uncertainties of the roll, pitch and yaw angles: they
are small rotations about the parent frame's own axes (`spotcal.calibrate.uncertainty`), and the
box says so. The thesis's ZYZ angles are left out here: near θ = 180° (a camera looking straight
down) only φ − ψ is defined, so two nearly equal poses can differ by up to 180° in φ and in ψ.
"""

from __future__ import annotations

import math

from ..core.rotations import from_matrices
from ..export.answer import CONVENTION_TEXT, SENSOR_KEYS, sensor_key, sensor_pose
from .results import escape

# What the parent frame of each answer is, in a reader's words.
PARENTS = {
    "base": "the robot's base frame",
    "effector": "the robot's effector frame (the flange or tool frame its poses are given in)",
}
# The leave-one-pose-out validation's figure (calibrate_figures.json), shown beside the numbers.
VALIDATION_FIGURE = "plots/validation_per_pose.png"
UNSURE_DECIMALS = 6  # where no 1σ is known: enough to copy the number without loss that matters


def decimals(sigma) -> int | None:
    """Decimal places that show ``sigma`` with one significant digit, two when that digit is 1
    (0.07 → 2, 0.15 → 2, 0.4 → 1, 3 → 0, 23 → -1: tens). None for a missing or non-positive σ."""
    if sigma is None or not math.isfinite(sigma) or sigma <= 0:
        return None

    def places(value):
        exponent = math.floor(math.log10(value))
        digits = 2 if value / 10**exponent < 2 else 1
        return digits - 1 - exponent

    return places(round(sigma, places(sigma)))  # 0.096 rounds to 0.10: its places, not 0.096's


def rounded(value: float, places: int) -> str:
    """``value`` at ``places`` decimals (negative: to tens, hundreds), never "-0"."""
    return f"{round(float(value), places) + 0.0:.{max(places, 0)}f}"  # + 0.0: -0.0 becomes 0.0


def with_sigma(value: float, sigma) -> str:
    """``value ± sigma`` at the precision σ supports (`decimals`): 770.1234, 0.07 → "770.12 ± 0.07";
    without a σ the value at `UNSURE_DECIMALS` and no ±."""
    places = decimals(sigma)
    if places is None:
        return rounded(value, UNSURE_DECIMALS)
    return f"{rounded(value, places)} ± {rounded(sigma, places)}"


def _places(sigma) -> int:
    """`decimals` of ``sigma``, `UNSURE_DECIMALS` where there is no σ."""
    places = decimals(sigma)
    return UNSURE_DECIMALS if places is None else places


def _smallest(sigmas, scale: float = 1.0):
    """The smallest usable 1σ of a list (scaled), or None: the precision of numbers all three move."""
    usable = [s * scale for s in sigmas or [] if s is not None and math.isfinite(s) and s > 0]
    return min(usable) if usable else None


def answer(calibration: dict) -> dict:
    """The recommended pose of calibration.json as the box shows it: every number as text.

    position_mm: x, y, z with their 1σ; quaternion (x, y, z, w) and roll-pitch-yaw (deg) at the
    precision of the smallest rotation 1σ (a quaternion component moves by half the angle in rad);
    rotation_sigma_deg: the small rotations about the parent's x, y, z axes.
    """
    key = sensor_key(calibration)
    pose = sensor_pose(calibration)
    sigma = calibration.get("uncertainty") or {}
    translation_sigma = list(sigma.get("translation_mm") or [None] * 3)
    rotation_sigma = list(sigma.get("rotation_deg") or [None] * 3)
    angle_places = _places(_smallest(rotation_sigma))
    quat_places = _places(_smallest(rotation_sigma, math.radians(1) / 2))
    rpy = from_matrices(pose.rotation, "rpy-deg")[0]
    return {
        "key": key,
        "parent": SENSOR_KEYS[key],
        "position_mm": [with_sigma(v, s) for v, s in zip(pose.translation_m * 1e3, translation_sigma)],
        "quaternion_xyzw": [rounded(q, quat_places) for q in pose.quat_xyzw],
        "rpy_deg": [rounded(a, angle_places) for a in rpy],
        "rotation_sigma_deg": [None if s is None else rounded(s, _places(s)) for s in rotation_sigma],
    }


def _row(label: str, names: str, values) -> str:
    cells = "".join(f"<td>{escape(n)} <b>{escape(v)}</b></td>" for n, v in zip(names.split(), values))
    return f"<tr><th>{label}</th>{cells}</tr>"


def answer_html(calibration: dict, validation: str = "", exports: str = "") -> str:
    """The box: what the answer is, the numbers, the warnings, ``validation`` (the leave-one-pose-out
    figure's HTML) beside them and ``exports`` (where the files are) under them."""
    shown = answer(calibration)
    parent = shown["parent"]
    sigma = shown["rotation_sigma_deg"]
    method = calibration.get("method", "?")
    used = (calibration.get("methods") or {}).get(method, calibration).get("poses_used")
    rejected = len(calibration.get("poses_rejected") or [])
    counts = f"{len(used)} poses used, " if isinstance(used, list) else ""
    rows = [
        _row("position (mm) ± 1σ", "x y z", shown["position_mm"]),
        _row("quaternion", "x y z w", shown["quaternion_xyzw"]),
        _row("roll, pitch, yaw (deg)", "roll pitch yaw", shown["rpy_deg"]),
        _row("rotation 1σ (deg) *", "x y z", ["?" if s is None else s for s in sigma]),
    ]
    notes = calibration.get("warnings") or []
    warnings = (
        '<div class="spotcal-warnings"><strong>⚠ Do not use this answer as it is:</strong><ul>'
        + "".join(f"<li>{escape(w)}</li>" for w in notes)
        + "</ul></div>"
        if notes
        else ""
    )
    conventions = (
        f'<p class="spotcal-small">* small rotations about the {parent} frame\'s x, y, z axes that cover the '
        f"uncertainty, not the 1σ of roll, pitch or yaw. The camera's pose in {PARENTS[parent]}: "
        f"p_{parent} = R · p_camera + t; {escape(CONVENTION_TEXT)}. Roll, pitch, yaw turn about the fixed "
        f"{parent} x, y, z axes: R = Rz(yaw)·Ry(pitch)·Rx(roll). "
        f"Method {escape(method)}: {counts}{rejected} rejected.</p>"
    )
    return (
        f'<section id="answer" class="spotcal-answer"><h2>The answer: {escape(shown["key"])}</h2>{warnings}'
        f'<div class="spotcal-answer-body"><div><table>{"".join(rows)}</table>{conventions}</div>{validation}</div>'
        f"{exports}</section>"
    )


def validation_text(validation: dict | None) -> str:
    """The leave-one-pose-out headline in words, or nothing where the fit had none."""
    if not validation or validation.get("loo_px_median") is None:
        return ""
    text = f"each pose predicted from the others: median {validation['loo_px_median']:.2f} px"
    mm = validation.get("loo_mm_median")
    return text + ("" if mm is None else f" / {mm:.2f} mm")
