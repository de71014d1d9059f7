"""A session on disk (docs/session-format.md).

Offers to the stages and the workflow:

* ``load``: `load_session` (the one loader), `validate_session_yaml`
* ``model``: what a loaded session is (`Session`, `Plate`, `Detection`, `HSVBox`, ...); ``targets``:
  the targets' geometry (`Target`, `charuco_board`, `chessboard_points_m`, ...)
* ``outline``: what the workflow reads while it builds the DAG, never raising (`discover_sessions`,
  `skipped_sessions`, `outline`, `truth_notes`)
* ``frames``: the frame image checks (`check_frames`, `frame_problem`, `read_image_size`)
* ``limits``: a session's names and sizes (`session_file`, `optional_session_file`, the limits)
* ``write``: the one writer of session folders (`write_session_files`, `session_document`)
* ``truth``: `load_truth`, `load_target_truth` (accuracy code only); ``observations``:
  `read_observations`; ``legacy``: `read_legacy_config` (FraDIA's spots.cfg)
* ``import_cli``, ``bag_cli``: the ``spotcal import`` and ``import-bag`` sub-commands (through
  ``importer``, which builds a session from a controller's pose file or a ROS 2 bag, with
  `spotcal.core.tftree`)
"""
