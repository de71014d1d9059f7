"""Camera intrinsics from a session's own board views (``cv2.calibrateCamera``), or the camera
session.yaml states, recorded with its per-view fit: camera.json (docs/outputs.md).

Its own stage, between detect and calibrate, for every target but the four-dot plate (whose sessions
state their camera): it has its own rule, outputs and figures, reads only the detected points
(points.csv), and the calibration reads its camera.json. Offers:

* ``stage``: the rule `intrinsics` (`estimate_intrinsics`); ``cli``: ``spotcal intrinsics``
  (the lens fit itself is `spotcal.core.lens_fit`, which the detector and the calibration use too)
* ``outputs``: `read_camera_json`
"""
