"""`spotcal thesis` on a hand-made static session: outputs, figures, byte-identical reruns."""

import json

import numpy as np
import pandas as pd
import pytest
import yaml

from fixtures.plates import frames_table, random_poses
from spotcal.cli import main
from spotcal.localise.tables import DOT_COLUMNS
from spotcal.session.truth import DOT_COLUMNS as TRUTH_DOT_COLUMNS


def write_session(folder, poses, pose_ids, extra=None, noise_px=0.5, seed=0):
    """session.yaml, poses.csv, truth.yaml and a detect-stage frames.csv (pixels with noise)."""
    raw, out = folder / "raw" / "still", folder / "results" / "still"
    raw.mkdir(parents=True)
    out.mkdir(parents=True)
    (raw / "session.yaml").write_text("format: spotcal-session/1\nkind: static\n")
    table = pd.DataFrame(
        {
            "frame": np.arange(len(pose_ids)),
            "pose": pose_ids,
            "file": [f"frames/{i:04d}.png" for i in range(len(pose_ids))],
            **(extra or {}),
        }
    )
    table.to_csv(raw / "poses.csv", index=False)
    first = {int(p): poses[i].tolist() for i, p in reversed(list(enumerate(pose_ids)))}
    (raw / "truth.yaml").write_text(yaml.safe_dump({"poses": {p: {"plate_in_camera": m} for p, m in first.items()}}))
    pd.DataFrame(columns=TRUTH_DOT_COLUMNS).to_csv(raw / "truth_dots.csv", index=False)
    frames = frames_table(poses, pose_ids)
    cols = [c for c in frames.columns if c[0] in "uv"]
    frames[cols] += np.random.default_rng(seed).normal(0, noise_px, (len(frames), len(cols)))
    frames.to_csv(out / "frames.csv", index=False)
    return raw, out


def run(raw, out, *extra):
    return main(["thesis", str(raw), "--results-dir", str(out.parent), *extra])


@pytest.fixture
def still(tmp_path):
    poses = np.repeat(random_poses(1, seed=21), 30, axis=0)
    return write_session(tmp_path, poses, [0] * 30)


def test_positions_and_figures_of_a_still_plate(still):
    raw, out = still
    assert run(raw, out) == 0
    positions = pd.read_csv(out / "positions.csv")
    assert list(positions.columns) == ["frame", "pose", *DOT_COLUMNS, "g", "error"]
    assert len(positions) == 30
    poses = pd.read_csv(out / "pose_positions.csv")
    assert list(poses.columns) == ["pose", "frames", *DOT_COLUMNS, "X", "Y", "Z", "g_max", "error_max"]
    manifest = json.loads((out / "thesis_figures.json").read_text())
    files = [e["file"] for e in manifest]
    assert files == ["plots/localise_scatter.png", "plots/localise_running_mean.png", "plots/localise_accuracy.png"]
    assert all((out / f).is_file() for f in files)
    running = pd.read_csv(out / "tables/localise_running_mean.csv")
    assert running["dz_centre_m"].iloc[-1] == pytest.approx(0, abs=1e-12)


def test_rerun_is_byte_identical(still):
    raw, out = still
    run(raw, out)
    first = {p.name: p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}
    run(raw, out)
    second = {p.name: p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}
    assert first == second


def test_height_session_gets_fig_17(tmp_path):
    base = random_poses(1, seed=22)[0]
    heights = np.repeat([0.0, 0.02, 0.04, 0.06], 3)
    poses = np.repeat(base[None], 12, axis=0)
    poses[:, 2, 3] -= heights  # raised towards a camera looking along the plate normal
    raw, out = write_session(tmp_path, poses, np.repeat(np.arange(4), 3), {"height": heights}, noise_px=0.2)
    assert run(raw, out) == 0
    table = pd.read_csv(out / "tables/localise_height.csv")
    np.testing.assert_allclose(table["dZ_m"], table["height_m"], atol=3e-3)


def test_missing_frames_csv_is_reported_not_raised(tmp_path, capsys):
    raw, out = write_session(tmp_path, random_poses(2, seed=23), [0, 1])
    (out / "frames.csv").unlink()
    with pytest.raises(SystemExit):
        run(raw, out)
    assert "frames.csv: file not found" in capsys.readouterr().err
    assert "frames.csv" in (out / "problems.csv").read_text()
