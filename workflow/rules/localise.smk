# localise stage: see docs/outputs.md
