# spotcal: per-session robot-camera calibration pipeline (README, docs/outputs.md).
import sys

from snakemake.utils import min_version, validate

# validate() imports jsonschema, whose check of the "iri" format (the config schema has none) builds
# the optional rfc3987_syntax's Lark grammars: 2.4 s of CPU of every run, a no-op one too (snakemake -n:
# 2.5-2.9 s with this, 4.9-5.7 s without; docs/workflow.md, "Speed").
sys.modules.setdefault("rfc3987_syntax", None)

min_version("9.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/detect.smk"
include: "workflow/rules/intrinsics.smk"
include: "workflow/rules/calibrate.smk"
include: "workflow/rules/thesis.smk"
include: "workflow/rules/plan.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        all_targets(),
    default_target: True


onstart:
    hold_run_lock()


onsuccess:
    print_problems()


onerror:
    print_problems()
    write_index_anyway()
