"""The planning study of the default configuration ships with the package (spotcal/plan/shipped_study/):
the workflow reads it instead of computing it, and this computes it anew to keep it honest."""

import json

import pandas as pd
import pytest

from spotcal.core.cache import read_entry
from spotcal.plan import stage
from spotcal.plan import study as study_module
from spotcal.plan.study import study_results


def _outputs(folder):
    return {
        "figures": folder / "plan_study_figures.json",
        "plot": folder / "plots" / "plan_study.png",
        "table": folder / "tables" / "plan_study.csv",
        "headline": folder / "headline.json",
    }


def test_the_default_configuration_reads_the_shipped_study_and_another_computes_once(tmp_path, monkeypatch):
    computed = []

    def study(seeds, jobs, criterion, detection_px, first_seed):
        computed.append(seeds)
        table, document = read_entry(stage.SHIPPED_STUDY)
        return table[table["seed"] < seeds], None, {**document, "seeds": seeds}

    monkeypatch.setattr(study_module, "study_results", study)
    headline = stage.plan_study(**_outputs(tmp_path / "default"))
    assert computed == [] and headline == read_entry(stage.SHIPPED_STUDY)[1]
    assert all(path.is_file() for path in _outputs(tmp_path / "default").values())
    for _ in range(2):
        stage.plan_study(**_outputs(tmp_path / "five"), seeds=5)
    assert computed == [5]  # the second time from the cache
    assert pd.read_csv(tmp_path / "five" / "study.csv")["seed"].max() == 4


@pytest.mark.slow
def test_the_shipped_study_is_what_the_code_computes():
    """If this fails, the study's numbers changed: `.venv/bin/python benchmarks/plan.py --ship`
    writes the new ones (and say why they changed). To a relative 1e-5, not bit for bit: its fits
    run through BLAS, whose kernels differ by processor (the code of 60864a1, which shipped these
    numbers, computes them 1e-6 mm apart on an AMD EPYC with OpenBLAS's Haswell kernels)."""
    parameters = json.loads((stage.SHIPPED_STUDY / "key.json").read_text())["parameters"]
    table, document = read_entry(stage.SHIPPED_STUDY)
    results, _, fresh = study_results(
        parameters["seeds"], 2, parameters["criterion"], parameters["detection_px"], parameters["first_seed"]
    )
    pd.testing.assert_frame_equal(results, table, check_exact=False, rtol=1e-5, atol=1e-9)
    assert _close(json.loads(json.dumps(fresh)), document)


def _close(a, b) -> bool:
    """Two JSON documents equal, their numbers to a relative 1e-5."""
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    if isinstance(a, float) or isinstance(b, float):
        return a == pytest.approx(b, rel=1e-5, abs=1e-12)
    return a == b
