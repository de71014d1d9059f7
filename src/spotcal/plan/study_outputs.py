"""The study's files for the report: results/plan_study/ (docs/planning.md).

``study.csv`` (every seed, strategy and number of poses), ``tables/plan_study.csv`` (medians and
quartiles), ``headline.json`` (the noise used and the planner-8 vs random-17 check),
``plots/plan_study.png`` and the manifest ``plan_study_figures.json``.
"""

from __future__ import annotations

import logging
import tempfile
from pathlib import Path

import pandas as pd

from ..calibrate.ideal import measured_detection_noise
from ..io import write_csv, write_json
from ..session import Camera, Detection, Plate, load_session
from ..sim import arm, scene, simulate_session
from ..sim.render import THESIS_CHROMA_NOISE_SIGMA
from . import candidates as C
from . import study as S
from .information import simulator_noise

log = logging.getLogger("spotcal.plan")
# The lab at 1.0-1.2 m, and a still plate at 0.45 m where the planner likes to go, both with the
# colour noise that gives the thesis camera's jitter: the default lab session leaves it out only to
# keep its frames within the disk budget (docs/simulator.md), and without it the dots are a hundred
# times steadier than a real PAL camera's.
_CAMERA = {"frames": 10, "chroma_noise_sigma": THESIS_CHROMA_NOISE_SIGMA}
NOISE_SESSIONS = (("lab", {"poses": 6, **_CAMERA}), ("still", {"poses": 4, "distance_m": 0.45, **_CAMERA}))
STUDY_PLOT = "plots/plan_study.png"


def measure_noise(folder: Path) -> list[dict]:
    """Render and detect the `NOISE_SESSIONS`: per-frame scatter and per-pose floor of each, px."""
    from ..detect.pipeline import detect_session

    levels = []
    for scenario, options in NOISE_SESSIONS:
        session_dir = simulate_session(folder / scenario, scenario, 1, **options)
        frames, _ = detect_session(load_session(session_dir), every_frame=True)
        pixel, floor = measured_detection_noise(frames, pd.read_csv(session_dir / "truth_dots.csv"))
        levels.append({"scenario": scenario, **options, "pixel_px": pixel, "floor_px": floor})
        log.info("detection noise %s %s: per frame %.4f px, floor %.4f px", scenario, options, pixel, floor)
    return levels


def write_study(out_dir, seeds: int = 20, jobs: int = 1, criterion: str = "a",
                detection_px: tuple[float, float] | None = None, first_seed: int = 0) -> tuple[pd.DataFrame, dict]:
    """Run the study and write its files. Detection noise: ``detection_px`` (per frame, floor) if
    given (a sensitivity run), else measured, the larger level of each kind."""
    out = Path(out_dir)
    origin = "given"
    levels = []
    if detection_px is None:
        with tempfile.TemporaryDirectory() as tmp:
            levels = measure_noise(Path(tmp))
        detection_px = (max(m["pixel_px"] for m in levels), max(m["floor_px"] for m in levels))
        origin = "measured from rendered and detected frames"
    noise = simulator_noise(*detection_px)
    truth = C.Cell(arm.lab_robot(), Camera(), Plate(), Detection(), scene.LAB_CAMERA_IN_BASE)
    results = S.run_study(truth, S.Study(noise=noise, seeds=seeds, first_seed=first_seed, criterion=criterion), jobs=jobs)
    summary = S.summarise(results)
    check = S.headline(summary)
    for column, spread in S.seed_spread(results).items():
        check[column].update(spread)
    headline = {"noise": noise.to_dict(), "measured": levels, "seeds": seeds, "first_seed": first_seed, "criterion": criterion,
                "check": check}
    write_csv(out / "study.csv", results)
    write_csv(out / "tables" / "plan_study.csv", summary)
    write_json(out / "headline.json", headline)
    from ..plots import save_figure
    from ..plots.plan import plot_study

    save_figure(plot_study(summary), out / STUDY_PLOT)
    write_json(out / "plan_study_figures.json", [{
        "file": STUDY_PLOT, "title": "Planned poses against random and hand-chosen ones (simulated study)",
        "caption": f"True error of camera_in_base against the number of poses: median and quartiles over {seeds} "
                   f"seeds; dot-pixel simulation, detection noise {noise.pixel_px:.3g} px per frame and "
                   f"{noise.floor_px:.3g} px per pose ({origin}), "
                   "the simulator's robot repeatability, fitted by the recommended estimator "
                   "(docs/planning.md). Dotted: random poses after 17."}])
    return summary, headline
