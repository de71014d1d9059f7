"""The thesis analysis's figures and tables, each added to its one manifest (thesis_figures.json):
Fig. 22–25 and Table 1 of a calibration session, Table 2 of a dot search."""

from __future__ import annotations

import pandas as pd

from ..core.figures import Manifest
from ..core.tables import write_csv
from ..core.transforms import Transform
from . import plots
from .metrics import error_vs_position


def add_calibration_figures(
    manifest: Manifest,
    incremental: pd.DataFrame,
    methods: pd.DataFrame,
    recommended: Transform,
    method3: Transform,
    poses,
    centre_in_camera_m,
    centres_in_base_m,
) -> None:
    """Fig. 22–25 under plots/; under tables/ Table 1 per step (``incremental``) and per method
    (``methods``: methods 1–3 and the engine's recommended answer) and the Fig. 25 values.
    ``recommended``: the camera Fig. 22 shows; ``method3``: the matrix of Fig. 25, at the plate
    centres ``centres_in_base_m`` of ``poses``."""
    out = manifest.folder
    by_position = error_vs_position(method3, poses, centre_in_camera_m, centres_in_base_m)
    write_csv(out / "tables" / "table1_errors.csv", incremental[["step", "poses", "err_curr_m", "err_tot_m"]])
    write_csv(out / "tables" / "table1_methods.csv", methods)
    write_csv(out / "tables" / "fig25_error_vs_position.csv", by_position)
    manifest.add(
        plots.plot_positions(centres_in_base_m, recommended),
        "plots/fig22_positions.png",
        "Fig. 22: measurement positions",
        "Plate centres in the base frame (robot readings), the robot base at the origin and the "
        "recommended camera position with its optical axis.",
    )
    manifest.add(
        plots.plot_drift(incremental),
        "plots/fig23_drift.png",
        "Fig. 23: change of the calibration during the process",
        "|i − i0| of method 3's translation and Euler angles (ZYZ, and roll-pitch-yaw) against "
        "the number of poses, i0 the value after the 4th pose.",
    )
    manifest.add(
        plots.plot_errors(incremental),
        "plots/fig24_errors.png",
        "Fig. 24 / Table 1: errors per step",
        "err_curr: mean Δp (eq. 35) over the pairs used at step j; err_tot: over all pairs, "
        "with method 3's matrix of step j.",
    )
    manifest.add(
        plots.plot_error_vs_position(by_position),
        "plots/fig25_error_vs_position.png",
        "Fig. 25: error against position",
        "Δp of every pose with method 3's final matrix against the localised C_z, C_x, C_y.",
    )


def add_dot_search(manifest: Manifest, table: pd.DataFrame, calibration_session: str) -> None:
    """Table 2 under tables/ and δp per point under plots/."""
    write_csv(manifest.folder / "tables" / "table2_dot_search.csv", table)
    manifest.add(
        plots.plot_dot_search(table, calibration_session),
        "plots/table2_dot_search.png",
        "Table 2: dot search",
        f"Points localised in the camera frame, mapped to base with camera_in_base of "
        f"'{calibration_session}', against the same points measured in base (δp = measured − computed).",
    )
