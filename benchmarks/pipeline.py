"""What a report costs against reading its images (issue 14), every ratio measured in this one run.

    .venv/bin/python benchmarks/pipeline.py [--cores 2] [--sessions DIR] [--keep DIR] [--no-make-report]
                                            [--startup-only]

1. Sessions rendered for it once (not timed; kept in --sessions, default benchmarks/out/sessions):
   three captured sessions (no truth files) of 17, 16 and 14 poses x 10 frames, the 16-pose one
   scaled to 1280x720 PNG (its camera's intrinsics scaled with it), the others 768x576.
2. The floor: every frame of the three decoded once with cv2.imread in this Python, on one thread
   (before and after the pipeline runs; their mean is the floor).
3. A fresh pipeline on them (`--config simulate=false`, fresh results folder, `--cores`), then a
   rerun with nothing changed; where the fresh run's time goes per rule (the rules' benchmark
   files, logs/<session>/<rule>.benchmark.tsv: wall ``s``, CPU ``cpu_time``).
4. `spotcal detect` on the 170-frame session (fresh results folder) against decoding its frames.
5. Start-up: for every rule, a fresh process doing what its workflow/scripts/<rule>.py imports,
   parsing the 170-frame session where the rule reads a session, and importing the stage's figures
   module where the rule draws (`JOB`), with the heavy libraries each loaded; against one importing
   only numpy, pandas, OpenCV, PyYAML and Pinocchio (what a job that reads a session and writes a
   table needs): what every job of a run pays before its work. `--startup-only` measures only this.
6. `make demo` after set-up (the default `make report` before issue 16): config/demo.yaml's simulated
   sessions into a fresh folder, with an empty spotcal cache as on a new machine (so the planning
   study is computed).

Wall times on a shared machine are only as good as its idle cores: every line also gives the CPU
time, and says when the wall time is far above CPU time / cores.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import pandas as pd
import yaml

from spotcal.sim import simulate_session

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake")
SESSIONS = {"cap17": (17, 101, None), "cap16": (16, 102, (1280, 720)), "cap14": (14, 103, None)}
DETECTED = "cap17"
DEMO = ROOT / "config" / "demo.yaml"  # the simulated sessions of `make demo`
# issue 26: fresh <= 4x decoding and a no-op rerun <= 3 s, with no job server (issue 14 asked 3x and 5 s)
GOALS = {"fresh": 4.0, "detect": 1.3, "rerun_s": 3.0, "make_report_s": 60.0, "startup_s": 0.3}
SCRIPTS = ROOT / "workflow" / "scripts"
STAGE = re.compile(r"""run\(\s*["'](spotcal\.[\w.]+):(\w+)["']""")  # a workflow script's (module, stage)
FLOOR_IMPORTS = "import numpy, pandas, cv2, yaml, pinocchio"
PREAMBLE = "from snakemake import script"  # what Snakemake's `script:` runs in every job before the script
# what start-up costs, a tenth to two thirds of a second each beyond numpy, listed per rule
HEAVY = ("pandas", "matplotlib", "scipy.optimize", "scipy.spatial", "scipy.special", "scipy.ndimage", "scipy.stats")
HEAVY += ("pinocchio", "cv2", "jsonschema", "nbformat", "papermill")


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def timed(command: list[str], **kwargs) -> tuple[float, float, subprocess.CompletedProcess]:
    """Wall and CPU seconds (the process and every child it waited for) of one command."""
    start, cpu = time.perf_counter(), _children_cpu_s()
    done = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, **kwargs)
    wall, cpu = time.perf_counter() - start, _children_cpu_s() - cpu
    if done.returncode != 0:
        sys.exit(f"{' '.join(command[:3])} ... failed ({done.returncode}):\n{done.stderr[-3000:]}")
    return wall, cpu, done


def _scale(folder: Path, size: tuple[int, int]) -> None:
    """Frames resized to ``size`` and the camera intrinsics with them (pixel centres kept)."""
    doc = yaml.safe_load((folder / "session.yaml").read_text())
    cam = doc["camera"]
    sx, sy = size[0] / cam["width"], size[1] / cam["height"]
    for path in sorted((folder / "frames").glob("*.png")):
        cv2.imwrite(str(path), cv2.resize(cv2.imread(str(path)), size, interpolation=cv2.INTER_LINEAR))
    cam.update(
        width=size[0],
        height=size[1],
        fx=cam["fx"] * sx,
        fy=cam["fy"] * sy,
        cx=(cam["cx"] + 0.5) * sx - 0.5,
        cy=(cam["cy"] + 0.5) * sy - 0.5,
    )
    (folder / "session.yaml").write_text(yaml.safe_dump(doc, sort_keys=False))


def render_sessions(raw: Path) -> None:
    """The benchmark's captured sessions, rendered once (simulated lab sessions without their truth)."""
    for name, (poses, seed, size) in SESSIONS.items():
        if (raw / name / "session.yaml").is_file():
            continue
        print(f"rendering {name} ({poses} poses, seed {seed}) ...", flush=True)
        folder = simulate_session(raw / f".{name}", "lab", seed, poses=poses)
        for truth in ("truth.yaml", "truth_dots.csv"):
            (folder / truth).unlink()
        if size:
            _scale(folder, size)
        folder.rename(raw / name)


def frame_files(raw: Path, names) -> list[str]:
    return [str(p) for name in names for p in sorted((raw / name / "frames").glob("*.png"))]


def decode(files: list[str]) -> tuple[float, float]:
    """Wall and CPU seconds of a fresh process of this Python reading every file once with cv2.imread."""
    code = (
        "import sys, time, cv2\nfiles = sys.stdin.read().split()\nstart = time.perf_counter()\n"
        "for f in files:\n    assert cv2.imread(f) is not None\nprint(time.perf_counter() - start, time.process_time())"
    )
    done = subprocess.run([sys.executable, "-c", code], input="\n".join(files), capture_output=True, text=True)
    wall, cpu = done.stdout.split()
    return float(wall), float(cpu)


def pipeline(raw: Path, work: Path, cores: int, config=(), env=None, configfile=None) -> tuple[float, float, str]:
    settings = [f"raw_dir={raw}", f"results_dir={work / 'results'}", f"logs_dir={work / 'logs'}", *config]
    layered = ["--configfile", str(configfile)] if configfile else []
    wall, cpu, done = timed([SNAKEMAKE, "--cores", str(cores), *layered, "--config", *settings], env=env)
    return wall, cpu, done.stdout + done.stderr


def per_rule(logs: Path) -> pd.DataFrame:
    """Wall and CPU seconds per rule from the jobs' benchmark files (``s``, ``cpu_time``: the job's
    process and its children, sampled by Snakemake every half second, so a job's last half second
    of CPU can be missing; NA where it got no sample)."""
    rows = []
    for path in logs.rglob("*.benchmark.tsv"):
        bench = pd.read_csv(path, sep="\t").iloc[0]
        rows.append((path.name.removesuffix(".benchmark.tsv"), bench["s"], pd.to_numeric(bench["cpu_time"], "coerce")))
    table = pd.DataFrame(rows, columns=["rule", "wall_s", "cpu_s"])
    summary = table.groupby("rule").agg(jobs=("wall_s", "size"), wall_s=("wall_s", "sum"), cpu_s=("cpu_s", "sum"))
    return summary.sort_values("wall_s", ascending=False)


def rule_import(script: Path) -> tuple[str, str]:
    """The import of the stage function a rule's script names (``run("spotcal.<stage>...:<function>",
    ...)``), and that function's name."""
    module, function = STAGE.search(script.read_text()).groups()
    return f"from {module} import {function}", function


# What a rule's job imports before its work: its script's import; the session, where it reads one (its
# stage function takes session_yaml; the simulator's writes it); and where it draws (takes `figures`)
# its package's figures module, which a stage imports only to draw.
JOB = """import importlib, inspect, sys
{script_import}
parameters = inspect.signature({rule}).parameters
if "session_yaml" in parameters and not {rule}.__module__.startswith("spotcal.sim"):
    from spotcal.session.load import load_session
    load_session({session!r})
if "figures" in parameters:
    importlib.import_module({rule}.__module__.rpartition(".")[0] + ".figures")
print(" ".join(m for m in {heavy!r} if m in sys.modules))
"""


def startup(session: Path) -> tuple[float, float, dict[str, tuple[float, str]]]:
    """CPU seconds (best of three fresh processes) of the libraries every stage needs, of Snakemake's
    preamble, and for each rule: of what its job imports before its work (`JOB`, reading
    ``session``), with the `HEAVY` libraries that loaded."""

    def best(code: str) -> tuple[float, str]:
        runs = [timed([sys.executable, "-c", code]) for _ in range(3)]
        return min(cpu for _, cpu, _ in runs), runs[0][2].stdout.strip()

    rules = {}
    for script in sorted(SCRIPTS.glob("*.py")):
        script_import, function = rule_import(script)
        job = JOB.format(script_import=script_import, rule=function, session=str(session), heavy=HEAVY)
        rules[script.stem] = best(job)
    return best(FLOOR_IMPORTS)[0], best(PREAMBLE)[0], rules


def print_startup(floor_imports: float, preamble: float, rules: dict[str, tuple[float, str]]) -> None:
    print(
        f"start-up, CPU s (best of 3 fresh processes): `{FLOOR_IMPORTS}` {floor_imports:.2f}; "
        f"Snakemake's preamble `{PREAMBLE}` {preamble:.2f}, in every job besides what follows; per rule, its "
        f"job's imports, the session it reads and, where it draws, its figures module (goal <= {GOALS['startup_s']:g}):"
    )
    for rule, (cpu, loaded) in rules.items():
        print(f"  {rule:<26} {cpu:5.2f}  {loaded}")


def shared_note(wall: float, cpu: float, cores: int) -> str:
    floor = cpu / cores
    return f"  (wall is {wall / floor:.1f}x CPU/{cores}: the cores were shared)" if wall > 1.5 * floor else ""


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--sessions", type=Path, default=ROOT / "benchmarks" / "out" / "sessions")
    parser.add_argument("--keep", type=Path, help="work in this folder (kept) instead of a temporary one")
    parser.add_argument("--no-make-report", action="store_true", help="leave out make demo")
    parser.add_argument("--startup-only", action="store_true", help="measure only the start-up of every rule")
    args = parser.parse_args()
    if args.keep and args.keep.exists() and any(args.keep.iterdir()):
        # its results would make the "fresh" runs reruns: ratios of work not done
        parser.error(f"--keep {args.keep}: the folder is not empty; give a new one")
    raw = args.sessions.resolve()
    render_sessions(raw)
    if args.startup_only:
        print_startup(*startup(raw / DETECTED))
        return 0
    files = frame_files(raw, SESSIONS)
    with tempfile.TemporaryDirectory(prefix="spotcal-bench-") as tmp:
        work = (args.keep or Path(tmp)).resolve()
        before = decode(files)
        fresh_s, fresh_cpu, _ = pipeline(raw, work / "fresh", args.cores, ["simulate=false"])
        rerun_s, _, log = pipeline(raw, work / "fresh", args.cores, ["simulate=false"])
        after = decode(files)
        one = frame_files(raw, [DETECTED])
        detect_floor = decode(one)
        detect = [sys.executable, "-m", "spotcal.cli", "detect", str(raw / DETECTED), "--results-dir"]
        detect_s, detect_cpu, _ = timed([*detect, str(work / "detect")])
        floor_imports, preamble, rules = startup(raw / DETECTED)
        make = None
        if not args.no_make_report:
            env = {**os.environ, "SPOTCAL_CACHE": str(work / "empty-cache")}
            make = pipeline(work / "default" / "raw", work / "default", args.cores, env=env, configfile=DEMO)
        floor_s, floor_cpu = (before[0] + after[0]) / 2, (before[1] + after[1]) / 2
        print(
            f"floor: {len(files)} frames of {len(SESSIONS)} sessions decoded once: {floor_s:.2f} s wall "
            f"(before {before[0]:.2f}, after {after[0]:.2f}), {floor_cpu:.2f} s CPU"
        )
        print(
            f"fresh pipeline ({args.cores} cores, simulate=false): {fresh_s:.1f} s wall, {fresh_cpu:.1f} s CPU; "
            f"{fresh_s / floor_s:.2f}x the floor (goal <= {GOALS['fresh']:g}x); on idle cores (CPU/{args.cores} "
            f"over the floor's CPU) {fresh_cpu / args.cores / floor_cpu:.2f}x"
            + shared_note(fresh_s, fresh_cpu, args.cores)
        )
        print(
            f"no-op rerun: {rerun_s:.1f} s (goal <= {GOALS['rerun_s']:g} s); "
            f"{'did no work' if 'Nothing to be done' in log else 'DID WORK'}"
        )
        print(
            f"spotcal detect {DETECTED} ({len(one)} frames): {detect_s:.2f} s wall, {detect_cpu:.2f} s CPU; decoding "
            f"its frames {detect_floor[0]:.2f} s wall, {detect_floor[1]:.2f} s CPU: {detect_s / detect_floor[0]:.2f}x "
            f"(goal <= {GOALS['detect']:g}x), in CPU {detect_cpu / detect_floor[1]:.2f}x"
            + shared_note(detect_s, detect_cpu, args.cores)
        )
        print_startup(floor_imports, preamble, rules)
        if make:
            print(
                f"make demo (fresh folder, empty cache): {make[0]:.1f} s wall, {make[1]:.1f} s CPU, "
                f"{make[1] / args.cores:.0f} s on idle cores (goal <= {GOALS['make_report_s']:g} s)"
                + shared_note(make[0], make[1], args.cores)
            )
        pd.set_option("display.width", 160)
        print("\nper rule, fresh pipeline (s; jobs overlap on the cores):")
        print(per_rule(work / "fresh" / "logs").round(1).to_string())
        if make:
            print("\nper rule, make demo:")
            print(per_rule(work / "default" / "logs").round(1).to_string())
    return 0


if __name__ == "__main__":
    sys.exit(main())
