# report stage: per session the notebook executed (papermill) and rendered (nbconvert) -> results/index.html.


# One job per session: the notebook executed (on a kernel in the job's own process) and rendered as one page.
rule report_session:
    input:
        unpack(report_inputs),
    output:
        executed=res("{session}", "report.ipynb"),
        html=report(
            res("{session}", "report.html"),
            caption="../report/session_report.rst",
            category="Lab reports",
            labels={"session": "{session}"},
        ),
    params:
        session="{session}",
        results_dir=lambda w, output: Path(output.executed).parents[1],
        raw_dir=str(RAW),
    log:
        log_file("report_session"),
    benchmark:
        bench_file("report_session")
    conda:
        "../../envs/report.yaml"
    script:
        "../scripts/report_session.py"


rule index:
    input:
        reports=[res(s, "report.html") for s in SESSIONS],
    output:
        page=report(
            str(RESULTS / "index.html"),
            caption="../report/index.rst",
            category="Lab reports",
            labels={"session": "all"},
        ),
    params:
        sessions=SESSIONS,
        skipped=SKIPPED,
        results_dir=lambda w, output: Path(output.page).parent,
        raw_dir=str(RAW),
    log:
        str(LOGS / "index.log"),
    benchmark:
        str(LOGS / "index.benchmark.tsv")
    conda:
        "../../envs/report.yaml"
    script:
        "../scripts/index.py"
