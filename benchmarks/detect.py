"""Detection speed and accuracy on the demo sessions (config/demo.yaml), against three other ways of doing it.

For every frame of every session, all in this run, on one core (cv2.setNumThreads(1); CPU time of
this process, so that other jobs on a shared machine do not count):
  * decode: only cv2.imread of the PNG (the cost the goal compares with);
  * spotcal: spotcal.detect.frame.detect_frame on the decoded frame (threshold -> numbered dots);
  * blob: the same HSV masks, OpenCV's SimpleBlobDetector for the regions, the thesis's size pick;
  * skimage: the same HSV masks, skimage.measure.label (4-connected) + regionprops, thesis pick.
Prints frames per second per core, each method's time as a ratio to decoding, and accuracy
against truth_dots.csv: median and 95th-percentile dot-centre error of the frames a method
accepts, and the wrong-dot rate (a dot > 3 px from its true position, e.g. a stray object).
Sessions missing from demo/raw (`make demo`) are simulated into a temporary folder first (not timed).

    .venv/bin/python benchmarks/detect.py                       # all demo sessions
    .venv/bin/python benchmarks/detect.py --sessions lab --extra-hard
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import yaml
from skimage.measure import label, regionprops

from spotcal.detect.accuracy import WRONG_DOT_PX, read_truth_dots
from spotcal.detect.frame import detect_frame
from spotcal.detect.recognise import number_dots, thesis_pick
from spotcal.detect.threshold import box_mask, to_hsv
from spotcal.session.load import load_session

ROOT = Path(__file__).resolve().parents[1]
DEMO = yaml.safe_load((ROOT / "config" / "demo.yaml").read_text())  # the simulated sessions of `make demo`
HARD = {"stray_objects": 8, "glare": True, "occluded_frames": 0.3, "motion_blur_px": 4.0}


def thesis_dots(green_uv, green_sizes, red_uv, red_sizes):
    """§3.1.3 pick and eq. 5-7 numbering on (centre, size) lists; None when colours are missing."""
    if len(green_uv) < 3 or len(red_uv) < 1:
        return None
    triple, red = thesis_pick(np.asarray(green_sizes, float), np.asarray(red_sizes, float))
    greens = np.asarray(green_uv)[list(triple)]
    return np.vstack([red_uv[red], greens[number_dots(red_uv[red], greens)]])


def blob_method(detector_for):
    def run(image, session):
        hsv, det = to_hsv(image), session.detection
        found = []
        for box in (det.green, det.red):
            points = detector_for(det).detect(box_mask(hsv, box))
            found.append((np.array([k.pt for k in points]).reshape(-1, 2), [np.pi * (k.size / 2) ** 2 for k in points]))
        return thesis_dots(*found[0], *found[1])

    return run


def make_blob_detector(det):
    params = cv2.SimpleBlobDetector_Params()
    params.filterByColor, params.blobColor = True, 255
    params.filterByArea, params.minArea, params.maxArea = True, det.min_size, det.max_size
    params.filterByCircularity = params.filterByConvexity = params.filterByInertia = False
    return cv2.SimpleBlobDetector_create(params)


def skimage_method(image, session):
    hsv, det = to_hsv(image), session.detection
    found = []
    for box in (det.green, det.red):
        props = [
            p
            for p in regionprops(label(box_mask(hsv, box) > 0, connectivity=1))
            if det.min_size <= p.area <= det.max_size
        ]
        found.append((np.array([p.centroid[::-1] for p in props]).reshape(-1, 2), [p.area for p in props]))
    return thesis_dots(*found[0], *found[1])


def spotcal_method(image, session):
    result = detect_frame(image, session.detection, session.camera, session.plate)
    return result.dots_px if result.status == "ok" else None


def measure(images, session, method) -> tuple[float, list]:
    start = time.process_time()
    found = [method(image, session) for image in images]
    return time.process_time() - start, found


def accuracy(found, truth: pd.DataFrame) -> dict:
    columns = [f"{c}{i}" for i in range(1, 5) for c in ("u", "v")]
    errors = []
    for dots, (_, true) in zip(found, truth.iterrows()):
        if dots is not None:
            visible = true[[f"visible{i}" for i in range(1, 5)]].to_numpy(bool)
            errors.extend(np.linalg.norm(dots - true[columns].to_numpy(float).reshape(4, 2), axis=1)[visible])
    e = np.array(errors)
    accepted = sum(d is not None for d in found) / len(found)
    if not len(e):
        return {"accepted": accepted, "median_px": np.nan, "p95_px": np.nan, "wrong_dot_rate": np.nan}
    return {
        "accepted": accepted,
        "median_px": np.median(e),
        "p95_px": np.percentile(e, 95),
        "wrong_dot_rate": np.mean(e > WRONG_DOT_PX),
    }


def session_folder(name: str, spec: dict, scratch: Path) -> Path:
    raw = ROOT / DEMO["raw_dir"] / name
    if (raw / "truth_dots.csv").is_file():
        return raw
    from spotcal.sim import simulate_session

    options = {k: v for k, v in spec.items() if k not in ("scenario", "seed", "calibration")}
    print(f"  simulating {name} ({spec}) into {scratch} ...", flush=True)
    return simulate_session(scratch / name, spec["scenario"], spec["seed"], **options)


def bench_session(folder: Path) -> list[dict]:
    session, truth = load_session(folder), read_truth_dots(folder)
    paths = [session.frame_path(i) for i in range(len(session.frames))]
    start = time.process_time()
    images = [cv2.imread(str(p)) for p in paths]
    decode_s = time.process_time() - start
    truth = truth.loc[session.frames["frame"]]
    rows = [{"session": folder.name, "method": "decode", "frames": len(images), "seconds": decode_s}]
    methods = {"spotcal": spotcal_method, "blob": blob_method(make_blob_detector), "skimage": skimage_method}
    for name, method in methods.items():
        seconds, found = measure(images, session, method)
        rows.append(
            {
                "session": folder.name,
                "method": name,
                "frames": len(images),
                "seconds": seconds,
                **accuracy(found, truth),
            }
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    config = DEMO["simulated_sessions"]
    parser.add_argument("--sessions", nargs="*", default=list(config), help="default: every declared session")
    parser.add_argument(
        "--extra-hard", action="store_true", help="add a lab session with stray objects, glare, occlusions, blur"
    )
    args = parser.parse_args()
    cv2.setNumThreads(1)
    specs = {name: config[name] for name in args.sessions}
    if args.extra_hard:
        specs["lab_hard"] = {"scenario": "lab", "seed": 2009, **HARD}
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for name, spec in specs.items():
            rows += bench_session(session_folder(name, spec, Path(scratch)))
    report(pd.DataFrame(rows))


def report(table: pd.DataFrame) -> None:
    table["fps_per_core"] = table["frames"] / table["seconds"]
    decode = table[table["method"] == "decode"].set_index("session")["seconds"]
    table["time_vs_decode"] = table["seconds"] / table["session"].map(decode)
    pd.set_option("display.width", 200)
    print(table.round(4).to_string(index=False))
    total = table.groupby("method")[["frames", "seconds"]].sum()
    total["fps_per_core"] = total["frames"] / total["seconds"]
    total["time_vs_decode"] = total["seconds"] / total.loc["decode", "seconds"]
    print("\nall sessions:\n" + total.round(3).to_string())
    print(
        f"\ngoal: spotcal detection time / decode time = {total.loc['spotcal', 'time_vs_decode']:.2f} (<= 1 meets it)"
    )


if __name__ == "__main__":
    main()
