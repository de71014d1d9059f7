"""The thesis as an analysis of a four-dot session (docs/thesis.md): what Sakowicz (2009) computed,
beside the calibration engine's answer and never feeding it.

* ``methods``: calibration methods 1-3 (§4.1) and method 3 recomputed after every pose from the
  4th on (§4.2), on the dots moved to the images of their centres (`methods.centred_start`);
* ``metrics``: eq. 35's δp, err_curr / err_tot (Table 1, Fig. 24), the Euler drift (Fig. 23), Δp
  against position (Fig. 25) and the dot search (Table 2);
* ``plots``, ``figures``: Fig. 22-25 and Table 2, and their tables;
* ``stage``: `stage.thesis_analysis`, the one job: §3.2's Nelder-Mead positions (`spotcal.localise`,
  eq. 20-34) with Fig. 13-18, methods 1-3 with Table 1 and Fig. 22-25 on the poses the engine's
  calibration.json kept, Table 2 of a dot search, and thesis_figures.json.

The calibration engine (`spotcal.calibrate.point_pipeline`) imports neither this package nor
`spotcal.localise`.
"""
