"""Rendered cell scenes with ground truth for the vision tests and bench, and tests of the premises the
pipeline builds on: §4.4 recovers the true edge directions, and every inside-octant view is a counter-clockwise fork."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pytest

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.geometry import LineFeatures, pixel_line, project
from vs_lines.geometry.vectors import normalize
from vs_lines.model.arm import READY_Q
from vs_lines.vision import edge_orientations
from vs_lines.vision.features import oriented_normals
from vs_lines.vision.lines2d import cross2

WIDTH, HEIGHT = 640, 480


class Scene(NamedTuple):
    """A cell, its robot model, a quality renderer and the camera intrinsics."""

    cell: vc.Cell
    robot: vr.RobotModel
    renderer: vc.CellRenderer
    K: np.ndarray


class Truth(NamedTuple):
    """Ground truth of one image: features (x, y, z, outward), pixel junction, far ends, spot [px]."""

    features: LineFeatures
    junction_px: np.ndarray
    ends_px: np.ndarray
    spot_px: np.ndarray


#: The part's position the vision tests' expectations were measured with (the cell's default until the part
#: moved out, away from the arm's shoulder singularity). The tests keep it, so that the images they check do not
#: change with the cell's layout: the lights are fixed in the world, and what lies around the part is in view.
VISION_TEST_PART = vc.PartConfig(position=np.array([0.70, 0.50, 0.10]))


def make_scene(profile: str = "quality") -> Scene:
    """The vision tests' cell (the part at ``VISION_TEST_PART``) with a renderer (close ``scene.renderer`` when
    done)."""
    config = vc.CellConfig(part=VISION_TEST_PART)
    cell = vc.make_cell(config)
    return Scene(cell, vr.load_robot(config.rig), vc.make_renderer(cell, profile=profile),  # type: ignore[arg-type]
                 vc.camera_intrinsics(cell))


def truth_of(scene: Scene) -> Truth:
    """The ground truth at the cell's current state."""
    gt = vc.ground_truth(scene.cell)
    h = np.array([edge.h for edge in gt.edges])
    u = np.array([edge.u for edge in gt.edges])
    hit = np.full(3, np.nan) if gt.laser_hit_camera is None else gt.laser_hit_camera
    spot = project(scene.K, hit)
    return Truth(LineFeatures(h=h, u=u, junction=normalize(gt.junction), laser=np.nan),
                 project(scene.K, gt.junction), project(scene.K, gt.edge_ends), spot)


def visible_length(truth: Truth, k: int, margin: float = 2.0) -> float:
    """Length [px] of edge k's image inside the image (less ``margin``)."""
    t = np.linspace(0.0, 1.0, 400)[:, None]
    points = truth.junction_px + t * (truth.ends_px[k] - truth.junction_px)
    inside = ((points[:, 0] > margin) & (points[:, 0] < WIDTH - 1 - margin) & (points[:, 1] > margin)
              & (points[:, 1] < HEIGHT - 1 - margin))
    return float(inside.mean() * np.linalg.norm(truth.ends_px[k] - truth.junction_px))


def in_view(truth: Truth, margin: float = 60.0, min_edge_px: float = 90.0) -> bool:
    """The junction at least ``margin`` inside the image, each edge ≥ ``min_edge_px`` visible, spot seen."""
    j = truth.junction_px
    return bool(margin < j[0] < WIDTH - margin and margin < j[1] < HEIGHT - margin
                and all(visible_length(truth, k) >= min_edge_px for k in range(3))
                and np.all(np.isfinite(truth.spot_px)))


def random_configurations(scene: Scene, rng: np.random.Generator, count: int) -> list[np.ndarray]:
    """``count`` joint configurations reachable by IK with the trihedron in view, camera inside the octant
    0.35–0.8 m from the junction, views within ~25° of the diagonal and any roll."""
    found: list[np.ndarray] = []
    while len(found) < count:
        view = np.array([-1.0, -1.0, -1.0]) + rng.normal(scale=0.25, size=3)
        up = np.array([0.0, 0.0, 1.0]) + rng.normal(scale=0.6, size=3)
        try:
            q = vr.solve_ik(scene.robot, vc.view_of_part(scene.cell.config, rng.uniform(0.35, 0.8), view, up),
                            READY_Q)
        except (vr.UnreachableError, ValueError):
            continue
        vc.set_joint_positions(scene.cell, q)
        if in_view(truth_of(scene)):
            found.append(q)
    return found


def render(scene: Scene, q: np.ndarray) -> tuple[np.ndarray, Truth]:
    """The image (H, W, 3) uint8 and the ground truth at joint positions q."""
    vc.set_joint_positions(scene.cell, q)
    return scene.renderer.render().copy(), truth_of(scene)


def smooth_path(q0: np.ndarray, q1: np.ndarray, frames: int) -> list[np.ndarray]:
    """Joint positions from q0 to q1 along a smooth (cosine-timed) straight joint path."""
    s = 0.5 - 0.5 * np.cos(np.linspace(0.0, np.pi, frames))
    return [q0 + si * (q1 - q0) for si in s]


def angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angles [deg] between unit vectors (..., 3)."""
    return np.degrees(np.arccos(np.clip(np.einsum("...k,...k->...", a, b), -1.0, 1.0)))


def line_distance_px(lines_px: np.ndarray, truth: Truth) -> np.ndarray:
    """(3,) mean distance [px] of each true visible edge image from the measured pixel line."""
    out = []
    for k in range(3):
        t = np.linspace(0.0, 1.0, 200)[:, None]
        points = truth.junction_px + t * (truth.ends_px[k] - truth.junction_px)
        inside = ((points[:, 0] >= 0) & (points[:, 0] <= WIDTH - 1) & (points[:, 1] >= 0)
                  & (points[:, 1] <= HEIGHT - 1))
        out.append(np.mean(np.abs(points[inside] @ lines_px[k, :2] + lines_px[k, 2])))
    return np.array(out)


@pytest.fixture(scope="module")
def scene_views() -> list[tuple[Scene, Truth]]:
    scene = make_scene()
    truths = []
    for q in random_configurations(scene, np.random.default_rng(4), 50):
        vc.set_joint_positions(scene.cell, q)
        truths.append(truth_of(scene))
    scene.renderer.close()
    return [(scene, truth) for truth in truths]


def test_section_4_4_recovers_the_true_edge_directions(scene_views) -> None:
    """§4.4 (derived form, ε = −1) gives the true u_i from the true h_i and u_l to 1e-9 over 50 IK views."""
    h = np.array([truth.features.h for _, truth in scene_views])
    junction = np.array([truth.features.junction for _, truth in scene_views])
    u = edge_orientations(h, junction)
    assert np.max(np.abs(u - np.array([truth.features.u for _, truth in scene_views]))) < 1e-9
    assert np.all(np.isnan(edge_orientations(h[:, [0, 0, 1]], junction)))  # two equal lines: no trihedron


def test_true_views_are_counter_clockwise_forks_with_eq_55_normals(scene_views) -> None:
    """Every view: image angles between edges > 90°, x → y → z counter-clockwise on screen, h_i as eq (55)."""
    for scene, truth in scene_views:
        d = normalize(truth.ends_px - truth.junction_px)
        assert np.all([d[i] @ d[(i + 1) % 3] < 0 for i in range(3)])
        assert np.all(cross2(d, d[[1, 2, 0]]) < 0)
        lines = pixel_line(truth.features.h, scene.K)
        outward = np.sign(np.einsum("ij,ij->i", np.stack([-lines[:, 1], lines[:, 0]], -1), d))
        h = oriented_normals(lines * outward[:, None], scene.K)
        assert np.max(np.abs(h - truth.features.h)) < 1e-9
