"""The shared fixtures live in tests/fixtures/ (tests/ is on the path: pyproject's pytest settings)."""

import os
import tempfile

pytest_plugins = ["fixtures.sessions", "fixtures.reports"]

# Results the workflow caches per configuration (spotcal.core.cache) go to a folder of this run's own,
# never the user's cache: for the tests, their subprocesses and the Snakemake runs they start.
os.environ["SPOTCAL_CACHE"] = tempfile.mkdtemp(prefix="spotcal-test-cache-")
