# Session discovery, the per-kind output lists (docs/outputs.md) and paths shared by every stage.
import os
import sys
from pathlib import Path

from spotcal.core.errors import SessionError
from spotcal.core.io import read_yaml
from spotcal.session.load import discover_sessions

RAW = Path(config["raw_dir"])
RESULTS = Path(config["results_dir"])
LOGS = Path(config.get("logs_dir", "logs"))
SIMULATE = config.get("simulate", True) in (True, "true")
SIMULATED = config.get("simulated_sessions", {}) if SIMULATE else {}
SESSIONS = sorted(set(discover_sessions(RAW)) | set(SIMULATED))
# Jobs, and the notebook kernels they start, in `--sdm conda` environments (envs/*.yaml) import
# the library from this checkout; in the pinned venv it is the same (editable) install.
SRC = Path(workflow.basedir) / "src"
os.environ.update(PYTHONPATH=os.pathsep.join(filter(None, [str(SRC), os.environ.get("PYTHONPATH")])))

# What each stage writes into results/<session>/ (docs/outputs.md), and which stages run per kind.
STAGE_OUTPUTS = {
    "detect": ["frames.csv", "detection_poses.csv", "detect_figures.json"],
    "localise": ["positions.csv", "pose_positions.csv", "localise_figures.json"],
    "calibrate": [
        "calibration.json",
        "incremental.csv",
        "camera_in_base.ros.yaml",
        "camera_in_base.txt",
        "calibrate_figures.json",
    ],
    "dot_search": ["dot_search_figures.json"],
    "plan": ["plan.csv", "plan_figures.json"],
}
TRUTH_OUTPUTS = {"calibrate": ["accuracy.json"]}  # simulated sessions only: errors against truth
KIND_STAGES = {"calibration": ["detect", "localise", "calibrate", "plan"], "static": ["detect", "localise"]}
# The simulated planner study (results/plan_study/), shown in every calibration session's report:
# by default only where sessions are simulated (a captured-only run does not pay for it unless asked).
_STUDY = str(config.get("plan", {}).get("study", "auto")).lower()
STUDY = SIMULATE if _STUDY == "auto" else _STUDY == "true"
STUDY_OUTPUTS = ["plan_study_figures.json", "plots/plan_study.png", "tables/plan_study.csv", "headline.json"]


wildcard_constraints:
    session="[A-Za-z0-9_-]+",


def raw(session, name):
    return str(RAW / session / name)


def res(session, name):
    return str(RESULTS / session / name)


def log_file(rule):
    return str(LOGS / "{session}" / f"{rule}.log")


def bench_file(rule):
    return str(LOGS / "{session}" / f"{rule}.benchmark.tsv")


def session_inputs(wildcards):
    """The files of a raw session that every stage reads. A captured session's missing poses.csv
    is left to the stage to report (problems.csv), so that it does not stop the other sessions."""
    files = {"session_yaml": raw(wildcards.session, "session.yaml"), "poses": raw(wildcards.session, "poses.csv")}
    return {key: path for key, path in files.items() if on_disk_or_simulated(wildcards.session, path)}


def session_settings(session):
    """session.yaml of a session on disk, else what the declared simulated session will be."""
    path = Path(raw(session, "session.yaml"))
    if path.is_file():
        try:
            doc = read_yaml(path)
        except SessionError:
            doc = None  # the detect stage reports it in problems.csv
        return doc if isinstance(doc, dict) else {}
    spec = SIMULATED.get(session, {})
    kind = "calibration" if spec.get("scenario") == "lab" else "static"
    return {"kind": kind, **({"calibration": spec["calibration"]} if "calibration" in spec else {})}


def session_stages(session):
    settings = session_settings(session)
    stages = list(KIND_STAGES[settings.get("kind", "calibration")])
    if settings.get("kind") == "static" and settings.get("calibration"):
        stages.append("dot_search")
    return stages


def on_disk_or_simulated(session, path):
    """A raw file that exists, or that the simulate rule writes for a declared session."""
    return session in SIMULATED or Path(path).is_file()


def stage_outputs(session):
    """What the session's stages write (docs/outputs.md), per its kind; accuracy where there is truth."""
    truth = has_truth(session)
    return [
        res(session, name)
        for stage in session_stages(session)
        for name in STAGE_OUTPUTS[stage] + (TRUTH_OUTPUTS.get(stage, []) if truth else [])
    ]


def has_truth(session):
    """Whether the session has (or its simulation writes) truth.yaml: read by accuracy pages only."""
    return on_disk_or_simulated(session, raw(session, "truth.yaml"))


def truth_inputs(session):
    """truth.yaml / truth_dots.csv of simulated sessions (read only by the report's accuracy section)."""
    paths = [raw(session, "truth.yaml"), raw(session, "truth_dots.csv")]
    return [p for p in paths if on_disk_or_simulated(session, p)]


def study_inputs(session):
    calibration = "plan" in session_stages(session)
    return [str(RESULTS / "plan_study" / name) for name in STUDY_OUTPUTS] if STUDY and calibration else []


def report_inputs(wildcards):
    return {
        "notebook": "notebooks/report.py",
        "stages": stage_outputs(wildcards.session),
        "truth": truth_inputs(wildcards.session),
        "study": study_inputs(wildcards.session),
    }


def all_targets():
    """Every session's stage outputs (per its kind) and lab report, and the index page."""
    per_session = [path for s in SESSIONS for path in [*stage_outputs(s), res(s, "report.html")]]
    return per_session + [str(RESULTS / "index.html")]


def print_problems():
    """At the end of a run: which sessions had bad input, with file, row and message."""
    from spotcal.problems import summary

    text = summary(RESULTS, SESSIONS)
    if text:
        print(f"\nProblems found (also in results/<session>/problems.csv):\n{text}", file=sys.stderr)


def write_index_anyway():
    """After a failed run: results/index.html from what exists (rule index waits for every report),
    so each session shows its report or the stage it failed at and its problems."""
    from spotcal.report.index import write_index

    path = RESULTS / "index.html"
    try:
        write_index(path, SESSIONS, RESULTS, RAW)
    except Exception as exc:  # the run has failed already: say so in one line, do not hide its error
        print(f"\nCould not write {path}: {exc}", file=sys.stderr)
        return
    print(f"\nIndex of what was made: {path}", file=sys.stderr)
