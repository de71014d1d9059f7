"""Robot–camera calibration (thesis §4.1, §5): the sensor pose, its uncertainty and the evidence.

Any target, both setups: ``points`` holds the observations (M points per pose, any missing;
eye-to-hand or eye-in-hand); ``refine`` the all-points Levenberg–Marquardt fit; ``weighting`` the
noise model and its maximum likelihood; ``robust`` the bad-pose test; ``uncertainty`` the 1σ;
``closed_forms`` OpenCV's hand-eye solutions; ``validation`` the leave-one-pose-out accuracy;
``point_pipeline`` ties them for a general session, ``synthetic`` makes rigs with known truth.
The four-dot plate (eye-to-hand): ``observations`` reads the detect/localise outputs; ``methods``
the thesis's three methods (method 3, incremental PnP on plate centres, is its choice);
``ideal`` the ideal-estimator bound; ``pipeline`` ties them; ``outputs`` writes the contract files;
``checks`` refuses too few poses and degenerate geometry.

Offers to other packages: ``stage`` and ``figures_stage`` (the rules), ``cli`` (``spotcal
calibrate``); to the planner (``plan``): ``observations`` (`PoseData`, `read_frames`,
`first_effector_per_pose`, `pooled_scatter_px`), ``uncertainty`` (`pose_information`,
`camera_covariance`, `sigma_components`), ``weighting`` (`NoiseModel`), ``robust``
(`reject_bad_poses`), ``methods`` (`method3_centres_pnp`), ``ideal`` (`measured_detection_noise`,
`synthetic_pose_data`); to the report: ``accuracy`` (`accuracy_table`, `BOUNDS`).
"""
