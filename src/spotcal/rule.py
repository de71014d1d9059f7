"""What every Snakemake ``script:`` does (workflow/scripts/*.py are one call of `run`): log to the
rule's log file, then call the stage function with the rule's named inputs, outputs and params
as keywords, and the job's cores as ``threads`` where the stage takes them (and as OpenCV's).

The stage is named ("module:function"), not imported: the run's job server (`spotcal.jobserver`)
has its libraries imported already, and the job only imports them itself where there is none."""

from __future__ import annotations

import importlib
import inspect
import logging
import sys

from . import jobserver


def run(stage: str, smk) -> None:
    keywords = {**smk.input, **smk.output, **smk.params, "threads": smk.threads}
    code = jobserver.submit(stage, keywords, smk.log[0])
    if code is None:
        call(stage, keywords, smk.log[0])
    elif code:
        sys.exit(code)


def call(stage: str, keywords: dict, log: str) -> None:
    """``stage`` called with ``keywords`` (``threads`` only where it takes them), logging to ``log``."""
    logging.basicConfig(filename=log, filemode="w", level=logging.INFO, format="%(asctime)s %(name)s: %(message)s")
    module, _, name = stage.partition(":")
    function = getattr(importlib.import_module(module), name)
    if "cv2" in sys.modules:  # OpenCV's own threads take the cores Snakemake gave other jobs
        sys.modules["cv2"].setNumThreads(keywords.get("threads", 1))
    if "threads" not in inspect.signature(function).parameters:
        keywords = {k: v for k, v in keywords.items() if k != "threads"}
    result = function(**keywords)
    logging.info("%s done: %s", name, result if isinstance(result, (str, list)) else type(result).__name__)
