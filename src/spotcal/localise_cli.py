"""``spotcal localise``: positions.csv and pose_positions.csv (and optionally the figures) of a session."""

from __future__ import annotations

from pathlib import Path

from .io import write_csv, write_json
from .localise import START_POINTS
from .localise_tables import localise_session, pose_table, read_ok_frames
from .problems import guard
from .session import load_session


def add_arguments(parser) -> None:
    parser.add_argument("session", type=Path, help="the session folder (data/raw/<name>)")
    parser.add_argument("--frames", type=Path, help="frames.csv of the detect stage (default: <results>/frames.csv)")
    parser.add_argument("--results", type=Path, help="output folder (default: results/<session name>)")
    parser.add_argument("--no-undistort", action="store_true",
                        help="ignore lens distortion as the thesis did (costs millimetres; docs/localisation.md)")
    parser.add_argument("--starts", choices=START_POINTS, default="thesis",
                        help="Nelder-Mead start points: the thesis's eq. 27-32, or also both IPPE poses")
    parser.add_argument("--figures", action="store_true", help="also write the Fig. 13-18 / accuracy figures")


def true_plate_in_camera(folder: Path) -> dict | None:
    """pose -> true plate_in_camera (4x4) of a simulated session (spotcal.truth), else None."""
    if not (Path(folder) / "truth.yaml").is_file():
        return None
    from .truth import load_truth

    return {p: t.plate_in_camera.matrix for p, t in load_truth(folder).poses.items()}


def localise_outputs(session_dir, frames_csv, out, undistort: bool = True, starts: str = "thesis"):
    """Write positions.csv and pose_positions.csv; return (session, ok frames, positions, pose table)."""
    session = load_session(session_dir)
    frames = read_ok_frames(frames_csv)
    positions = localise_session(session, frames, undistort=undistort, starts=starts)
    poses = pose_table(positions, session.capture.max_error)
    write_csv(Path(out) / "positions.csv", positions)
    write_csv(Path(out) / "pose_positions.csv", poses)
    return session, frames, positions, poses


def figure_outputs(session, frames, positions, poses, out) -> Path:
    """The figures that apply to the session and the manifest localise_figures.json."""
    from .localise_figures import make_figures

    entries = make_figures(session, frames, positions, poses, Path(out), true_plate_in_camera(session.folder))
    return write_json(Path(out) / "localise_figures.json", entries)


def run(args) -> int:
    out = args.results or Path("results") / args.session.name
    frames_csv = args.frames or out / "frames.csv"
    with guard("localise", out / "problems.csv", args.session.name):
        result = localise_outputs(args.session, frames_csv, out, not args.no_undistort, args.starts)
        if args.figures:
            figure_outputs(*result, out)
    session, _, positions, poses = result
    print(f"{session.name}: {len(positions)} frames, {len(poses)} poses localised -> {out}")
    return 0
