"""Camera intrinsics from a session's own board views (``cv2.calibrateCamera``), or the camera
session.yaml states, recorded with its per-view fit: camera.json (docs/outputs.md).

Its own stage, between detect and calibrate: it has its own rule, outputs and figures, reads only
the detected points (points.csv), and the calibration reads its camera.json. Offers:

* ``stage``: the rule `estimate_intrinsics`; ``cli``: ``spotcal intrinsics``
* ``estimate``: `views_of`, `estimate`, `fit_given`, `Views`, `MIN_VIEWS` (the calibration's own fit)
* ``outputs``: `read_camera_json`
"""
