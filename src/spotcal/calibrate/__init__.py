"""Robot–camera calibration (thesis §4.1, §5): camera_in_base, its uncertainty and the evidence.

``observations`` reads the detect/localise outputs into per-pose arrays; ``methods`` holds the
thesis's three methods (method 3, incremental PnP on plate centres, is its choice); ``refine`` the
all-dots Levenberg–Marquardt fit; ``robust`` the bad-pose test; ``uncertainty`` the 1σ;
``ideal`` the ideal-estimator bound; ``pipeline`` ties them; ``outputs`` writes the contract files.
"""
