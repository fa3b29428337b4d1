"""Tests of self-occlusion from ground truth: the rays say what the rendered image shows, a run lost behind
the arm says so, and sweeps in the cell redraw the starts at which the arm hides the trihedron."""

import dataclasses

import mujoco
import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.cell.occlusion import arm_occlusion, hidden_points, trihedron_samples
from vs_lines.config.scenario import load_scenario
from vs_lines.geometry import project
from vs_lines.loop.setups import cell_config, cell_loop
from vs_lines.model.arm import READY_Q
from vs_lines.plants import cell_run
from vs_lines.plants.cell_starts import StartCheck
from vs_lines.plants.kinematic_run import simulate
from vs_lines.studies.sweep import SweepSpec, initial_offset

#: The layout before the part moved out (the arm base at the origin, part rotated by π about z) and the start
#: configuration its sweep drew for run 44 of seed 0: the arm had switched shoulders and its upper arm stood
#: between the camera and the junction.
FORMER_PART = vc.PartConfig(position=np.array([0.70, 0.50, 0.10]))
FOLDED_Q = np.array([-2.152, -2.418, 1.648, 0.107, -1.394, -3.044])


@pytest.fixture(scope="module")
def former_cell() -> vc.Cell:
    return vc.make_cell(vc.CellConfig(part=FORMER_PART))


def test_arm_in_front_of_the_junction_is_found_and_named(former_cell: vc.Cell) -> None:
    """The folded arm hides all of edge x and the junction; the message names the upper arm."""
    vc.set_joint_positions(former_cell, FOLDED_Q)
    occlusion = arm_occlusion(former_cell)
    assert occlusion.occluded and occlusion.junction_hidden and occlusion.hidden[0] == 1.0
    assert occlusion.bodies == ("ur5/upper_arm_link",)
    assert occlusion.describe().startswith("the arm (ur5/upper_arm_link) hides 100 % of edge x")


def test_nothing_is_hidden_at_the_default_view() -> None:
    """At the default taught view the arm hides none of the seams and not the junction."""
    config = vc.CellConfig()
    cell = vc.make_cell(config)
    vc.set_joint_positions(cell, vr.solve_ik(vr.load_robot(config.rig), vc.default_desired_pose(config), READY_Q))
    occlusion = arm_occlusion(cell)
    assert not occlusion.occluded and occlusion.describe() == ""
    np.testing.assert_array_equal(occlusion.hidden, np.zeros(3))


def test_hidden_samples_are_those_the_image_shows_covered_by_the_arm(former_cell: vc.Cell) -> None:
    """Segmentation render: a sample the rays call hidden shows an arm geom at its pixel, a visible one does
    not (≥ 95 % agreement: a sample on the arm's silhouette may fall either way)."""
    vc.set_joint_positions(former_cell, FOLDED_Q)
    points = trihedron_samples(former_cell, per_edge=40)
    in_image, hidden, _ = hidden_points(former_cell, points)
    T_camera_world = np.linalg.inv(vc.camera_pose(former_cell))
    pixels = np.rint(project(vc.camera_intrinsics(former_cell),
                             points[in_image] @ T_camera_world[:3, :3].T + T_camera_world[:3, 3])).astype(int)
    renderer = vc.make_renderer(former_cell, profile="fast")
    try:
        renderer.renderer.enable_segmentation_rendering()
        segmentation = renderer.render()  # (H, W, 2): object id, object type
    finally:
        renderer.close()
    width, height = former_cell.config.camera.width, former_cell.config.camera.height
    x, y = np.clip(pixels[:, 0], 0, width - 1), np.clip(pixels[:, 1], 0, height - 1)
    ids, types = segmentation[y, x, 0], segmentation[y, x, 1]
    on_arm = (types == mujoco.mjtObj.mjOBJ_GEOM) & (former_cell.model.geom_group[np.maximum(ids, 0)] == 1)
    assert hidden[in_image].sum() >= 20 and (~hidden[in_image]).sum() >= 20  # both kinds are tested
    assert np.mean(on_arm == hidden[in_image]) >= 0.95


@pytest.fixture(scope="module")
def former_session():
    """The complex scenario taught in the former layout (fast profile)."""
    scenario = load_scenario("complex")
    config = dataclasses.replace(cell_config(scenario), part=FORMER_PART)
    session = cell_run.open_session(config, "fast", render_ahead=False)  # each frame of its own cycle
    teaching = cell_run.teach(session, config.part.T_world_part @ scenario.desired_pose())
    yield session, cell_loop(scenario, render="fast", max_steps=100), teaching
    session.renderer.close()


def test_a_run_lost_behind_the_arm_says_so(former_session) -> None:
    """Servoing from the folded start, the trihedron is lost behind the arm: lost_features, and the message
    and ``self_occlusion`` name the arm's upper link."""
    session, loop, teaching = former_session
    start = vr.camera_pose(session.robot, FOLDED_Q)
    result = cell_run.servo(session, loop, teaching, start)
    assert result.status == "lost_features"
    assert result.self_occlusion.startswith("the arm (ur5/upper_arm_link) hides")
    assert f"self-occlusion: {result.self_occlusion}" in result.message


def test_starts_the_arm_hides_the_trihedron_from_are_redrawn_and_counted(former_session) -> None:
    """Sweep run 44 of seed 0 first drew the folded start: the cell's start check refuses it as self-occluded,
    counts it, and the run gets another start, from which nothing is hidden."""
    session, _, teaching = former_session
    scenario = load_scenario("complex")
    spec = SweepSpec(scenario, runs=100, seed=0, sim="mujoco")
    setup, desired, T_world_part = spec.setup("plucker"), scenario.desired_pose(), FORMER_PART.T_world_part
    check = StartCheck(session.cell, session.robot, T_world_part, teaching.q)
    offset = initial_offset(spec, setup, desired, 44, accept=check)[0]
    counts = check.take_counts()
    assert counts["self_occluded"] >= 1 and set(counts) == {"unreachable", "self_occluded"}
    assert check.take_counts() == {"unreachable": 0, "self_occluded": 0}
    assert check(desired @ offset) and not vc.arm_occlusion(session.cell).occluded


def arm_hides_along_paths(config: vc.CellConfig, runs: int, every: int = 25) -> dict[int, str]:
    """Sweep runs 0..runs−1 of complex (seed 0), with the arm placed as sweeps place it (inverse kinematics
    seeded from the taught configuration, reachable starts only) and followed continuously along the ideal
    simulator's path, sampled every ``every`` steps: {run: what the arm hid} for the runs where it hid anything
    or could not follow the path without jumping to another configuration (across a singularity)."""
    scenario = load_scenario("complex")
    spec = SweepSpec(scenario, runs=runs, seed=0, sim="mujoco")
    setup, desired, T_world_part = spec.setup("plucker"), scenario.desired_pose(), config.part.T_world_part
    cell, robot = vc.make_cell(config), vr.load_robot(config.rig)
    q_taught = vr.solve_ik(robot, T_world_part @ desired, READY_Q)
    starts: dict[bytes, np.ndarray] = {}

    def reachable(T_part_camera: np.ndarray) -> bool:
        try:
            starts[T_part_camera.tobytes()] = vr.solve_ik(robot, T_world_part @ T_part_camera, q_taught)
        except vr.UnreachableError:
            return False
        return True

    initial = np.stack([desired @ initial_offset(spec, setup, desired, run, accept=reachable)[0]
                        for run in range(runs)])
    paths = simulate(setup, desired, initial).history.T_part_camera  # (S + 1, runs, 4, 4)
    hidden = {}
    for run in range(runs):
        q = starts[initial[run].tobytes()]
        for T_part_camera in paths[::every, run]:
            try:
                q = vr.solve_ik(robot, T_world_part @ T_part_camera, q, vr.IkConfig(restarts=0))
            except vr.UnreachableError:
                hidden[run] = "the arm cannot follow the path continuously"
                break
            vc.set_joint_positions(cell, q)
            if what := vc.arm_occlusion(cell).describe():
                hidden[run] = what
                break
    return hidden


def test_the_default_layout_keeps_the_arm_out_of_the_view() -> None:
    """Over the first 100 starts of a complex sweep and along their paths back to the taught pose, the arm
    hides nothing of the trihedron and follows every path continuously. (In the former layout the wrist came
    close to the base's axis, the UR5's shoulder singularity: the arm hid the trihedron at the starts of runs
    44 and 99 and could not follow runs 23 and 50 without switching configuration.)"""
    assert arm_hides_along_paths(vc.CellConfig(), runs=100) == {}
