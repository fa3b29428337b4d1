"""The seam-following law and the seam sensor's geometry (control/seam.py), numpy only; the true seams and
their errors (cell/seams.py)."""

import math

import numpy as np
import pytest

from vs_lines.cell.seams import bisectors, seam_errors, seam_points
from vs_lines.cell.spot_marker import spot_discs
from vs_lines.control.seam import (
    beam_plate,
    camera_on_seam,
    disc_stack_image_offset,
    laser_spot_point,
    local_seam,
    plate_normals,
    seam_point_from_laser,
    seam_screw,
    sphere_image_offset,
    weld_geometry,
)
from vs_lines.geometry.laser import laser_beam
from vs_lines.geometry.se3 import inverse, se3_exp, transform_points

TIP, AXIS = np.array([0.0, 0.0858, 0.0898]), np.array([0.0, -0.18328243, 0.9830603])


@pytest.mark.parametrize("travel_deg, roll_deg", [(0.0, 30.0), (12.0, -20.0)])
def test_weld_geometry_puts_the_torch_axis_at_the_travel_angle_in_the_seams_plane(travel_deg, roll_deg):
    weld = weld_geometry(TIP, AXIS, 0.015, math.radians(travel_deg), math.radians(roll_deg))
    frame = np.stack([weld.travel, weld.bisector, weld.lateral])
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-12)
    tau = math.radians(travel_deg)
    np.testing.assert_allclose(weld.axis, -math.cos(tau) * weld.bisector + math.sin(tau) * weld.travel, atol=1e-12)
    np.testing.assert_allclose(weld.contact, TIP + 0.015 * weld.axis, atol=1e-15)


def test_the_seam_point_from_the_image_line_and_the_laser_is_exact():
    weld = weld_geometry(TIP, AXIS, 0.015, 0.0, math.radians(30.0))
    normal = plate_normals(weld)[1]
    h = np.cross(weld.contact, weld.travel)
    h /= np.linalg.norm(h)
    spot = weld.contact + 0.1 * weld.travel + 0.008 * np.cross(normal, weld.travel)  # on that plate
    point, u = seam_point_from_laser(h, normal, spot)
    np.testing.assert_allclose(abs(u @ weld.travel), 1.0, atol=1e-12)
    np.testing.assert_allclose(point, weld.contact + 0.1 * weld.travel, atol=1e-12)


def test_the_default_laser_lights_one_plate_of_the_taught_weld():
    weld = weld_geometry(TIP, AXIS, 0.015, 0.0, math.radians(30.0))
    plate = beam_plate(weld, *laser_beam(0.06, 3.0))
    with pytest.raises(ValueError, match="neither plate"):
        beam_plate(weld, np.zeros(3), -weld.bisector * 0 - np.array([0.0, 0.0, 1.0]))
    assert plate in (0, 1)


def test_the_image_of_a_sphere_is_off_the_image_of_its_centre_as_its_tangent_cone_says():
    centre, radius = np.array([0.04, -0.02, 0.06]), 0.004
    rng = np.random.default_rng(1)
    d = rng.normal(size=(200_000, 3))
    surface = centre + radius * d / np.linalg.norm(d, axis=1, keepdims=True)
    image = surface[:, :2] / surface[:, 2:]
    radial = centre[:2] / np.linalg.norm(centre[:2])
    extent = image @ radial
    brute = 0.5 * (extent.max() + extent.min()) - (centre[:2] / centre[2]) @ radial
    np.testing.assert_allclose(sphere_image_offset(centre, radius) @ radial, brute, rtol=2e-3)
    assert abs(brute) > 1e-3  # the effect is real here: ~2 px at f = 415 px


def test_a_disc_facing_the_camera_is_centred_as_its_tangent_cone_says():
    """A disc whose normal is its view line images inside the cone of half-angle atan(r / d): brute force
    (points of its rim projected) against disc_stack_image_offset for one disc."""
    centre, radius = np.array([0.05, -0.03, 0.07]), 0.006
    axis = centre / np.linalg.norm(centre)
    x = np.cross(axis, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    angle = np.linspace(0.0, 2 * np.pi, 100_000)
    rim = centre + radius * (np.cos(angle)[:, None] * x + np.sin(angle)[:, None] * np.cross(axis, x))
    image = rim[:, :2] / rim[:, 2:]
    radial = centre[:2] / np.linalg.norm(centre[:2])
    extent = image @ radial
    brute = 0.5 * (extent.max() + extent.min()) - (centre[:2] / centre[2]) @ radial
    offset = disc_stack_image_offset(centre, np.array([radius]), np.zeros(1), np.ones(1))
    np.testing.assert_allclose(offset @ radial, brute, rtol=2e-3)
    assert abs(brute) > 1e-3


def test_the_laser_hit_is_recovered_from_the_spot_markers_image():
    """The hit triangulated from where the stack of discs the cell draws (its rings) is centred."""
    origin, direction = laser_beam(0.06, 3.0)
    hit = origin + 0.05 * direction
    radii, lifts, steps = spot_discs(0.008)
    K = np.array([[415.7, 0.0, 319.5], [0.0, 415.7, 239.5], [0.0, 0.0, 1.0]])
    image = hit[:2] / hit[2] + disc_stack_image_offset(hit, radii, lifts, steps)
    spot_px = K[:2, :2] @ image + K[:2, 2]
    assert np.linalg.norm(image - hit[:2] / hit[2]) * K[0, 0] > 0.5  # the correction matters here
    np.testing.assert_allclose(laser_spot_point(spot_px, K, origin, direction, radii, lifts, steps), hit,
                               atol=1e-6)


def test_local_seam_fits_the_measured_points_near_the_torch():
    s = np.linspace(0.0, 0.3, 301)
    points = np.stack([s, 0.002 * (s / 0.3) ** 2, np.zeros_like(s)], axis=1)
    point, u = local_seam(points, np.array([0.15, 0.01, 0.0]), 0.01)
    np.testing.assert_allclose(point[0], 0.15, atol=1e-4)
    np.testing.assert_allclose(point[1], 0.002 * 0.25, atol=2e-6)
    np.testing.assert_allclose(u, np.array([1.0, 2 * 0.002 * 0.15 / 0.09, 0.0]) / np.hypot(1, 0.00667), atol=1e-4)


def test_the_law_brings_the_torch_onto_a_straight_seam_and_travels_at_the_speed():
    """Closed loop with an ideal camera (exact SE(3) motion): from 2 mm and 1° off, the contact point ends on
    the seam (1 µm) and moves along it at the commanded speed."""
    weld = weld_geometry(TIP, AXIS, 0.015, 0.0, math.radians(30.0))
    direction, bisector = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 1.0]) / math.sqrt(2)
    T = camera_on_seam(np.zeros(3), direction, bisector, weld)
    T = T @ se3_exp(np.array([0.002, -0.001, 0.0015, 0.01, -0.012, 0.008]))
    dt, speed = 0.02, 0.01
    for _ in range(200):
        T_cw = inverse(T)
        contact = transform_points(T, weld.contact)
        p = (contact @ direction) * direction  # the seam point nearest the contact point
        screw = seam_screw(transform_points(T_cw, p), T_cw[:3, :3] @ direction, T_cw[:3, :3] @ bisector, weld,
                           speed)
        T = T @ se3_exp(screw * dt)
    contact = transform_points(T, weld.contact)
    assert np.linalg.norm(contact - (contact @ direction) * direction) < 1e-6
    np.testing.assert_allclose((T[:3, :3] @ screw[:3] + np.cross(T[:3, :3] @ screw[3:], T[:3, :3] @ weld.contact))
                               @ direction, speed, rtol=1e-6)
    np.testing.assert_allclose(T[:3, :3] @ weld.axis, -bisector, atol=2e-5)  # the angle gain: e^(−2·4 s)·0.015 rad


def test_seam_errors_are_zero_on_the_taught_place_of_a_sagging_seam_and_measure_an_offset():
    T_world_part = np.eye(4)
    T_world_part[:3, 3] = [0.8, 0.45, 0.05]
    s = np.linspace(0.02, 0.38, 50)
    points, tangents = seam_points(0, s, 0.003, 0.4)
    b = bisectors()[0] - (tangents @ bisectors()[0])[:, None] * tangents
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    tips = points + 0.015 * b + [0.8, 0.45, 0.05]
    errors = seam_errors(T_world_part, 0, 0.003, 0.4, tips, -b, 0.015, 0.0)
    np.testing.assert_allclose(errors.s, s, atol=1e-9)
    np.testing.assert_allclose([errors.lateral, errors.standoff, errors.angle], 0.0, atol=1e-9)
    lateral = np.cross(tangents, b)
    moved = seam_errors(T_world_part, 0, 0.003, 0.4, tips + 2e-4 * lateral - 1e-4 * b, -b, 0.015, 0.0)
    np.testing.assert_allclose(moved.lateral, 2e-4, atol=1e-9)
    np.testing.assert_allclose(moved.standoff, -1e-4, atol=1e-9)
    assert points[-1, 2] == pytest.approx(-0.003 * (0.38 / 0.4) ** 2)
