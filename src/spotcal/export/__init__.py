"""The answer for robot software (``answer``): ROS 2 static transform, YAML with the 1σ, controller
conventions in millimetres; ``stage`` writes them beside calibration.json.

Offers: ``stage`` (the rule, and `EXPORTS`, the files it writes), ``answer`` (`sensor_pose`,
`sensor_key`, `SENSOR_KEYS`, `CONVENTION_TEXT`: what the report's answer box shows).
"""
