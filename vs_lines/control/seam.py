"""Following a weld seam: the torch's taught arrangement on the seam, the seam's 3D line from its image line and
the laser, and the seam-following law (travel feed-forward plus lateral / standoff and angle feedback).

Frames: the camera frame (x right, y down, z forward) throughout, SI units. A seam is described at the torch by
its *seam frame*: origin on the seam, axes ``travel`` t (along the seam, the way the torch goes), ``bisector`` b
(perpendicular to t, halving the angle between the two plates, out of the corner) and ``lateral`` l = t × b.
The torch aims at the seam point ``contact`` (the TCP plus the contact-tip-to-work distance along the torch
axis); its work angle puts the torch axis in the (t, b) plane, its travel angle τ tilts it towards t.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vs_lines.geometry.se3 import so3_exp
from vs_lines.geometry.vectors import Array


class WeldGeometry(NamedTuple):
    """Where the seam lies in the camera frame when the torch is on it at the taught angles.

    Attributes:
        contact: (3,) the seam point the torch aims at [m].
        travel, bisector, lateral: (3,) unit axes of the seam frame there (see the module).
        tip: (3,) the torch tip (TCP) [m].
        axis: (3,) unit torch axis, toward the work.
    """

    contact: Array
    travel: Array
    bisector: Array
    lateral: Array
    tip: Array
    axis: Array


def weld_geometry(tip: Array, axis: Array, ctwd_m: float, travel_angle_rad: float, roll_rad: float) -> WeldGeometry:
    """The taught weld: the torch tip ``tip`` (3,) and unit ``axis`` (3,) [camera frame], ``ctwd_m`` from the tip
    to the seam along the axis, the axis tilted by ``travel_angle_rad`` toward the travel direction (push > 0)
    in the (t, b) plane, the camera turned by ``roll_rad`` about the torch axis from the view in which the seam
    ahead runs up the image (the roll changes where the seam and the laser spot fall in the image, not the
    torch's angles).

    t₀ = the image's up direction (−y) made perpendicular to the axis a; t = cos τ t₀ + sin τ a;
    b = (sin τ t − a) / cos τ (so that a = −cos τ b + sin τ t); both turned by the roll about a."""
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    up = np.array([0.0, -1.0, 0.0])
    t0 = up - (up @ a) * a
    t0 /= np.linalg.norm(t0)
    t = np.cos(travel_angle_rad) * t0 + np.sin(travel_angle_rad) * a
    b = (np.sin(travel_angle_rad) * t - a) / np.cos(travel_angle_rad)
    R = so3_exp(roll_rad * a)
    t, b = R @ t, R @ b
    tip = np.asarray(tip, dtype=float)
    return WeldGeometry(tip + ctwd_m * a, t, b, np.cross(t, b), tip, a)


def plate_normals(weld: WeldGeometry) -> Array:
    """(2, 3) unit normals of the two plates meeting at the seam, facing the torch: the plates contain t and
    (b ± l)/√2, so their normals are (b ∓ l)/√2 (camera frame)."""
    b, lateral = weld.bisector, weld.lateral
    return np.stack([(b - lateral), (b + lateral)]) / np.sqrt(2.0)


def beam_plate(weld: WeldGeometry, origin: Array, direction: Array) -> int:
    """Which plate (index into :func:`plate_normals`) the laser beam (origin, unit direction, camera frame) meets
    first on the torch's side of the seam; ValueError when it meets neither."""
    return beam_hit(weld, origin, direction)[0]


def beam_hit(weld: WeldGeometry, origin: Array, direction: Array) -> tuple[int, Array]:
    """:func:`beam_plate`'s plate and where the beam meets it (3,) [m, camera frame]."""
    best, hit = np.inf, -1
    for k, normal in enumerate(plate_normals(weld)):
        along = normal @ direction
        if abs(along) < 1e-12:
            continue
        depth = normal @ (weld.contact - origin) / along
        point = origin + depth * direction - weld.contact
        in_plate = np.cross(normal, weld.travel)  # the plate's direction away from the seam ...
        in_plate *= np.sign(in_plate @ weld.bisector)  # ... on the torch's side
        if 0 < depth < best and point @ in_plate > 0:
            best, hit = depth, k
    if hit < 0:
        raise ValueError("the laser beam meets neither plate of the seam at the taught weld")
    return hit, origin + best * direction


def seam_point_from_laser(h: Array, plate_normal: Array, spot: Array) -> tuple[Array, Array]:
    """The seam's point nearest the laser spot and its direction, camera frame: the seam lies in its
    interpretation plane (unit normal ``h``, through the optical centre: the image line, eq 16) and in the plate
    through the laser's 3D spot ``spot`` with unit normal ``plate_normal``. Direction u = h × n; the point is
    the spot projected on that line."""
    h, n, spot = (np.asarray(v, dtype=float) for v in (h, plate_normal, spot))
    u = np.cross(h, n)
    u /= np.linalg.norm(u)
    A = np.stack([h, n])
    point = np.linalg.lstsq(A, np.array([0.0, n @ spot]), rcond=None)[0]  # the line's point nearest the centre
    return point + ((spot - point) @ u) * u, u


def sphere_image_offset(centre: Array, radius: float) -> Array:
    """(2,) where the image of a sphere (camera-frame ``centre`` (3,), ``radius`` [m]) is centred, less the
    image of its centre, in normalized image coordinates: its outline is the conic of the tangent cone (axis â,
    half-angle β = asin(r/‖c‖)), whose centre lies (tan(α + β) + tan(α − β))/2 from the principal point along
    the radial direction, α the angle of â from the optical axis."""
    centre = np.asarray(centre, dtype=float)
    radial = np.hypot(centre[0], centre[1])
    if radial == 0.0:
        return np.zeros(2)
    alpha = np.arctan2(radial, centre[2])
    beta = np.arcsin(radius / np.linalg.norm(centre))
    shift = 0.5 * (np.tan(alpha + beta) + np.tan(alpha - beta)) - np.tan(alpha)
    return shift * centre[:2] / radial


def disc_stack_image_offset(centre: Array, radii: Array, lifts: Array, steps: Array) -> Array:
    """(2,) where the brightness-weighted centroid of a stack of discs facing the camera falls, less the image of
    ``centre`` (3,) [m, camera frame], in normalized image coordinates. Disc j has radius ``radii[j]`` [m], floats
    ``lifts[j]`` [m] from ``centre`` toward the optical centre and adds ``steps[j]`` to the brightness inside it
    (the laser spot's rings). A disc facing the camera is seen through the same tangent cone as a sphere of
    radius r d / √(d² + r²) (half-angle atan(r / d)), so each is centred as :func:`sphere_image_offset` says;
    the stack's centroid weights each disc's centre by its step times its image area, ∝ (r / d)²."""
    centre = np.asarray(centre, dtype=float)
    distance = np.linalg.norm(centre)
    offsets, weights = [], []
    for radius, lift, step in zip(radii, lifts, steps, strict=True):
        disc = centre * (1.0 - lift / distance)
        d = distance - lift
        offsets.append(sphere_image_offset(disc, radius * d / np.hypot(d, radius)))
        weights.append(step * (radius / d) ** 2)
    return np.average(np.array(offsets), axis=0, weights=np.array(weights))


def laser_spot_point(spot_px: Array, K: Array, origin: Array, direction: Array, radii: Array, lifts: Array,
                     steps: Array) -> Array:
    """The laser's hit (3,) [m, camera frame] from the spot's image centroid ``spot_px`` (2,): the view line
    triangulated with the beam (origin, unit direction), the centroid first corrected for the perspective of
    the spot marker (discs facing the camera floating off the hit, :func:`disc_stack_image_offset`) at the last
    estimate, until the hit moves by less than 1 nm (a contraction: the offset is second order in r / d)."""
    K = np.asarray(K, dtype=float)
    measured = (np.linalg.inv(K) @ np.array([spot_px[0], spot_px[1], 1.0]))[:2]
    offset, point = np.zeros(2), np.full(3, np.inf)
    for _ in range(20):
        ray = np.array([*(measured - offset), 1.0])
        last, point = point, _closest_on_beam(ray / np.linalg.norm(ray), np.asarray(origin, float),
                                              np.asarray(direction, float))
        if np.linalg.norm(point - last) < 1e-9:
            break
        offset = disc_stack_image_offset(point, radii, lifts, steps)
    return point


def _closest_on_beam(ray: Array, origin: Array, direction: Array) -> Array:
    """The point of the beam (origin, unit direction) nearest the view line through the optical centre along
    the unit ``ray``."""
    b = ray @ direction
    return origin + ((ray @ origin) * b - direction @ origin) / (1.0 - b * b) * direction


def local_seam(points: Array, near: Array, half_window_m: float) -> tuple[Array, Array]:
    """The seam through the measured seam points (m, 3) [m] (any frame, ordered along the seam) near ``near``
    (3,): the principal line of the points within ``half_window_m`` of its projection (at least the two on
    either side); returns the point of that line nearest ``near`` and its unit direction, oriented from the
    first point to the last."""
    points = np.asarray(points, dtype=float)
    direction = points[-1] - points[0]
    direction /= np.linalg.norm(direction)
    sigma = (points - points[0]) @ direction
    at = (np.asarray(near) - points[0]) @ direction
    use = np.abs(sigma - at) <= half_window_m
    before, after = np.flatnonzero(sigma <= at), np.flatnonzero(sigma > at)
    if before.size:
        use[before[-1]] = True
    if after.size:
        use[after[0]] = True
    if use.sum() < 2:
        use[np.argsort(np.abs(sigma - at))[:2]] = True
    chosen = points[use]
    centre = chosen.mean(axis=0)
    _, _, vt = np.linalg.svd(chosen - centre)
    u = vt[0] if vt[0] @ direction > 0 else -vt[0]
    return centre + ((np.asarray(near) - centre) @ u) * u, u


class SeamGains(NamedTuple):
    """Gains of the seam-following law [1/s]: position (lateral and standoff) and torch angles."""

    position: float = 4.0
    angle: float = 2.0


#: The default gains.
SEAM_GAINS = SeamGains()


def seam_screw(seam_point: Array, travel: Array, bisector: Array, weld: WeldGeometry, speed_m_s: float,
               gains: SeamGains = SEAM_GAINS) -> Array:
    """The camera screw (v, ω) (6,) [m/s, rad/s] that moves the torch along the measured seam at ``speed_m_s``
    and onto it. Inputs in the camera frame: the seam point nearest the torch's contact point, the seam's unit
    travel direction and bisector there (measured), and the taught ``weld``.

    Rotation: ω = μ_a (t* × t + b* × b) aligns the measured seam frame with the taught one (for a fixed
    vector, u̇ = −ω × u, so ½‖u − u*‖² decreases at the rate μ_a ‖u* × u‖², as eq 43).
    Translation: the contact point X₀ (rigid with the camera) must move at
    v(X₀) = speed · t + μ_p (I − t tᵀ)(p − X₀): the travel as a feed-forward along the measured direction and
    the lateral / standoff offset p − X₀ driven to zero; a rigid body's point moves at v + ω × X₀, hence
    v = v(X₀) − ω × X₀.
    """
    p, t, b = (np.asarray(v, dtype=float) for v in (seam_point, travel, bisector))
    omega = gains.angle * (np.cross(weld.travel, t) + np.cross(weld.bisector, b))
    offset = p - weld.contact
    offset -= (offset @ t) * t
    v_contact = speed_m_s * t + gains.position * offset
    return np.concatenate([v_contact - np.cross(omega, weld.contact), omega])


def camera_on_seam(point: Array, travel: Array, bisector: Array, weld: WeldGeometry) -> Array:
    """T_frame_camera (4, 4): the camera pose that puts the taught ``weld``'s contact point at the seam point
    ``point`` with the seam frame (``travel``, ``bisector``) given in that frame (world, part, ...)."""
    t = np.asarray(travel, dtype=float) / np.linalg.norm(travel)
    b = np.asarray(bisector, dtype=float) - (np.asarray(bisector) @ t) * t
    b /= np.linalg.norm(b)
    frame = np.stack([t, b, np.cross(t, b)], axis=1)
    taught = np.stack([weld.travel, weld.bisector, weld.lateral], axis=1)
    T = np.eye(4)
    T[:3, :3] = frame @ taught.T
    T[:3, 3] = np.asarray(point, dtype=float) - T[:3, :3] @ weld.contact
    return T
