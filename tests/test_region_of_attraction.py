"""scripts/region_of_attraction.py: the grid it draws and what it measures."""

import importlib.util
from pathlib import Path

import numpy as np

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "region_of_attraction.py"
spec = importlib.util.spec_from_file_location("region_of_attraction", SCRIPT)
roa = importlib.util.module_from_spec(spec)
spec.loader.exec_module(roa)


def test_small_turns_converge_and_the_table_has_a_row_per_law_and_border():
    """At 0° every valid start converges for the paper's law; starts the camera cannot see are left out."""
    fraction = roa.converged_fraction("plucker", False, samples=2, seed=0)
    assert fraction.shape == (len(roa.ANGLES_DEG), len(roa.TRANSLATIONS_M))
    assert np.all(fraction[0] == 1.0)
    assert np.isnan(fraction).any()  # some large turns have no start that sees the part
    table = roa.table({(law, b): fraction for law in roa.LAWS for b in (False, True)})
    assert len(table) == 2 + 2 * len(roa.LAWS) and table[2].startswith("| plucker | 640×480 | 100 %")
