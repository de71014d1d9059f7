"""Model answers to the lab exercises (run by tests/test_exercises.py; students: try first)."""
