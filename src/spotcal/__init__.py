"""spotcal: offline eye-to-hand robot-camera calibration from a four-dot plate."""

__version__ = "0.1.0"
