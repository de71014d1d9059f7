# detect stage: see docs/outputs.md
