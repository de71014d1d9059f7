$schema: "https://json-schema.org/draft/2020-12/schema"
title: spotcal workflow configuration
type: object
additionalProperties: false
required: [raw_dir, results_dir]
properties:
  raw_dir: {type: string, default: data/raw, description: every folder with a session.yaml here is analysed}
  results_dir: {type: string, default: results}
  logs_dir: {type: string, default: logs, description: "logs/<session>/<rule>.log and .benchmark.tsv"}
  simulate:
    # `--config simulate=false` arrives as the string "false"
    enum: [true, false, "true", "false"]
    default: true
    description: "false: never generate the simulated sessions"
  simulated_sessions:
    type: object
    default: {}
    # session names (spotcal.session.limits.check_session_name): none ending in 20 copies of one part,
    # which Snakemake refuses in a wildcard (PeriodicWildcardError) while it builds the DAG
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$", not: {pattern: "(.+)\\1{19}$"}}
    additionalProperties:
      type: object
      required: [scenario]
      properties:
        scenario: {type: string, enum: [lab, still, height, tilt, dot_search, chessboard, charuco, circles, asymmetric_circles]}
        setup: {enum: [eye_to_hand, eye_in_hand], description: "board scenarios: where the camera is"}
        seed: {type: integer}
        distance_m: {type: number, exclusiveMinimum: 0}
        calibration:
          type: string
          pattern: "^[A-Za-z0-9_-]+$"
          description: the calibration session whose camera_in_base maps a static session into the base frame
  plan:
    type: object
    additionalProperties: false
    description: "next-best-pose planning (docs/planning.md)"
    properties:
      count: {type: [integer, "null"], minimum: 1, description: "poses to propose; null: until the stopping rule says enough"}
      target_mm: {type: number, exclusiveMinimum: 0, description: "stopping rule: predicted 1 sigma of each translation component"}
      target_deg: {type: number, exclusiveMinimum: 0, description: "stopping rule: predicted 1 sigma of each rotation component"}
      seed: {type: integer}
      candidates: {type: integer, minimum: 1}
      hull_margin_m: {type: number, minimum: 0, description: "a board session with Cartesian readings: candidates at most this far outside the recorded positions' hull (m)"}
      depth_margin: {type: number, minimum: 0, description: "a board session: the range of target distances seen, widened by this fraction each way"}
      study_seeds: {type: integer, minimum: 1}
      study:  # `--config plan="{study: false}"` arrives as the string "false"
        enum: [true, false, "true", "false", auto]
        default: auto
        description: "run the simulated planner study (results/plan_study/) and show it in calibration reports; auto: when some session is simulated"
      criterion: {enum: [a, d]}
  export:
    type: object
    additionalProperties: false
    description: "the answer for robot software (results/<session>/export/; docs/outputs.md)"
    properties:
      frame_id: {type: [string, "null"], description: "the receiving software's name of the base (eye-to-hand) or flange/tool frame (eye-in-hand); null: base_link / tool0"}
      child_frame_id: {type: string, description: "its name of the camera's optical frame"}
