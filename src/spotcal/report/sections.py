"""Which sections a session's report has, from what decides its jobs (`spotcal.session.outline`):
a page per session kind and target, so that no section stands empty for what the kind never has."""

from __future__ import annotations

from dataclasses import dataclass

from ..session.outline import Outline

# Each section's name in the table of contents, which fits on one line above the answer box.
SHORT = {
    "answer": "Answer",
    "frames": "Frames",
    "detect": "Detection",
    "camera": "Intrinsics",
    "calibrate": "Calibration",
    "arm": "Arm's error",
    "methods": "Methods",
    "thesis": "Thesis",
    "plan": "Next poses",
    "study": "Planning study",
    "exports": "Exports",
    "tables": "Tables",
    "truth": "Truth",
}


@dataclass(frozen=True)
class Section:
    """One heading of the report: ``id`` its anchor (and what `notebook.show_section` shows)."""

    id: str
    title: str
    intro: str = ""

    @property
    def short(self) -> str:
        return SHORT[self.id]


def sections(found: Outline, study: bool = False) -> list[Section]:
    """The report's sections in page order for a session of ``found``'s kind and target; ``study``:
    whether the run made the simulated planning study (results/plan_study/) for it."""
    calibration, dots = found.kind == "calibration", not found.points
    plan = found.plans()  # as the workflow plans (rules/common.smk session_stages)
    chosen = [
        Section("answer", "The answer") if calibration else None,
        Section("frames", "Frames and poses used and rejected", _frames_intro(dots, calibration)),
        Section("detect", "One frame, step by step (thesis §3.1, Fig. 9)")
        if dots
        else Section("detect", f"The {found.target} target's points in the images"),
        None
        if dots
        else Section(
            "camera",
            "The camera's intrinsics",
            "As session.yaml gives them, or estimated from the session's own views.",
        ),
        Section("calibrate", "Calibration: every method, judged by the poses it did not see") if calibration else None,
        Section("arm", "The arm's own error: modelled, shown and used", ARM_INTRO) if calibration else None,
        Section("methods", "Every method's answer") if calibration else None,
        Section("thesis", _thesis_title(calibration, found.names_calibration), THESIS_INTRO if calibration else "")
        if dots
        else None,
        Section("plan", "Next poses and when to stop (beyond the thesis, §5.5)") if plan else None,
        Section(
            "study",
            "How many poses, and which: the simulated study",
            "Planner-chosen poses against random reachable ones and a thesis-like hand spread, true error "
            "against the number of poses over many seeds (results/plan_study/, docs/planning.md).",
        )
        if plan and study and dots
        else None,
        Section("exports", "The answer for robot software (export/)") if calibration else None,
        Section("tables", "Tables"),
        Section("truth", "Accuracy against the simulator's truth") if found.truth else None,
    ]
    return [section for section in chosen if section is not None]


ARM_INTRO = (
    "A real arm's readings err mostly systematically (the same at nearby poses), which no per-pose noise "
    "model learns. Small models of that error (the target's scale, an affine correction of the effector's "
    "positions, a rotation linear in position) are fitted with the camera and kept only where they predict the "
    'held-out poses better (docs/calibration.md, "The arm\'s own error").'
)
THESIS_INTRO = (
    "The thesis's own analysis of the four-dot plate's session, beside the answer above: the Nelder–Mead "
    "dot positions, its methods 1–3 and the incremental PnP with err_curr and err_tot. Fig. 23 gives the "
    "thesis's ZYZ Euler angles φ θ ψ: with the camera looking straight down θ is near its singular 180°, "
    "where only φ − ψ is defined, so φ and ψ swinging together there (by up to 180°) is the same rotation, "
    "not a failure; the answer box gives roll-pitch-yaw and the quaternion instead."
)


def _thesis_title(calibration: bool, dot_search: bool) -> str:
    if calibration:
        return "The thesis's analysis (§3.2, §4.1, §5: Fig. 13–25, Table 1)"
    return "Dot positions in the camera frame (thesis §3.2, Fig. 13–18)" + (
        "; the dot search (§5.2.2, Table 2)" if dot_search else ""
    )


def _frames_intro(dots: bool, calibration: bool) -> str:
    rules = ["the per-pose rule of §4.2"] * dots + ["the calibration's rejection of bad poses"] * calibration
    listed = f"; {' and '.join(rules)} {'are' if len(rules) > 1 else 'is'} listed with the reasons" if rules else ""
    return f"Every frame is accounted for in frames.csv with its status{listed}."
