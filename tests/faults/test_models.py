"""Model loading is bounded: a URDF whose joints form a cycle, a joint without its link, a non-numeric
attribute, a mesh that is a system file or a FIFO, a body MuJoCo refuses (no inertia), an asset it cannot
decode: each exits 2 naming the file and the element, in bounded time and memory, with the model
file unchanged, nothing written (no summary, no recording, no MUJOCO_LOG.TXT)."""

from __future__ import annotations

import logging
import os

import pytest

from faults.harness import fingerprint, vs_lines
from faults.models import mjcf, urdf

CASES = {
    "cycle.urdf": (urdf(cycle=True), "joints form a cycle through joint 'j5'"),
    "missing.urdf": (urdf(missing_link=True), "joint 'j3': its child link 'l4' is not a <link> of the file"),
    "words.urdf": (urdf(origin="0 0 zero"), "joint 'j2': <origin xyz='0 0 zero'> must be 3 finite numbers"),
    "nan.urdf": (urdf(origin="0 nan 0"), "joint 'j2': <origin xyz='0 nan 0'> must be 3 finite numbers"),
    "system.urdf": (urdf(mesh="/etc/passwd"), "its mesh '/etc/passwd' is not a mesh file"),
    "fifo.urdf": (urdf(mesh="pipe.stl"), "its mesh 'pipe.stl' is not found"),  # a FIFO: never opened
    "inertia.urdf": (urdf(no_inertia=True), "MuJoCo cannot build it: Error: mass and inertia of moving bodies"),
    "inertia.xml": (mjcf(no_inertia=True), "Element name 'b3'"),
    "system.xml": (mjcf(mesh="/etc/passwd"), "its mesh file '/etc/passwd' is not a mesh file"),
    "garbage.xml": (mjcf(mesh="garbage.stl"), "stl_decoder: invalid header"),
}


@pytest.mark.parametrize("name", CASES)
def test_a_broken_arm_model_exits_2_naming_file_and_element(tmp_path, name):
    """`run --robot FILE` of a broken model: exit 2 naming the file and the element; nothing written."""
    text, message = CASES[name]
    (tmp_path / name).write_text(text)
    (tmp_path / "garbage.stl").write_text("not a mesh")
    os.mkfifo(tmp_path / "pipe.stl")
    before = fingerprint(tmp_path)
    done = vs_lines("run", "--robot", name, "--render", "fast", "--max-steps", "5", "--summary", "s.json",
                    "--record", "r.rrd", cwd=tmp_path, timeout=90, memory_mb=4096)
    assert done.status == 2 and str(tmp_path / name) in done.stderr and message in done.stderr, done.stderr
    assert fingerprint(tmp_path) == before


def test_mujoco_warnings_go_to_logging_not_to_the_working_folder(tmp_path, monkeypatch, caplog):
    """A MuJoCo warning (an unstable step) is logged by `vs_lines.mujoco`; no MUJOCO_LOG.TXT appears."""
    import mujoco

    import vs_lines.cell  # noqa: F401  (routes MuJoCo's warnings)

    monkeypatch.chdir(tmp_path)
    model = mujoco.MjModel.from_xml_string('<mujoco><worldbody><body><freejoint/><geom size="0.1"/></body>'
                                           "</worldbody></mujoco>")
    data = mujoco.MjData(model)
    data.qvel[:] = 1e300
    with caplog.at_level(logging.WARNING, logger="vs_lines.mujoco"):
        mujoco.mj_step(model, data)
    assert "Nan, Inf or huge value in QVEL" in caplog.text and fingerprint(tmp_path) == {}
