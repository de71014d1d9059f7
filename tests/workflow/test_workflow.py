"""The Snakemake workflow: dry-run, lint, config validation, session discovery, one session end to end."""

import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def snakemake(*args, config=()):
    command = [SNAKEMAKE, "--cores", "2", *args]
    if config:
        command += ["--config", *config]
    # a safety net against a hung run, not a speed check (benchmarks/pipeline.py measures speed)
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=900)


def elsewhere(tmp_path, *extra):
    return (f"results_dir={tmp_path / 'results'}", f"logs_dir={tmp_path / 'logs'}", *extra)


def planned_outputs(out: str) -> set[str]:
    return {path for line in re.findall(r"^\s+output: (.+)$", out, re.M) for path in line.split(", ")}


def test_lint_reports_nothing():
    run = snakemake("--lint")
    assert run.returncode == 0 and "Lints for" not in run.stdout + run.stderr, run.stdout + run.stderr


def planned_resources(out: str) -> dict[str, set[tuple[int, int]]]:
    """rule -> the (mem_mb, runtime) of its jobs in a dry run's plan."""
    jobs: dict[str, set] = {}
    for block in re.split(r"^rule ", out, flags=re.M)[1:]:
        resources = dict(re.findall(r"(\w+)=([^,\n]+)", re.search(r"^\s+resources: (.+)$", block, re.M).group(1)))
        jobs.setdefault(block.split(":", 1)[0], set()).add((int(resources["mem_mb"]), int(resources["runtime"])))
    return jobs


def slurm_profile() -> dict:
    return yaml.safe_load((ROOT / "profiles" / "slurm" / "config.yaml").read_text())


def declared(profile: dict, rule: str) -> tuple[int, int, int]:
    """The (threads, mem_mb, runtime) the SLURM profile gives ``rule``'s first attempt."""
    resources = {**profile["default-resources"], **profile["set-resources"].get(rule, {})}
    mem_mb, runtime = (eval(str(resources[key]), {"attempt": 1}) for key in ("mem_mb", "runtime"))  # as Snakemake
    return profile["set-threads"].get(rule, 1), mem_mb, runtime


SLURM = [SNAKEMAKE, "--workflow-profile", "none", "--profile", "profiles/slurm"]


def test_dry_run_of_the_demo_through_the_slurm_profile_plans_every_report_with_its_resources(tmp_path):
    run = subprocess.run(
        [
            *SLURM,
            "-n",
            "--configfile",
            "config/demo.yaml",
            "--config",
            *elsewhere(tmp_path, f"raw_dir={tmp_path / 'raw'}"),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert run.returncode == 0, run.stderr
    planned = planned_outputs(run.stdout)
    assert f"{tmp_path}/results/index.html" in planned
    assert {f"{tmp_path}/results/{s}/report.html" for s in ("lab", "still_110", "dot_search")} <= planned
    assert f"{tmp_path}/results/plan_study/headline.json" in planned  # the study: sessions are simulated
    profile = slurm_profile()
    jobs = planned_resources(run.stdout)
    calibration = {"calibrate_thesis_plan", "calibrate_plan"}  # the demo's sessions are all planned
    assert {"simulate", "detect", *calibration, "plan_study", "report_session", "index"} <= set(jobs)
    for rule in set(jobs) - {"all"}:
        assert jobs[rule] == {declared(profile, rule)[1:]}, rule


def test_a_slurm_submission_asks_for_the_profiles_threads_memory_and_time(tmp_path):
    """The plugin's own sbatch call (sbatch, sinfo and sacct stood in for by scripts: no cluster
    here): the first job of a session, detect, asks for its threads as CPUs, its memory and time."""
    stubs = tmp_path / "bin"
    stubs.mkdir()
    scripts = {"sbatch": f'echo "$@" >> {tmp_path}/sbatch.txt; exit 1', "sinfo": 'printf "PARTITION\\ncpu*\\n"'}
    for name, body in {**scripts, "sacct": "echo lab", "sacctmgr": "echo lab"}.items():
        (stubs / name).write_text(f"#!/bin/sh\n{body}\n")
        (stubs / name).chmod(0o755)
    (tmp_path / "raw" / "cell_1").mkdir(parents=True)
    (tmp_path / "raw" / "cell_1" / "session.yaml").write_text(yaml.safe_dump({"format": "spotcal-session/1"}))
    config = elsewhere(tmp_path, f"raw_dir={tmp_path / 'raw'}", "simulate=false")
    env = {**os.environ, "PATH": f"{stubs}{os.pathsep}{os.environ['PATH']}"}
    subprocess.run([*SLURM, "--retries", "0", "--config", *config], cwd=ROOT, env=env, capture_output=True, timeout=900)
    call = (tmp_path / "sbatch.txt").read_text()
    threads, mem_mb, runtime = declared(slurm_profile(), "detect")
    assert "--comment rule_detect_wildcards_cell_1" in call
    assert f" -t {runtime} --mem {mem_mb} " in call and f"--cpus-per-task={threads} " in call, call


def test_a_labs_run_has_only_its_own_sessions_and_no_simulated_study(tmp_path):
    """Issue 16: `make report` on a lab's sessions rendered the thesis's too, and the simulated IRp-6
    study appeared in the lab's report."""
    (tmp_path / "raw" / "cell_1").mkdir(parents=True)
    session = {"format": "spotcal-session/1", "kind": "calibration"}
    (tmp_path / "raw" / "cell_1" / "session.yaml").write_text(yaml.safe_dump(session))
    run = snakemake("-n", config=elsewhere(tmp_path, f"raw_dir={tmp_path / 'raw'}"))
    assert run.returncode == 0, run.stderr
    planned = planned_outputs(run.stdout)
    assert {p for p in planned if p.endswith("report.html")} == {f"{tmp_path}/results/cell_1/report.html"}
    assert not [p for p in planned if "plan_study" in p]


def test_a_run_without_sessions_says_how_to_add_one(tmp_path):
    (tmp_path / "raw").mkdir()
    run = snakemake(config=elsewhere(tmp_path, f"raw_dir={tmp_path / 'raw'}"))
    assert run.returncode == 0 and "Traceback" not in run.stderr, run.stderr
    assert f"No session in {tmp_path / 'raw'}/" in run.stderr and "make demo" in run.stderr
    assert "No session yet" in (tmp_path / "results" / "index.html").read_text()


def test_config_is_validated_against_the_schema(tmp_path):
    run = snakemake("-n", config=elsewhere(tmp_path, "simulate=perhaps"))
    assert run.returncode != 0
    assert "Error validating config" in run.stdout + run.stderr and "'perhaps'" in run.stdout + run.stderr


def test_dag_has_the_sessions_under_raw_dir_and_simulation_can_be_off(tmp_path):
    raw = tmp_path / "raw"
    for name in ("bench_a", "bench-b"):
        (raw / name).mkdir(parents=True)
        (raw / name / "session.yaml").write_text(yaml.safe_dump({"format": "spotcal-session/1", "kind": "static"}))
    (raw / "notes").mkdir()  # no session.yaml: not a session
    run = snakemake("--dag", config=elsewhere(tmp_path, f"raw_dir={raw}", "simulate=false"))
    assert run.returncode == 0 and run.stdout.lstrip().startswith("digraph"), run.stderr
    assert set(re.findall(r"\\nsession: ([\w-]+)", run.stdout)) == {"bench_a", "bench-b"}


def test_a_session_without_a_robot_is_not_planned_but_still_reported(tmp_path):
    """The planner guesses no robot (docs/planning.md): a lab's session whose session.yaml names no
    URDF gets every other stage and its report; one that names a robot is planned."""
    raw = tmp_path / "raw"
    for name, robot in (("bench_a", None), ("bench_b", {"urdf": "irp6p"})):
        (raw / name).mkdir(parents=True)
        doc = {"format": "spotcal-session/1", **({"robot": robot} if robot else {})}
        (raw / name / "session.yaml").write_text(yaml.safe_dump(doc))
    run = snakemake("-n", config=elsewhere(tmp_path, f"raw_dir={raw}", "simulate=false"))
    assert run.returncode == 0, run.stderr
    planned = planned_outputs(run.stdout)
    results = tmp_path / "results"
    assert {f"{results}/bench_a/report.html", f"{results}/bench_a/calibration.json"} <= planned
    assert f"{results}/bench_a/plan.csv" not in planned and f"{results}/bench_b/plan.csv" in planned


def planned_threads(out: str, rule: str) -> dict[str, int]:
    """session -> the threads of its ``rule`` job in a dry run's plan (1 where none are printed)."""
    jobs = {}
    for block in re.split(r"^rule ", out, flags=re.M)[1:]:
        if block.startswith(f"{rule}:"):
            threads = re.search(r"^\s+threads: (\d+)$", block, re.M)
            jobs[re.search(r"session=([\w-]+)", block).group(1)] = int(threads.group(1)) if threads else 1
    return jobs


def test_a_session_of_observations_leaves_the_cores_to_the_sessions_whose_frames_are_decoded(tmp_path):
    """Only sessions with frames share the cores (`shared_threads`): beside one that reads
    observations.csv (no image), the one session with frames is detected on both."""
    raw = tmp_path / "raw"
    for name in ("frames_a", "observed", "frames_b"):
        (raw / name).mkdir(parents=True)
    (raw / "observed" / "observations.csv").write_text("frame,point,u,v\n")
    observed = {"format": "spotcal-session/2", "target": {"type": "points"}, "observations": "observations.csv"}
    (raw / "observed" / "session.yaml").write_text(yaml.safe_dump(observed))
    (raw / "frames_a" / "session.yaml").write_text(yaml.safe_dump({"format": "spotcal-session/1"}))
    config = ("simulate=false", "plan={study: false}")
    alone = snakemake("-n", config=elsewhere(tmp_path, f"raw_dir={raw}", *config))
    assert alone.returncode == 0, alone.stderr
    assert planned_threads(alone.stdout, "detect") == {"frames_a": 2, "observed": 1}
    (raw / "frames_b" / "session.yaml").write_text(yaml.safe_dump({"format": "spotcal-session/1"}))
    run = snakemake("-n", config=elsewhere(tmp_path, f"raw_dir={raw}", *config))
    assert run.returncode == 0, run.stderr
    assert planned_threads(run.stdout, "detect") == {"frames_a": 1, "frames_b": 1, "observed": 1}


CALIBRATION_OUTPUTS = [
    "frames.csv",
    "detection_poses.csv",
    "positions.csv",
    "pose_positions.csv",
    "calibration.json",
    "incremental.csv",
    "report.ipynb",
    "report.html",
]


@pytest.mark.slow  # every rule of the workflow, one job after another: about 35 s
def test_one_small_simulated_session_end_to_end(tmp_path):
    if "rule " not in (ROOT / "workflow" / "rules" / "detect.smk").read_text():
        pytest.skip("the detect stage has no rules yet (workflow/rules/detect.smk)")
    configfile = tmp_path / "config.yaml"
    configfile.write_text(
        yaml.safe_dump(
            {
                "simulated_sessions": {"tiny": {"scenario": "lab", "seed": 5, "poses": 6, "frames": 4}},
                "plan": {"study": False},
            }
        )
    )  # the 20-seed study takes minutes
    config = elsewhere(tmp_path, f"raw_dir={tmp_path / 'raw'}")
    target = str(tmp_path / "results" / "tiny" / "report.html")
    run = snakemake(target, "--configfile", str(configfile), "--config", *config)
    assert run.returncode == 0, run.stderr[-3000:]
    for name in CALIBRATION_OUTPUTS:
        assert (tmp_path / "results" / "tiny" / name).is_file(), name
    page = (tmp_path / "results" / "tiny" / "report.html").read_text()
    assert "The camera_in_base of every method" in page and "Traceback" not in page
    again = snakemake(target, "-n", "--configfile", str(configfile), "--config", *config)
    assert "Nothing to be done" in again.stdout + again.stderr
    bundle = tmp_path / "report.zip"
    made = snakemake(target, "--report", str(bundle), "--configfile", str(configfile), "--config", *config)
    assert made.returncode == 0, made.stderr[-3000:]
    with zipfile.ZipFile(bundle) as archive:  # the session's lab report is inside, unchanged
        assert page.encode() in [archive.read(name) for name in archive.namelist() if name.endswith("report.html")]


def test_the_demo_runs_one_lane_every_target_through_the_same_rules(tmp_path):
    """Issue "One lane": one detect and one simulate rule serve every target, and one calibration job
    (no rule of its own for the accuracy against truth) whose rule differs by target only in what
    else it makes: issue 26 runs a four-dot session's thesis analysis and the next poses (issue 27:
    for every target) in the job that calibrates. A calibration session costs at most four jobs:
    with the four-dot plate detect, calibrate_thesis_plan, report; with a board detect, intrinsics,
    calibrate_plan, report; rendering aside."""
    config = elsewhere(tmp_path, f"raw_dir={tmp_path / 'raw'}", "plan={study: false}")
    run = snakemake("-n", "--configfile", "config/demo.yaml", config=config)
    assert run.returncode == 0, run.stderr
    jobs = re.findall(r"^(?:local)?rule (\w+):\n(?:.*\n)*?\s+wildcards: session=(\w+)", run.stdout, re.M)
    rules = {rule for rule, _ in jobs}
    assert {"detect", "simulate"} <= rules
    assert not {r for r in rules if r.startswith(("detect_", "simulate_"))}
    assert not {r for r in rules if "accuracy" in r}
    per_session = {}
    for rule, session in jobs:
        if rule != "simulate":
            per_session.setdefault(session, []).append(rule)
    assert sorted(per_session["lab"]) == ["calibrate_thesis_plan", "detect", "report_session"]
    for board in ("charuco", "chessboard_in_hand"):
        assert sorted(per_session[board]) == ["calibrate_plan", "detect", "intrinsics", "report_session"]
    assert max(len(rules) for rules in per_session.values()) <= 4


def test_a_name_snakemake_takes_for_a_periodic_wildcard_is_skipped_not_an_error_of_the_run(tmp_path):
    """Issue 29: a session folder named like cell1_run_00000000000000000000 passed the name rule and
    Snakemake raised PeriodicWildcardError while it built the DAG: no job ran for any session."""
    raw, periodic = tmp_path / "raw", "cell1_run_" + "0" * 20
    for name in ("cell_1", periodic):
        (raw / name).mkdir(parents=True)
        (raw / name / "session.yaml").write_text(yaml.safe_dump({"format": "spotcal-session/1"}))
    run = snakemake("-n", config=elsewhere(tmp_path, f"raw_dir={raw}", "simulate=false"))
    assert run.returncode == 0 and "PeriodicWildcardError in rule" not in run.stdout + run.stderr, run.stderr
    planned = planned_outputs(run.stdout)
    assert f"{tmp_path}/results/cell_1/report.html" in planned
    assert not [p for p in planned if periodic in p]


def test_a_simulated_session_of_such_a_name_is_refused_by_the_config_schema(tmp_path):
    configfile = tmp_path / "config.yaml"
    configfile.write_text(yaml.safe_dump({"simulated_sessions": {"lab_" + "0" * 20: {"scenario": "lab"}}}))
    run = snakemake("-n", "--configfile", str(configfile), "--config", *elsewhere(tmp_path))
    assert run.returncode != 0 and "Error validating config" in run.stdout + run.stderr
    assert "PeriodicWildcardError in rule" not in run.stdout + run.stderr
