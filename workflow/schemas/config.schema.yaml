$schema: "https://json-schema.org/draft/2020-12/schema"
title: spotcal workflow configuration
type: object
additionalProperties: false
required: [raw_dir, results_dir]
properties:
  raw_dir: {type: string, default: data/raw}
  results_dir: {type: string, default: results}
  simulate: {type: boolean, default: true}
  simulated_sessions:
    type: object
    default: {}
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties:
      type: object
      required: [scenario]
      properties:
        scenario: {type: string}
        seed: {type: integer}
