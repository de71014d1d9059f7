# Session discovery, the per-kind output lists (docs/outputs.md) and paths shared by every stage.
# Everything here runs while Snakemake builds the DAG, where one exception stops every session:
# what a session folder holds is read only through spotcal.session.outline, which never raises,
# and input functions name only regular files inside the session (docs/robustness.md).
import functools
import os
import re
import sys
from pathlib import Path

from spotcal.session.outline import TARGET_TYPES, Outline, discover_sessions, outline, skipped_sessions, usable_file

RAW = Path(config["raw_dir"])
RESULTS = Path(config["results_dir"])
LOGS = Path(config.get("logs_dir", "logs"))
SIMULATE = config.get("simulate", True) in (True, "true")
SIMULATED = config.get("simulated_sessions", {}) if SIMULATE else {}
SESSIONS = sorted(set(discover_sessions(RAW)) | set(SIMULATED))
SKIPPED = {name: why for name, why in skipped_sessions(RAW).items() if name not in SESSIONS}  # listed on the index
# Jobs, and the notebook kernels they start, in `--sdm conda` environments (envs/*.yaml) import
# the library from this checkout; in the pinned venv it is the same (editable) install.
SRC = Path(workflow.basedir) / "src"
os.environ.update(PYTHONPATH=os.pathsep.join(filter(None, [str(SRC), os.environ.get("PYTHONPATH")])))

# What each stage writes into results/<session>/ (docs/outputs.md): one name per file for every
# target; which stages a session runs follows from its kind and target (`session_stages`).
EXPORT_FILES = [
    "static_transform.launch.py",
    "static_transform.sh",
    "camera_pose.yaml",
    "controller.yaml",
    "README.txt",
    "arm_correction.yaml",
]
STAGE_OUTPUTS = {
    "detect": ["frames.csv", "points.csv", "detection_poses.csv", "detect_figures.json"],
    "intrinsics": ["camera.json", "intrinsics_figures.json"],
    "calibrate": [
        "calibration.json",
        "camera_pose.ros.yaml",
        "camera_pose.txt",
        "calibrate_figures.json",
        *[f"export/{name}" for name in EXPORT_FILES],
    ],
    "thesis": ["positions.csv", "pose_positions.csv", "thesis_figures.json"],
    "thesis_calibration": ["incremental.csv", "thesis.json"],
    "plan": ["plan.csv", "plan_figures.json"],
}
# The simulated planner study (results/plan_study/), shown in every calibration session's report:
# by default only where sessions are simulated (make demo): a lab's report shows the lab's sessions.
PLAN = config.get("plan", {})
_STUDY = str(PLAN.get("study", "auto")).lower()
STUDY = bool(SIMULATED) if _STUDY == "auto" else _STUDY == "true"
STUDY_OUTPUTS = ["plan_study_figures.json", "plots/plan_study.png", "tables/plan_study.csv", "headline.json"]


# Only this run's sessions: a name read from a session (`calibration:`) never makes a folder of its own.
wildcard_constraints:
    session="|".join(re.escape(name) for name in SESSIONS) or "(?!)",


def raw(session, name):
    return str(RAW / session / name)


def res(session, name):
    return str(RESULTS / session / name)


def log_file(rule):
    return str(LOGS / "{session}" / f"{rule}.log")


def bench_file(rule):
    return str(LOGS / "{session}" / f"{rule}.benchmark.tsv")


def shared_threads(wildcards):
    """Threads of a job every session runs (decoding, writing frames): the run's cores shared by its
    sessions that have frames, all of them for one such session; one for a session of
    observations.csv, which reads no image (counted, it left kuka2's detect job one of the two
    cores beside jin2023's: benchmarks/real.py). A job given both cores holds them through its
    one-thread parts too (imports, figures): three sessions ran 7.0x decoding with 4 threads a job,
    5.6x with 1 (benchmarks/pipeline.py). Without a core count (a cluster), the 4 a job used before."""
    if not has_frames(wildcards.session):
        return 1
    return cores_over(sum(map(has_frames, SESSIONS)))


def calibration_threads(wildcards):
    """Threads of a calibration job, whose pieces (leave-one-pose-out refits, the noise model's
    searches, the figures: `spotcal.core.parallel`) are CPU work whatever the session reads: the
    run's cores shared by its calibration sessions. Without a core count (a cluster), 4."""
    return cores_over(sum(session_outline(s).kind == "calibration" for s in SESSIONS))


def cores_over(jobs: int) -> int:
    """The run's cores shared by ``jobs`` jobs, at least one each; 4 without a core count (a cluster)."""
    cores = workflow.resource_settings.cores
    return 4 if cores is None else max(1, cores // max(1, jobs))


def has_frames(session) -> bool:
    """Whether the session's jobs read or write its frames (not a session of observations.csv)."""
    return "observations" not in session_outline(session).named_files


def simulated_sessions():
    """The declared simulated sessions, as a pattern (only these are ever written into raw/)."""
    return "|".join(re.escape(name) for name in sorted(SIMULATED)) or "(?!)"


def calibration_first(wildcards):
    """Priority of a session's jobs: calibration sessions' first. Their chains (detection, the
    calibration, its accuracy and figures) are a run's longest, and one started last leaves the
    other core idle at the end (make demo: 14 idle core-seconds, not 20; docs/history/workflow.md)."""
    return 1 if session_outline(wildcards.session).kind == "calibration" else 0


def session_inputs(wildcards):
    """The files of a raw session that every stage reads, where they are regular files inside the
    session; anything else (missing, a folder, a FIFO, a link out) is left to the stage to report
    in problems.csv, so that it does not stop the other sessions."""
    files = {"session_yaml": raw(wildcards.session, "session.yaml"), "poses": raw(wildcards.session, "poses.csv")}
    return {key: path for key, path in files.items() if on_disk_or_simulated(wildcards.session, path)}


@functools.cache
def session_outline(session) -> Outline:
    """What decides the session's jobs (spotcal.session.outline), else what its simulation will write."""
    if session not in SIMULATED or usable_file(RAW / session, "session.yaml"):
        return outline(RAW / session)
    spec = SIMULATED[session]
    board = spec.get("scenario") in TARGET_TYPES  # the twin's board scenarios are named after their target
    kind = "calibration" if board or spec.get("scenario") == "lab" else "static"
    named = spec.get("calibration")
    target = spec["scenario"] if board else "four_dots"
    return Outline(kind, named, named is not None, truth=True, truth_dots=not board, truth_points=True, target=target)


def sessions_of(kind=None, dots=None, plans=None):
    """The run's sessions of ``kind`` (calibration, static; None: either) and of the four-dot plate
    (``dots`` True), of any other target (False) or of either (None), that the workflow plans for
    (``plans`` True: `Outline.plans`), does not (False) or either (None), as a wildcard pattern."""
    names = [
        s
        for s in SESSIONS
        if kind in (None, session_outline(s).kind)
        and dots in (None, not session_outline(s).points)
        and plans in (None, bool(session_outline(s).plans(s in SIMULATED)))
    ]
    return "|".join(re.escape(name) for name in names) or "(?!)"


def session_stages(session):
    """The stages a session runs: detect; a board's intrinsics; a calibration session's calibrate
    (with its export) and, where it has an arm to plan for (`Outline.plans`), plan; a four-dot session's
    thesis analysis."""
    found = session_outline(session)
    calibration = found.kind == "calibration"
    stages = ["detect"] + ["intrinsics"] * found.points + ["calibrate"] * calibration
    if not found.points:
        stages += ["thesis"] + ["thesis_calibration"] * calibration
    if found.plans(session in SIMULATED):
        stages.append("plan")
    return stages


def calibration_inputs(wildcards):
    """What a calibration session's job reads (rules/calibrate.smk): the session (`session_inputs`), its
    detection, its camera (`camera_input`) and its truth (`truth_inputs`)."""
    return {
        **session_inputs(wildcards),
        "frames": res(wildcards.session, "frames.csv"),
        "points": res(wildcards.session, "points.csv"),
        "camera": camera_input(wildcards),
        "truth": truth_inputs(wildcards),
    }


def camera_input(wildcards):
    """camera.json of the intrinsics stage for a session of any other target; the four-dot plate's
    sessions state their camera in session.yaml."""
    return [res(wildcards.session, "camera.json")] if session_outline(wildcards.session).points else []


def named_calibration(wildcards):
    """calibration.json of the calibration session a static session names, when it is one of this
    run's; else nothing, and the thesis stage says what is wrong with the name."""
    name = session_outline(wildcards.session).calibration
    if name in SESSIONS and name != wildcards.session and session_outline(name).kind == "calibration":
        return res(name, "calibration.json")
    return []


def on_disk_or_simulated(session, path):
    """A raw file that is a regular file inside its session, or that the simulate rule writes for a declared session."""
    return session in SIMULATED or usable_file(RAW / session, Path(path).name)


def stage_outputs(session):
    """What the session's stages write (docs/outputs.md), per its kind and target."""
    return [res(session, name) for stage in session_stages(session) for name in STAGE_OUTPUTS[stage]]


def has_truth(session):
    """Whether the session has (or its simulation writes) a truth.yaml: read by accuracy pages only."""
    return session_outline(session).truth


def truth_inputs(wildcards):
    """truth.yaml and truth_points.csv where the session has them (the simulator writes both); a
    measured four-dot truth may give truth_dots.csv, which is read beside truth.yaml."""
    found = session_outline(wildcards.session)
    return [raw(wildcards.session, "truth.yaml")] * found.truth + [
        raw(wildcards.session, "truth_points.csv")
    ] * found.truth_points


def named_inputs(wildcards):
    """The files a spotcal-session/2 names (observations.csv, target_points.csv) that are usable."""
    return {key: raw(wildcards.session, name) for key, name in session_outline(wildcards.session).named_files.items()}


def study_inputs(session):
    calibration = "plan" in session_stages(session) and not session_outline(session).points  # the plate's study
    return [str(RESULTS / "plan_study" / name) for name in STUDY_OUTPUTS] if STUDY and calibration else []


def report_inputs(wildcards):
    return {
        "notebook": "notebooks/report.py",
        "stages": stage_outputs(wildcards.session),
        "truth": truth_inputs(wildcards),
        "study": study_inputs(wildcards.session),
    }


def all_targets():
    """Every session's stage outputs (per its kind) and lab report, and the index page."""
    per_session = [path for s in SESSIONS for path in [*stage_outputs(s), res(s, "report.html")]]
    return per_session + [str(RESULTS / "index.html")]


def hold_run_lock():
    """At the start of a run: the results folder's OS-level lock for the run's lifetime
    (spotcal.runlock); a second run on the same folder, by whatever path, stops here."""
    from snakemake.exceptions import WorkflowError
    from spotcal.runlock import RunLocked, hold_run

    try:
        hold_run(RESULTS)
    except RunLocked as exc:
        raise WorkflowError(f"spotcal: {exc}") from None


NO_SESSIONS = """
No session in {raw}/ (and none simulated). Put each session in a folder of its own there: session.yaml
and poses.csv beside its frames (docs/session-format.md; `spotcal import` makes one from a pose file
and images), then run `make report` again. Or run `make demo` for the thesis's experiments on the
digital twin (config/demo.yaml)."""


def print_problems():
    """At the end of a run: which sessions had bad input, with file, row and message, and which
    folders were skipped; that there was no session at all, and how to add one."""
    from spotcal.problems import summary

    if not SESSIONS:
        print(NO_SESSIONS.format(raw=RAW), file=sys.stderr)
    text = summary(RESULTS, SESSIONS)
    if text:
        print(f"\nProblems found (also in results/<session>/problems.csv):\n{text}", file=sys.stderr)
    for name, why in SKIPPED.items():
        print(f"\nFolder {RAW / name} {why}", file=sys.stderr)


def write_index_anyway():
    """After a failed run: results/index.html from what exists (rule index waits for every report),
    so each session shows its report or the stage it failed at and its problems."""
    from spotcal.report.index import write_index

    path = RESULTS / "index.html"
    try:
        write_index(path, SESSIONS, RESULTS, RAW, SKIPPED)
    except Exception as exc:  # the run has failed already: say so in one line, do not hide its error
        print(f"\nCould not write {path}: {exc}", file=sys.stderr)
        return
    print(f"\nIndex of what was made: {path}", file=sys.stderr)
