# The lab's own sessions and the parameters (validated against workflow/schemas/config.schema.yaml).
# `make demo` layers config/demo.yaml over this: the thesis's experiments on the digital twin.
raw_dir: data/raw          # every folder with a session.yaml here is analysed
results_dir: results
logs_dir: logs              # logs/<session>/<rule>.log and .benchmark.tsv
simulate: true             # false: never generate the simulated_sessions (none here; config/demo.yaml has them)
# Next-best-pose planning (docs/planning.md); every key optional.
plan:
  target_mm: 1.0            # stopping rule: predicted 1 sigma of each translation component
  target_deg: 0.1           # ... and of each rotation component
  study: auto               # the simulated planner study (results/plan_study/) in calibration reports:
                            # auto = when some session is simulated (make demo); computed once, then cached
  study_seeds: 20
# The answer for robot software (results/<session>/export/): tf frame names; every key optional.
export:
  child_frame_id: camera_optical_frame   # the camera's optical frame (z forward, x right, y down)

