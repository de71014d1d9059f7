"""The answer box at the top of a calibration session's report: the pose in the units and conventions
robot software takes, each number at the precision its 1σ supports.

The rotation 1σ of calibration.json are not uncertainties of the roll, pitch and yaw angles: they
are small rotations about the parent frame's own axes (`spotcal.calibrate.uncertainty`), and the
box says so. The thesis's ZYZ angles are left out here: near θ = 180° (a camera looking straight
down) only φ − ψ is defined, so two nearly equal poses can differ by up to 180° in φ and in ψ.
"""

from __future__ import annotations

import math

from ..core.labels import label
from ..core.rotations import from_matrices
from ..export.answer import CONVENTION_TEXT, SENSOR_KEYS, sensor_key, sensor_pose
from .results import escape

# What the parent frame of each answer is, in a reader's words.
PARENTS = {
    "base": "the robot's base frame",
    "effector": "the robot's effector frame (the flange or tool frame its poses are given in)",
}
# The rig's picture (calibrate_figures.json), shown beside the numbers, and the anchor of the
# leave-one-pose-out validation's figure further down, which the line of what to expect links.
RIG_FIGURE = "plots/rig.png"
VALIDATION_ANCHOR = "fig-validation_per_pose"
ARM_ANCHOR = "arm"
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


def with_sigma(value: float, sigma, places: int | None = None) -> str:
    """``value ± sigma`` at the precision σ supports (`decimals`), or at ``places`` where given (the
    row's common precision): 770.1234, 0.07 → "770.12 ± 0.07"; without a σ the value at
    `UNSURE_DECIMALS` and no ±."""
    own = decimals(sigma)
    if own is None:
        return rounded(value, UNSURE_DECIMALS)
    places = own if places is None else places
    return f"{rounded(value, places)} ± {rounded(sigma, places)}"


def significant(value) -> str:
    """A measured error as a sentence gives it: two significant digits, three when the first is a 1
    (1.3456 → "1.35", 3.27 → "3.3", 0.2749 → "0.27", 19.9 → "19.9"); "?" where there is none."""
    if value is None or not math.isfinite(value) or value <= 0:
        return "?" if value is None or not math.isfinite(value) else rounded(value, 2)
    exponent = math.floor(math.log10(value))
    digits = 3 if value / 10**exponent < 2 else 2
    return rounded(value, digits - 1 - exponent)


def _places(sigma) -> int:
    """`decimals` of ``sigma``, `UNSURE_DECIMALS` where there is no σ."""
    places = decimals(sigma)
    return UNSURE_DECIMALS if places is None else places


def row_places(sigmas) -> int:
    """One precision for a row of numbers (x, y, z): that of its smallest usable 1σ."""
    return _places(_smallest(sigmas))


def _smallest(sigmas, scale: float = 1.0):
    """The smallest usable 1σ of a list (scaled), or None: the precision of numbers all three move."""
    usable = [s * scale for s in sigmas or [] if s is not None and math.isfinite(s) and s > 0]
    return min(usable) if usable else None


def answer(calibration: dict) -> dict:
    """The recommended pose of calibration.json as the box shows it: every number as text.

    position_mm: x, y, z with their 1σ, all three at the precision of the smallest; quaternion
    (x, y, z, w) and roll-pitch-yaw (deg) at the precision of the smallest rotation 1σ (a quaternion
    component moves by half the angle in rad); rotation_sigma_deg: the small rotations about the
    parent's x, y, z axes, at one precision too.
    """
    key = sensor_key(calibration)
    pose = sensor_pose(calibration)
    sigma = calibration.get("uncertainty") or {}
    translation_sigma = list(sigma.get("translation_mm") or [None] * 3)
    rotation_sigma = list(sigma.get("rotation_deg") or [None] * 3)
    angle_places, position_places = _places(_smallest(rotation_sigma)), row_places(translation_sigma)
    quat_places = _places(_smallest(rotation_sigma, math.radians(1) / 2))
    rpy = from_matrices(pose.rotation, "rpy-deg")[0]
    return {
        "key": key,
        "parent": SENSOR_KEYS[key],
        "position_mm": [with_sigma(v, s, position_places) for v, s in zip(pose.translation_m * 1e3, translation_sigma)],
        "quaternion_xyzw": [rounded(q, quat_places) for q in pose.quat_xyzw],
        "rpy_deg": [rounded(a, angle_places) for a in rpy],
        "rotation_sigma_deg": [
            None if s is None else rounded(s, _places(s) if decimals(s) is None else angle_places)
            for s in rotation_sigma
        ],
    }


def _row(label: str, names: str, values) -> str:
    cells = "".join(f"<td>{escape(n)} <b>{escape(v)}</b></td>" for n, v in zip(names.split(), values))
    return f"<tr><th>{label}</th>{cells}</tr>"


def expectation(calibration: dict) -> str:
    """One line: what the answer predicts of a pose it has not seen (leave-one-pose-out), and what
    its own 1σ is; nothing where the fit had no validation."""
    validation = calibration.get("validation") or {}
    if validation.get("loo_px_median") is None:
        return ""

    def spread(unit: str) -> str:
        median, p95 = (significant(validation.get(f"loo_{unit}_{key}")) for key in ("median", "p95"))
        return f"{median} {unit} median, {p95} {unit} in 95 %"

    if validation.get("loo_mm_median") is None:
        said = f"predicts an unseen pose to {spread('px')} in the image"
    else:
        said = f"predicts an unseen pose to {spread('mm')} ({spread('px')})"
    poses = validation.get("poses")
    return f"This answer {said}" + (f", each of {poses} poses predicted from the others." if poses else ".")


def arm_text(calibration: dict) -> str:
    """The arm error model's sentence (calibration.json ``arm_model.meaning``) and which answer holds
    for which readings; nothing where no model was chosen (the readings are used as reported)."""
    arm = calibration.get("arm_model") or {}
    if arm.get("name", "plain") == "plain" or not arm.get("meaning"):
        return ""
    return (
        f"{arm['meaning']} The numbers below are for corrected readings; for the readings as the arm reports "
        "them use the plain answer in export/camera_pose.yaml."
    )


def sigma_text(calibration: dict) -> str:
    """What the 1σ beside the numbers means, in a sentence."""
    shown = answer(calibration)
    sigma = (calibration.get("uncertainty") or {}).get("translation_mm")
    if not sigma:
        return "No 1σ is known for this answer: its numbers are given in full."
    spread = [p.split(" ± ")[1] for p in shown["position_mm"] if " ± " in p]
    low, high = min(spread, key=float), max(spread, key=float)
    within = f"{low} mm" if low == high else f"{low}–{high} mm"
    return (
        f"The 1σ (± {within} here) is how far the answer itself may be from the true pose, from the "
        "session's own noise: a repeat of the session would land within it about two times in three. "
        "The prediction above is larger: it also carries the new pose's own robot and detection error."
    )


def answer_html(calibration: dict, figure: str = "", exports: str = "") -> str:
    """The box: what the answer is, what to expect of it and what its 1σ means, the numbers, the
    warnings, ``figure`` (the rig picture's HTML) beside them and ``exports`` (where the files are)
    under them."""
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
    expect = expectation(calibration)
    lead = (
        f'<p class="spotcal-expect"><strong>What to expect:</strong> {escape(expect)} '
        f'(<a href="#{VALIDATION_ANCHOR}">per pose</a>)</p>'
        if expect
        else ""
    )
    arm = arm_text(calibration)
    if arm:
        lead += (
            f'<p class="spotcal-expect"><strong>The arm:</strong> {escape(arm)} '
            f'(<a href="#{ARM_ANCHOR}">the arm\'s error</a>)</p>'
        )
    conventions = (
        f'<p class="spotcal-small">{escape(sigma_text(calibration))} '
        f"* Small rotations about the {parent} frame's x, y, z axes that cover the "
        f"uncertainty, not the 1σ of roll, pitch or yaw. The camera's pose in {PARENTS[parent]}: "
        f"p_{parent} = R · p_camera + t; {escape(CONVENTION_TEXT)}. Roll, pitch, yaw turn about the fixed "
        f"{parent} x, y, z axes: R = Rz(yaw)·Ry(pitch)·Rx(roll). "
        f"Method {escape(label(method))}: {counts}{rejected} rejected.</p>"
    )
    return (
        f'<section id="answer" class="spotcal-answer"><h2>The answer: {escape(shown["key"])}</h2>{warnings}{lead}'
        f'<div class="spotcal-answer-body"><div><table>{"".join(rows)}</table>{conventions}</div>{figure}</div>'
        f"{exports}</section>"
    )
