$schema: "https://json-schema.org/draft/2020-12/schema"
title: spotcal-session/1 and /2 session.yaml
description: >
  A captured or simulated session (docs/session-format.md). Lengths in metres,
  angles in radians except HSV hue (degrees, 0..360), pixels for image sizes.
  Keys only /2 has (setup, target, observations, intrinsics) and the /1-only plate are
  refused in the other format by the loader, per type keys of target too.
type: object
required: [format]
additionalProperties: false
$defs:
  range:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  hsv_box:
    type: object
    additionalProperties: false
    properties:
      h: {$ref: "#/$defs/range", description: "hue in degrees; min > max wraps through 0"}
      s: {$ref: "#/$defs/range", description: "saturation 0..255"}
      v: {$ref: "#/$defs/range", description: "value 0..255"}
  matrix4:
    type: array
    minItems: 4
    maxItems: 4
    items: {type: array, minItems: 4, maxItems: 4, items: {type: number}}
properties:
  format: {enum: [spotcal-session/1, spotcal-session/2]}
  kind: {enum: [calibration, static], default: calibration}
  description: {type: string}
  camera:
    type: object
    additionalProperties: false
    properties:
      width: {type: integer, minimum: 16}
      height: {type: integer, minimum: 16}
      fx: {type: number, exclusiveMinimum: 0}
      fy: {type: number, exclusiveMinimum: 0}
      cx: {type: number}
      cy: {type: number}
      dist: {type: array, items: {type: number}, minItems: 5, maxItems: 5, description: "k1 k2 p1 p2 k3"}
  setup: {enum: [eye_to_hand, eye_in_hand], default: eye_to_hand, description: "/2: eye_in_hand = camera on the effector"}
  target:
    type: object
    additionalProperties: false
    required: [type]
    description: "/2: what the camera sees; keys per type in docs/session-format.md"
    properties:
      type: {enum: [four_dots, chessboard, charuco, circles, asymmetric_circles, points]}
      pattern:
        type: array
        items: {type: integer, minimum: 2}
        minItems: 2
        maxItems: 2
        description: "OpenCV patternSize: inner corners or circles per row, per column"
      square: {type: number, exclusiveMinimum: 0, description: "chessboard, charuco: square side, metres"}
      marker: {type: number, exclusiveMinimum: 0, description: "charuco: marker side, metres"}
      dictionary: {type: string, pattern: "^DICT_[A-Z0-9_]+$", description: "charuco: e.g. DICT_5X5_100"}
      legacy: {type: boolean, description: "charuco: drawn by OpenCV before 4.6"}
      spacing: {type: number, exclusiveMinimum: 0, description: "circle grids, metres"}
      side: {type: number, exclusiveMinimum: 0, description: "four_dots: dot spacing a, metres"}
      points: {type: string, description: "points: target_points.csv (point,x,y,z, metres)"}
      mount_known: {type: boolean, description: "false: the calibration estimates the mount"}
      in_effector: {$ref: "#/$defs/matrix4", description: "eye_to_hand: target_in_effector"}
      in_base: {$ref: "#/$defs/matrix4", description: "eye_in_hand: target_in_base"}
  observations: {type: string, description: "/2: observations.csv (frame,point,u,v[,x,y,z])"}
  intrinsics:
    type: object
    additionalProperties: false
    properties:
      distortion:
        type: array
        uniqueItems: true
        items: {enum: [k1, k2, p1, p2, k3]}
        description: "/2: coefficients the intrinsics estimate (the others are 0)"
  plate:
    type: object
    additionalProperties: false
    properties:
      side: {type: number, exclusiveMinimum: 0, description: "dot spacing a, metres"}
      in_effector: {$ref: "#/$defs/matrix4", description: "plate_in_effector (E_P T)"}
      in_effector_known: {type: boolean, default: true, description: "false: estimate it jointly"}
  robot:
    type: object
    additionalProperties: false
    required: [urdf]
    properties:
      urdf: {type: string, description: "built-in name (irp6p, irp6ot) or path relative to the session"}
      frame: {type: string, default: effector}
  detection:
    type: object
    additionalProperties: false
    properties:
      green: {$ref: "#/$defs/hsv_box"}
      red: {$ref: "#/$defs/hsv_box"}
      min_size: {type: integer, minimum: 1}
      max_size: {type: integer, minimum: 1}
      max_count: {type: integer, minimum: 4}
  capture:
    type: object
    additionalProperties: false
    properties:
      pic_count: {type: integer, minimum: 1}
      max_error: {type: number, exclusiveMinimum: 0}
      max_pic: {type: integer, minimum: 1}
  calibration:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
    description: "static sessions: the calibration session whose camera_in_base maps them into the base frame"
  simulation:
    type: object
    description: "free-form record of how a simulated session was made"
