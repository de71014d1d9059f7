"""What every Snakemake ``script:`` does (workflow/scripts/*.py are one call of `run`): log to the
rule's log file, then call the stage function with the rule's named inputs, outputs and params
as keywords, and the job's cores as ``threads`` where the stage takes them (and as OpenCV's).

The stage is named ("module:function"), not imported: the run's job server (`spotcal.jobserver`)
has its libraries imported already, and the job only imports them itself where there is none."""

from __future__ import annotations

import sys

from .jobserver import call, submit


def run(stage: str, smk) -> None:
    keywords = {**smk.input, **smk.output, **smk.params, "threads": smk.threads}
    code = submit(stage, keywords, smk.log[0])
    if code is None:
        call(stage, keywords, smk.log[0])
    elif code:
        sys.exit(code)
