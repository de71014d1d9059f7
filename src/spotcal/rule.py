"""What every Snakemake ``script:`` does (workflow/scripts/*.py are one call of `run`): log to the
rule's log file, then call the stage function with the rule's named inputs, outputs and params
as keywords, and the job's cores as ``threads`` where the stage takes them (and as OpenCV's).

The stage is named ("module:function") so that a script imports nothing but this module before
its stage's own imports. A stage's bad input ends the job through `spotcal.problems.guard`
(`SystemExit` with its exit status); anything else raised ends it as any Python script ends:
the traceback on stderr, exit status 1."""

from __future__ import annotations

import importlib
import inspect
import logging
import os
import sys

# what sets BLAS's threads (Snakemake sets each to the job's threads): one thread in every job, since
# the job's threads are its stage's to share out (its worker processes, `spotcal.core.parallel`, or
# OpenCV's threads), and BLAS's own on top oversubscribed the cores: jin2023's calibrate stage on one core
# took 36 s of CPU with BLAS on 2 threads, 9.3-9.9 s on 1 (2026-12-25, two runs each, the host at load 12)
BLAS_THREADS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "GOTO_NUM_THREADS")


def run(stage: str, smk) -> None:
    """The job of a rule's script: ``stage`` called with its rule's files, params and threads."""
    call(stage, {**smk.input, **smk.output, **smk.params, "threads": smk.threads}, smk.log[0])


def call(stage: str, keywords: dict, log: str) -> None:
    """``stage`` ("module:function") called with ``keywords`` (``threads`` only where it takes them,
    and as OpenCV's; BLAS on one thread where this Python has not loaded numpy yet), logging to ``log``."""
    os.environ.update(dict.fromkeys(BLAS_THREADS, "1"))
    logging.basicConfig(filename=log, filemode="w", level=logging.INFO, format="%(asctime)s %(name)s: %(message)s")
    module, _, name = stage.partition(":")
    function = getattr(importlib.import_module(module), name)
    if "cv2" in sys.modules:  # OpenCV's own threads would take the cores Snakemake gave other jobs
        sys.modules["cv2"].setNumThreads(keywords.get("threads", 1))
    if "threads" not in inspect.signature(function).parameters:
        keywords = {k: v for k, v in keywords.items() if k != "threads"}
    result = function(**keywords)
    logging.info("%s done: %s", function.__name__, result if isinstance(result, (str, list)) else type(result).__name__)
