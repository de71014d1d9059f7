# Input functions and session discovery shared by every stage.
from pathlib import Path

from spotcal.session import discover_sessions

RAW = Path(config["raw_dir"])
RESULTS = Path(config["results_dir"])
SIMULATED = config.get("simulated_sessions", {}) if config.get("simulate", True) else {}


def _all_sessions():
    return sorted(set(discover_sessions(RAW)) | set(SIMULATED))


SESSIONS = _all_sessions()


wildcard_constraints:
    session="[A-Za-z0-9_-]+",


def raw(session, name):
    return str(RAW / session / name)


def res(session, name):
    return str(RESULTS / session / name)


def session_inputs(wildcards):
    """The files of a raw session that every stage reads."""
    return {"session_yaml": raw(wildcards.session, "session.yaml"), "poses": raw(wildcards.session, "poses.csv")}


def all_targets():
    return [res(s, "frames.csv") for s in SESSIONS]
