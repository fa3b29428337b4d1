"""Rigid transforms as 4×4 homogeneous matrices, batched over leading dimensions.

``T_ab`` maps coordinates in frame b to frame a: X_a = R_ab X_b + t_ab. Screws are (v, ω), linear first.
"""

from __future__ import annotations

import math

import numpy as np

from vs_lines.errors import GeometryError
from vs_lines.geometry.vectors import Array, cross, dot, norm, skew, unit

_SMALL = 1e-8  # [rad] below this angle the series expansions are exact to double precision


def so3_exp(rotation_vector: Array) -> Array:
    """Rodrigues: exp([r]×) for rotation vectors r (..., 3) [rad]; shape (..., 3, 3)."""
    r = np.asarray(rotation_vector, dtype=float)
    theta = norm(r)[..., None, None]
    small = theta < _SMALL
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta**2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - theta**2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    K = skew(r)
    return np.eye(3) + a * K + b * (K @ K)


def so3_log(R: Array) -> Array:
    """The rotation vector r (..., 3) [rad] with exp([r]×) = R, its angle in [0, π]."""
    R = np.asarray(R, dtype=float)
    cos_theta = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    theta = np.arccos(cos_theta)
    axis_sin = 0.5 * np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1
    )  # = sin(θ) · axis
    sin_theta = np.sin(theta)
    near_pi = cos_theta < -0.99
    scale = np.where(theta < _SMALL, 1.0 + theta**2 / 6.0, theta / np.where(sin_theta == 0, 1.0, sin_theta))
    r = scale[..., None] * axis_sin
    if np.any(near_pi):
        # Near π, sin θ vanishes: take the axis from the symmetric part, R + Rᵀ = 2 cosθ I + 2(1 − cosθ) n nᵀ.
        sym = (R + np.swapaxes(R, -1, -2)) / 2.0 - cos_theta[..., None, None] * np.eye(3)
        col = np.argmax(np.diagonal(sym, axis1=-2, axis2=-1), axis=-1)
        n = np.take_along_axis(sym, col[..., None, None], axis=-1)[..., 0]
        with np.errstate(invalid="ignore", divide="ignore"):  # rows far from π are not used
            n = n / norm(n)[..., None]
        n = np.where((dot(n, axis_sin) < 0)[..., None], -n, n)
        r = np.where(near_pi[..., None], theta[..., None] * n, r)
    return r


def se3_exp(screw: Array) -> Array:
    """exp of the twist (v, ω) (..., 6): the pose reached after 1 s at constant body screw; (..., 4, 4).

    R = exp([ω]×) (Rodrigues) and t = V v with V = I + b [ω]× + c [ω]×², b = (1 − cos θ)/θ², c = (θ − sin θ)/θ³,
    θ = ‖ω‖ (Murray, Li & Sastry, eq 2.36). A single screw (6 numbers, e.g. shape (6,) or (1, 6)) takes a
    scalar route (:func:`_se3_exp_one`), about 50× faster than the batched array maths.
    """
    xi = np.asarray(screw, dtype=float)
    if xi.size == 6:
        return _se3_exp_one(xi.reshape(6)).reshape(xi.shape[:-1] + (4, 4))
    v, w = xi[..., :3], xi[..., 3:]
    theta = norm(w)[..., None, None]
    small = theta < _SMALL
    safe = np.where(small, 1.0, theta)
    b = np.where(small, 0.5 - theta**2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    c = np.where(small, 1.0 / 6.0 - theta**2 / 120.0, (safe - np.sin(safe)) / safe**3)
    K = skew(w)
    K2 = K @ K
    T = np.zeros(xi.shape[:-1] + (4, 4))
    T[..., :3, :3] = so3_exp(w)
    T[..., :3, 3] = ((np.eye(3) + b * K + c * K2) @ v[..., None])[..., 0]
    T[..., 3, 3] = 1.0
    return T


#: [rad] below this angle the scalar route uses the series of its coefficients to θ⁴ (next terms < 3e-16)
_SERIES = 1e-2


def exp_coefficients(theta: float) -> tuple[float, float, float]:
    """a = sin θ / θ, b = (1 − cos θ) / θ² = 2 sin²(θ/2) / θ², c = (θ − sin θ) / θ³ of the SE(3) exponential,
    for one angle θ ≥ 0 [rad]. Below 1e-2 rad by their Taylor series to θ⁴, where the closed forms lose digits
    to cancellation; b by its half-angle form, which has none."""
    if theta < _SERIES:
        t2 = theta * theta
        return (1.0 - t2 / 6.0 * (1.0 - t2 / 20.0), 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0),
                1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0))
    sin, half = math.sin(theta), math.sin(0.5 * theta) / theta
    return sin / theta, 2.0 * half * half, (theta - sin) / (theta * theta * theta)


def _identity_plus(p: float, q: float, w: tuple[float, float, float]) -> list[list[float]]:
    """I + p [w]× + q [w]×² as nested lists, with [w]×² = w wᵀ − ‖w‖² I."""
    x, y, z = w
    t2 = x * x + y * y + z * z
    return [[1.0 + q * (x * x - t2), q * x * y - p * z, q * x * z + p * y],
            [q * x * y + p * z, 1.0 + q * (y * y - t2), q * y * z - p * x],
            [q * x * z - p * y, q * y * z + p * x, 1.0 + q * (z * z - t2)]]


def _se3_exp_one(xi: Array) -> Array:
    """:func:`se3_exp` of one screw (6,) in scalar floating point: R = I + a K + b K², V = I + b K + c K²."""
    vx, vy, vz, wx, wy, wz = xi.tolist()
    a, b, c = exp_coefficients(math.sqrt(wx * wx + wy * wy + wz * wz))
    R = _identity_plus(a, b, (wx, wy, wz))
    V = _identity_plus(b, c, (wx, wy, wz))
    t = [row[0] * vx + row[1] * vy + row[2] * vz for row in V]
    return np.array([R[0] + [t[0]], R[1] + [t[1]], R[2] + [t[2]], [0.0, 0.0, 0.0, 1.0]])


def make_pose(R: Array, t: Array) -> Array:
    """The homogeneous matrix of rotation R (..., 3, 3) and translation t (..., 3)."""
    R = np.asarray(R, dtype=float)
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = t
    T[..., 3, 3] = 1.0
    return T


def inverse(T: Array) -> Array:
    """T⁻¹ for rigid transforms (..., 4, 4)."""
    R_inv = np.swapaxes(T[..., :3, :3], -1, -2)
    return make_pose(R_inv, -(R_inv @ T[..., :3, 3:4])[..., 0])


def transform_points(T: Array, points: Array) -> Array:
    """X_a = R X_b + t for points (..., 3) in frame b, with T = T_ab."""
    return (T[..., :3, :3] @ points[..., None])[..., 0] + T[..., :3, 3]


def pose_error(T: Array, T_ref: Array) -> tuple[Array, Array]:
    """Translation error [m] and rotation angle [rad] of pose T against T_ref (both T_world_frame)."""
    translation = norm(T[..., :3, 3] - T_ref[..., :3, 3])
    relative = np.swapaxes(T_ref[..., :3, :3], -1, -2) @ T[..., :3, :3]
    return translation, norm(so3_log(relative))


def look_at(eye: object, view_direction: object, up: object) -> Array:
    """Camera pose T_world_camera at ``eye`` looking along ``view_direction``, with ``up`` up in the image.

    Camera axes follow the computer-vision convention: z forward (along ``view_direction``), y down (image y
    points opposite to ``up``), x right (x = y × z).
    """
    z = unit(view_direction, "view_direction")
    up_vector = unit(up, "up")
    down = -(up_vector - (up_vector @ z) * z)
    if np.linalg.norm(down) < 1e-6:
        raise GeometryError(f"up {up_vector.tolist()} is parallel to view_direction {z.tolist()}: "
                            "choose an up direction that is not along the line of sight")
    y = down / np.linalg.norm(down)
    x = cross(y, z)
    return make_pose(np.stack([x, y, z], axis=1), np.asarray(eye, dtype=float))
