# calibrate stage: see docs/outputs.md
