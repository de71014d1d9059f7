"""The shared fixtures live in tests/fixtures/ (tests/ is on the path: pyproject's pytest settings)."""

pytest_plugins = ["fixtures.sessions", "fixtures.reports"]
