# simulate stage: see docs/outputs.md
