"""The ground floor every stage stands on; nothing here imports a stage (tests/test_layout.py).

Offers to every package:

* ``errors``: `SessionError` (bad input), `FrameMismatch`, the exit statuses `EXIT_BAD_INPUT`, `EXIT_FAILED`
* ``io``: the atomic writers (`write_text`, `write_json`, `write_yaml`, `atomic_path`) and checked
  readers (`read_json`, `read_yaml`, `read_regular`, `check_regular_file`)
* ``tables``: `write_csv`, `read_csv_checked`
* ``transforms``: `Transform`; ``rotations``: the named rotation conventions (`CONVENTIONS`)
* ``camera``: `Camera` and the one lens model (`project_px`, `undistort_px`, `distort_px`, `pinhole_rays`)
* ``robot``: `load_robot`, `Robot` (the arm's kinematics); ``nelder_mead``: batched Nelder–Mead
* ``figures``: `save_figure`, `Manifest`; ``labels``: `label`; ``cache``: `cached`
"""
