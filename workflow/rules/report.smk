# report stage: notebook per session (papermill) -> report.html (nbconvert) -> results/index.html.


rule report_notebook:
    input:
        unpack(report_inputs),
    output:
        executed=res("{session}", "report.ipynb"),
    params:
        session="{session}",
        results_dir=lambda w, output: Path(output.executed).parents[1],
        raw_dir=str(RAW),
    log:
        log_file("report_notebook"),
    benchmark:
        bench_file("report_notebook")
    conda:
        "../../envs/report.yaml"
    script:
        "../scripts/report_notebook.py"


rule report_html:
    input:
        executed=res("{session}", "report.ipynb"),
    output:
        html=report(
            res("{session}", "report.html"),
            caption="../report/session_report.rst",
            category="Lab reports",
            labels={"session": "{session}"},
        ),
    log:
        log_file("report_html"),
    benchmark:
        bench_file("report_html")
    conda:
        "../../envs/report.yaml"
    script:
        "../scripts/report_html.py"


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
