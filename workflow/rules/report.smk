# report stage: see docs/outputs.md
