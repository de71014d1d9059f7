"""``spotcal calibrate``: camera_in_base of a calibration session from its detect and localise outputs."""

from __future__ import annotations

from pathlib import Path

from .problems import geometry_conditioning, guard, require_poses

DEFAULT_BOOTSTRAP = 200


def add_arguments(parser) -> None:
    parser.add_argument("session", type=Path, help="session folder (data/raw/<name>)")
    parser.add_argument("--results-dir", type=Path, default=Path("results"),
                        help="results root; inputs and outputs default to <results-dir>/<name>/")
    parser.add_argument("--frames", type=Path, help="frames.csv of the detect stage")
    parser.add_argument("--positions", type=Path, help="pose_positions.csv of the localise stage")
    parser.add_argument("--out", type=Path, help="output folder (default <results-dir>/<name>)")
    parser.add_argument("--bootstrap", type=int, default=DEFAULT_BOOTSTRAP, help="bootstrap resamples over poses")


def calibrate_stage(session_dir, frames_csv, positions_csv, out_dir, bootstrap: int = DEFAULT_BOOTSTRAP) -> list[Path]:
    """Run the stage inside the problems.csv guard; returns the files written."""
    from .calibrate.observations import pose_data
    from .calibrate.outputs import write_outputs
    from .calibrate.pipeline import calibrate
    from .calibrate.methods import centres_in_base
    from .session import load_session

    out_dir = Path(out_dir)
    with guard("calibrate", out_dir / "problems.csv", Path(session_dir).name) as recorder:
        session = load_session(session_dir)
        data, dropped, pixel_px = pose_data(session, frames_csv, positions_csv)
        require_poses(len(data), frames_csv)
        _, warning = geometry_conditioning(centres_in_base(data, session.plate.in_effector), session.folder / "poses.csv")
        if warning:
            recorder.add(session.folder / "poses.csv", warning)
        result = calibrate(session, data, dropped, pixel_px, frames_csv, bootstrap)
        return write_outputs(result, out_dir)


def run(args) -> int:
    name = args.session.name
    folder = args.results_dir / name
    written = calibrate_stage(args.session, args.frames or folder / "frames.csv",
                              args.positions or folder / "pose_positions.csv", args.out or folder, args.bootstrap)
    for path in written:
        print(path)
    return 0
