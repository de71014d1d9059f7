"""The answer for robot software (``answer``): ROS 2 static transform, YAML with the 1σ, controller
conventions in millimetres; ``stage`` writes them beside calibration.json."""
