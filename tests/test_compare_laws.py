"""scripts/compare_laws.py: the report's sentences are computed from the runs they describe, not written in."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from vs_lines.config.scenario import load_scenario
from vs_lines.studies.sweep import SweepSpec, read_results, sweep

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "compare_laws.py"
spec = importlib.util.spec_from_file_location("compare_laws", SCRIPT)
compare = importlib.util.module_from_spec(spec)
spec.loader.exec_module(compare)


def records(errors_mm: dict[str, float], condition: str = "noise-1px") -> list[dict]:
    """Three runs per law whose median final error is ``errors_mm[law]`` [mm]."""
    return [{"controller": law, "condition": condition, "translation_error_m": 1e-3 * mm * scale}
            for law, mm in errors_mm.items() for scale in (0.5, 1.0, 3.0)]


def test_the_filtered_sentence_compares_like_with_like():
    """Which law leads, unfiltered and with the same filter for every law, comes from the data; the paper's law
    filtered is never ranked against the baselines unfiltered."""
    unfiltered = records({"plucker": 7.5, "line-ibvs-laser": 6.5, "point-ibvs": 3.1, "pbvs": 3.6})
    ahead = compare._filtered_text(unfiltered, records({"plucker": 1.8, "line-ibvs-laser": 1.9, "point-ibvs": 1.1,
                                                        "pbvs": 2.1}))
    assert "as it stands: point-ibvs ends nearest, at 3.1 mm, ahead of the paper's law's 7.5 mm" in ahead
    assert "same filter: point-ibvs ends nearest, at 1.1 mm, ahead of the paper's law's 1.8 mm" in ahead
    assert "from 7.5 to 1.8 mm (4.2× nearer)" in ahead and "nearer than every" not in ahead
    leading = compare._filtered_text(unfiltered, records({"plucker": 1.0, "line-ibvs-laser": 5.0,
                                                          "point-ibvs": 4.5, "pbvs": 6.0}))
    assert "same filter: plucker ends nearest, at 1.0 mm." in leading


def test_the_share_along_the_view_line_is_measured_on_the_recorded_runs(tmp_path):
    """The re-simulated runs end where the sweep's records say; the share along u_l* is at most the whole error;
    records that do not match are refused."""
    scenario = load_scenario("complex")
    path = tmp_path / "noise.jsonl"
    sweep(SweepSpec(scenario, ("plucker",), 3, 0, 0.3, 60.0, condition="noise-1px"), path, workers=1)
    recorded = read_results(path)
    along, total = compare.along_view_line(scenario, 0, 3, recorded, "plucker", "noise-1px")
    assert 0.0 < along <= total
    assert total == pytest.approx(np.median([r["translation_error_m"] for r in recorded]))
    wrong = [{**r, "translation_error_m": 2.0 * r["translation_error_m"]} for r in recorded]
    with pytest.raises(ValueError, match="does not end where the records say"):
        compare.along_view_line(scenario, 0, 3, wrong, "plucker", "noise-1px")
