"""`vs-lines sweep`: seeded, batched, parallel, resumable Monte-Carlo studies."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from vs_lines.cli import main
from vs_lines.config.scenario import load_scenario
from vs_lines.errors import ScenarioError
from vs_lines.loop.setups import cell_config, cell_loop
from vs_lines.studies import sweep as sweep_module
from vs_lines.studies.sweep import SweepSpec, initial_offset, read_results, sweep

ROOT = Path(__file__).resolve().parents[1]


def test_initial_poses_depend_on_seed_and_run_only():
    """Run i's start is the same whatever the chunk size; starts see the lines and respect the bounds."""
    spec = SweepSpec(load_scenario("complex"), runs=30, seed=3, max_translation_m=0.2, max_rotation_deg=40.0)
    setup, desired = spec.setup("plucker"), spec.scenario.desired_pose()
    first = initial_offset(spec, setup, desired, 7)
    again = initial_offset(dataclasses.replace(spec, chunk=4), setup, desired, 7)
    other = initial_offset(dataclasses.replace(spec, seed=4), setup, desired, 7)
    assert np.array_equal(first[0], again[0]) and not np.array_equal(first[0], other[0])
    assert first[1] <= 0.2 and first[2] <= 40.0


def test_sweep_converges_and_resumes_without_repeating(tmp_path):
    """The paper's law converges on every seeded start; a second call with more runs only adds the new ones."""
    spec = SweepSpec(load_scenario("complex"), runs=12, seed=1, chunk=5)
    path = tmp_path / "results.jsonl"
    summary = sweep(spec, path, workers=2)
    assert summary["runs"] == 12 and summary["converged_fraction"] == 1.0 and summary["runs_per_s"] > 0
    summary = sweep(dataclasses.replace(spec, runs=20), path, workers=2)
    records = read_results(path)
    assert summary["runs"] == 20 and len(records) == 20
    assert sorted(r["run"] for r in records) == list(range(20))


def test_cell_records_of_another_part_pose_are_not_resumed():
    """A cell sweep's record carries the part's pose; one written with the part elsewhere (or before records
    had it) does not count as done, so a resumed sweep reruns it instead of mixing layouts."""
    spec = SweepSpec(load_scenario("complex"), runs=2, sim="mujoco")
    record = sweep_module._identity(spec, "plucker", 1)
    assert record["part_position"] == [0.95, 0.5, 0.1] and sweep_module._belongs(record, spec)
    assert not sweep_module._belongs({**record, "part_position": [0.70, 0.50, 0.10]}, spec)
    assert not sweep_module._belongs({k: v for k, v in record.items() if not k.startswith("part_")}, spec)


def test_sweep_command_prints_a_summary_line(tmp_path, capsys):
    """`vs-lines sweep` ends with a JSON line holding runs, converged_fraction and runs_per_s per controller."""
    path = tmp_path / "sweep.jsonl"
    assert main(["sweep", "--runs", "4", "--controller", "plucker", "--controller", "pbvs", "--workers", "1",
                 "--results", str(path)]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["runs"] == 8 and set(summary["by_controller"]) == {"plucker", "pbvs"}
    assert {"converged_fraction", "runs_per_s"} <= set(summary)


def test_bad_sweep_options_are_refused():
    """Unknown controllers and out-of-range bounds raise ScenarioError naming the option."""
    scenario = load_scenario("complex")
    with pytest.raises(ScenarioError, match="--controller"):
        SweepSpec(scenario, controllers=("magic",))
    with pytest.raises(ScenarioError, match="--max-rotation-deg"):
        SweepSpec(scenario, max_rotation_deg=200.0)


def test_a_backend_that_fails_to_start_leaves_no_results_file(tmp_path, monkeypatch, capsys):
    """`sweep --backend ray` without Ray exits 2 with the install hint and writes no (empty) results file."""
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError, installed or not
    path = tmp_path / "sweep.jsonl"
    assert main(["sweep", "--runs", "2", "--backend", "ray", "--results", str(path)]) == 2
    assert 'pip install "vs-lines[ray]"' in capsys.readouterr().err
    assert not path.exists()


def test_killed_sweep_counts_every_run_exactly_once(tmp_path):
    """SIGKILL mid-sweep, then the same command again: every run is in the results exactly once."""
    path = tmp_path / "killed.jsonl"
    command = [sys.executable, "-m", "vs_lines.cli", "sweep", "--runs", "150", "--workers", "1",
               "--results", str(path)]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(read_results(path)) < 1:
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    partial = len(read_results(path))
    assert 0 < partial < 150
    subprocess.run(command, env=env, check=True, capture_output=True)
    runs = [r["run"] for r in read_results(path)]
    assert sorted(runs) == list(range(150))


@pytest.mark.ray
def test_ray_backend_gives_the_same_results_as_local_workers(tmp_path):
    """--backend ray on a local Ray instance: the same runs, statuses and steps as the local process pool."""
    import ray

    spec = SweepSpec(load_scenario("complex"), runs=6, seed=2, chunk=3)
    sweep(spec, tmp_path / "local.jsonl", workers=2)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        summary = sweep(spec, tmp_path / "ray.jsonl", backend="ray")
    finally:
        ray.shutdown()
    def key(path: Path) -> list[tuple]:
        return sorted((r["run"], r["status"], r["steps"]) for r in read_results(path))
    assert summary["runs"] == 6 and key(tmp_path / "ray.jsonl") == key(tmp_path / "local.jsonl")


def test_min_rotation_draws_hard_starts_and_is_checked(tmp_path, capsys):
    """--min-rotation-deg 60 --max-rotation-deg 170: every start turns 60–170°; the report names the range; a
    minimum above the maximum is refused naming the option."""
    results = tmp_path / "hard.jsonl"
    assert main(["sweep", "--runs", "6", "--min-rotation-deg", "60", "--max-rotation-deg", "170", "--unbounded",
                 "--workers", "1", "--results", str(results)]) in (0, 1)
    records = [json.loads(line) for line in results.read_text().splitlines()]
    angles = [r["initial_rotation_deg"] for r in records]
    assert len(records) == 6 and all(60 <= a <= 170 for a in angles)
    assert all(r["min_rotation_deg"] == 60 for r in records)
    capsys.readouterr()
    assert main(["report", str(results)]) == 0 and "rotation 60.0–170.0°" in capsys.readouterr().out
    assert main(["sweep", "--runs", "1", "--min-rotation-deg", "90", "--max-rotation-deg", "60",
                 "--results", str(tmp_path / "x.jsonl")]) == 2
    assert "--min-rotation-deg 90" in capsys.readouterr().err


def test_part_placement_error_is_drawn_within_its_bounds_and_refused_outside_the_cell():
    """Each run's part offset is seeded by the run, bounded by M and DEG and stays on the table (a shift in its
    plane, a turn about the vertical); the kinematic simulator has no part to move."""
    from vs_lines.geometry.se3 import so3_log
    from vs_lines.studies.sweep import placement_offset

    spec = SweepSpec(load_scenario("complex"), sim="mujoco", part_placement_error=(0.05, 5.0))
    up = np.array([0.0, 0.0, 1.0])  # the part frame's z is the world's vertical in the cell
    offsets = [placement_offset(spec, run, up) for run in range(200)]
    assert all(m <= 0.05 and d <= 5.0 for _, m, d in offsets)
    assert max(m for _, m, _ in offsets) > 0.045 and max(d for _, _, d in offsets) > 4.5
    T, m, d = offsets[3]
    assert np.linalg.norm(T[:3, 3]) == pytest.approx(m) and np.degrees(np.linalg.norm(so3_log(T[:3, :3]))) == (
        pytest.approx(d))
    assert all(abs(o[0][2, 3]) < 1e-12 and np.allclose(o[0][:3, 2], up) for o in offsets)  # on the table
    np.testing.assert_array_equal(placement_offset(spec, 3, up)[0], T)
    with pytest.raises(ScenarioError, match="add --sim mujoco"):
        SweepSpec(load_scenario("complex"), part_placement_error=(0.05, 5.0))
    with pytest.raises(ScenarioError, match="--placement-error"):
        SweepSpec(load_scenario("complex"), sim="mujoco", part_placement_error=(-0.01, 5.0))


def test_the_servo_finds_a_part_that_is_not_where_the_cell_says():
    """The paper's use case in the cell: after teaching, the part stands 3 cm and 3° away from where the cell and
    the taught image put it; from `translation`'s start the servo, which is not told, brings the camera to the
    taught view of the part where it really is."""
    from vs_lines import cell as vc
    from vs_lines.geometry.se3 import make_pose, so3_exp
    from vs_lines.plants import cell_run

    scenario = load_scenario("translation")
    config, loop = cell_config(scenario), cell_loop(scenario)
    session = cell_run.open_session(config, loop.profile, loop.imaging, render_ahead=loop.render_ahead)
    try:
        T_world_part = config.part.T_world_part
        teaching = cell_run.teach(session, T_world_part @ scenario.desired_pose())
        placed = make_pose(so3_exp(np.radians(3.0) * np.array([0.6, 0.0, 0.8])), np.array([0.02, -0.02, 0.01]))
        vc.move_part(session.cell, T_world_part @ placed)
        goal = teaching._replace(T_world_camera=T_world_part @ placed @ scenario.desired_pose())
        result = cell_run.servo(session, loop, goal, T_world_part @ scenario.initial_pose())
    finally:
        session.renderer.close()
    assert result.status == "converged", result.message
    assert result.translation_error_m < 5e-4 and np.degrees(result.rotation_error_rad) < 0.05


@pytest.mark.parametrize(("runs", "workers"), [(50, 2), (4, 2), (10, 2), (100, 2), (1, 2), (50, 1), (7, 4), (33, 3)])
def test_cell_chunks_keep_every_worker_busy(runs, workers):
    """The cell's chunks are at most CELL_CHUNK runs, a multiple of the workers in number (when there are runs
    enough) and within one run of each other but the last, so no worker ends with a chunk alone."""
    size = sweep_module.balanced_chunk(runs, workers)
    chunks = -(-runs // size)
    assert 1 <= size <= sweep_module.CELL_CHUNK
    assert chunks % workers == 0 or runs < workers
    assert chunks <= workers * -(-runs // (workers * sweep_module.CELL_CHUNK))  # no more rounds than needed
