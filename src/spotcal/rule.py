"""What every Snakemake ``script:`` does (workflow/scripts/*.py are one call of `run`): log to the
rule's log file, then call the stage function with the rule's named inputs, outputs and params
as keywords, and the job's cores as ``threads`` where the stage takes them."""

from __future__ import annotations

import inspect
import logging


def run(stage, smk) -> None:
    logging.basicConfig(
        filename=smk.log[0], filemode="w", level=logging.INFO, format="%(asctime)s %(name)s: %(message)s"
    )
    keywords = {**smk.input, **smk.output, **smk.params}
    if "threads" in inspect.signature(stage).parameters:
        keywords["threads"] = smk.threads
    result = stage(**keywords)
    logging.info("%s done: %s", stage.__name__, result if isinstance(result, (str, list)) else type(result).__name__)
