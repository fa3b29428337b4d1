"""Rerun recordings: a run writes every entity of the path scheme, over the sim-time timeline."""

from __future__ import annotations

import re

import pytest
import rerun.chunk

from vs_lines.cli import main
from vs_lines.record import paths


def entity_rows(path) -> dict[str, int]:
    """Rows per temporal entity path in a .rrd file (summed over its chunks)."""
    summary = str(rerun.chunk.RrdReader(path).store().summary())
    rows: dict[str, int] = {}
    for entity, count in re.findall(r"^(/\S+) rows=(\d+) static=False", summary, re.MULTILINE):
        rows[entity] = rows.get(entity, 0) + int(count)
    return rows


def test_kinematic_run_records_every_stage(tmp_path, capsys):
    """`run --record F.rrd` logs camera poses, image lines, spot, beam and the paper's plots at every step."""
    target = tmp_path / "run.rrd"
    assert main(["run", "--sim", "kinematic", "--scenario", "translation", "--record", str(target)]) == 0
    steps = int(capsys.readouterr().out.split('"steps": ')[1].split(",")[0])
    rows = entity_rows(target)
    for path in (paths.CAMERA, paths.IMAGE_LINES, paths.LASER_SPOT, paths.LASER_BEAM, paths.JUNCTION,
                 paths.ROTATION_CONTROL, paths.TRANSLATION_CONTROL, paths.ORIENTATION_ERROR, paths.IMAGE_ERROR,
                 paths.LASER_ERROR, paths.LYAPUNOV_U, paths.LYAPUNOV_H):
        assert rows.get("/" + path) == steps + 1, path


@pytest.mark.parametrize("name", ["run.txt", "missing-dir/run.rrd"])
def test_bad_recording_path_exits_2_before_running(tmp_path, capsys, name):
    """A recording path without .rrd or in a missing folder is refused before any work."""
    assert main(["run", "--sim", "kinematic", "--scenario", "translation", "--record", str(tmp_path / name)]) == 2
    assert "--record" in capsys.readouterr().err
