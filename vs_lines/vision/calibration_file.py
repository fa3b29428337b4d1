"""Camera calibration files: OpenCV FileStorage YAML (what ``cv2.calibrateCamera`` users save, and what
``vs-lines calibrate`` writes) and ROS ``CameraInfo`` YAML (``camera_calibration``'s output), read with
OpenCV's ``cv2.FileStorage``.

Both hold ``image_width``, ``image_height`` and the matrices ``camera_matrix`` (3 × 3) and
``distortion_coefficients`` (1 × 4, 5 or more: OpenCV's order k1, k2, p1, p2, k3, ...), each a map of
``rows``, ``cols`` and ``data`` (row-major): OpenCV tags it ``!!opencv-matrix`` and adds ``dt``, ROS writes it
plain. An OpenCV file may also hold ``T_flange_camera`` (4 × 4): the camera's pose on the flange [m], from a
hand-eye calibration. ROS's ``distortion_model`` must be ``plumb_bob`` (or ``rational_polynomial`` with its
extra coefficients zero): that is OpenCV's five-coefficient model.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from vs_lines.errors import CalibrationError
from vs_lines.geometry.calibration import CameraCalibration
from vs_lines.geometry.vectors import Array
from vs_lines.io import read_text, write_text

#: The nodes every calibration file must hold.
REQUIRED = ("camera_matrix", "distortion_coefficients", "image_width", "image_height")
_MODELS = ("plumb_bob", "rational_polynomial")
_SHAPES = {"camera_matrix": ((3, 3),), "T_flange_camera": ((4, 4),)}


def read_calibration(path: str | Path) -> CameraCalibration:
    """The calibration in the YAML file ``path`` (OpenCV FileStorage or ROS CameraInfo).

    Raises:
        CalibrationError: the file is missing, unreadable or not YAML, or a node is missing or malformed; the
            message names the file and the node.
    """
    path = Path(path)
    text = read_text(path, CalibrationError, "no such calibration file", "not a readable YAML file")
    if not text.strip():
        raise CalibrationError(f"{path}: not a readable YAML file (it is empty)")
    if not text.lstrip().startswith("%YAML"):  # a ROS CameraInfo file has no directive; OpenCV < 5 needs one
        text = "%YAML:1.0\n" + text
    try:
        storage = cv2.FileStorage(text, cv2.FILE_STORAGE_READ | cv2.FILE_STORAGE_MEMORY | cv2.FILE_STORAGE_FORMAT_YAML)
    except Exception as exc:  # OpenCV's parser raises cv2.error, or a SystemError around it
        raise CalibrationError(f"{path}: not a readable YAML file ({_reason(exc)})") from None
    try:
        if not storage.isOpened() or not storage.root().isMap():
            raise CalibrationError(f"{path}: not a YAML map of calibration nodes (expected {', '.join(REQUIRED)})")
        missing = [name for name in REQUIRED if storage.getNode(name).empty()]
        if missing:
            raise CalibrationError(f"{path}: no node {', '.join(missing)}: an OpenCV FileStorage or ROS CameraInfo "
                                   f"calibration needs {', '.join(REQUIRED)}")
        _check_model(path, storage.getNode("distortion_model"))
        width, height = (_integer(path, name, storage.getNode(name)) for name in ("image_width", "image_height"))
        K = _matrix(path, "camera_matrix", storage.getNode("camera_matrix"))
        distortion = _coefficients(path, _matrix(path, "distortion_coefficients",
                                                 storage.getNode("distortion_coefficients")))
        mount = storage.getNode("T_flange_camera")
        T = None if mount.empty() else _matrix(path, "T_flange_camera", mount)
    finally:
        storage.release()
    try:
        return CameraCalibration(K, distortion, width, height, T)
    except CalibrationError as exc:
        raise CalibrationError(f"{path}: {exc}") from None


def write_calibration(path: str | Path, calibration: CameraCalibration) -> None:
    """Write ``calibration`` to ``path`` as OpenCV FileStorage YAML (what :func:`read_calibration` reads),
    composed in memory and written atomically (:func:`vs_lines.io.write_text`): a full disk leaves no empty file.

    Raises:
        OutputError: the write failed (exit 74), naming the file.
    """
    storage = cv2.FileStorage(".yaml", cv2.FILE_STORAGE_WRITE | cv2.FILE_STORAGE_MEMORY | cv2.FILE_STORAGE_FORMAT_YAML)
    storage.write("image_width", calibration.width)
    storage.write("image_height", calibration.height)
    storage.write("camera_matrix", np.asarray(calibration.K, dtype=float))
    storage.write("distortion_coefficients", np.asarray(calibration.distortion, dtype=float)[None])
    if calibration.T_flange_camera is not None:
        storage.write("T_flange_camera", np.asarray(calibration.T_flange_camera, dtype=float))
    write_text(Path(path), storage.releaseAndGetString())


def _reason(exc: Exception) -> str:
    """The last line of an OpenCV error (its parser's message), or the exception's own."""
    cause = exc.__cause__ or exc
    lines = [line.strip() for line in str(cause).strip().splitlines() if line.strip()]
    return lines[-1] if lines else type(exc).__name__


def _integer(path: Path, name: str, node: cv2.FileNode, most: int = 65536, unit: str = " [px]") -> int:
    """A positive integer node, at most ``most`` (an image side, a matrix's rows or columns).

    Raises:
        CalibrationError: anything else (a word, NaN, infinity, 1e300), naming the file and the node.
    """
    value = node.real() if node.isInt() or node.isReal() else float("nan")
    if not np.isfinite(value) or value != int(value) or not 1 <= value <= most:
        raise CalibrationError(f"{path}: node {name} must be an integer in [1, {most}]{unit}")
    return int(value)


def _matrix(path: Path, name: str, node: cv2.FileNode) -> Array:
    """A node of ``rows``, ``cols`` and row-major ``data`` (an OpenCV matrix or a ROS one) as (rows, cols)."""
    if not node.isMap() or any(node.getNode(key).empty() for key in ("rows", "cols", "data")):
        raise CalibrationError(f"{path}: node {name} must be a matrix: a map of rows, cols and data")
    rows, cols = (_integer(path, f"{name}.{key}", node.getNode(key), 64, "") for key in ("rows", "cols"))
    data = node.getNode("data")
    if not data.isSeq() or data.size() != rows * cols or rows < 1 or cols < 1:
        raise CalibrationError(f"{path}: node {name}: data must be a list of rows × cols = {rows * cols} numbers")
    values = np.array([data.at(i).real() if data.at(i).isInt() or data.at(i).isReal() else np.nan
                       for i in range(data.size())])
    if not np.all(np.isfinite(values)):
        raise CalibrationError(f"{path}: node {name}: data must be finite numbers")
    matrix = values.reshape(rows, cols)
    if name in _SHAPES and matrix.shape not in _SHAPES[name]:
        raise CalibrationError(f"{path}: node {name} must be {_SHAPES[name][0][0]} × {_SHAPES[name][0][1]}, got "
                               f"{rows} × {cols}")
    return matrix


def _coefficients(path: Path, matrix: Array) -> tuple[float, ...]:
    """OpenCV's (k1, k2, p1, p2, k3) from 4, 5 or more coefficients; the model's further terms must be zero."""
    values = matrix.ravel()
    if min(matrix.shape) != 1 or values.size < 4:
        raise CalibrationError(f"{path}: node distortion_coefficients must be a row of 4, 5 or more numbers "
                               f"(k1, k2, p1, p2[, k3, ...]), got {matrix.shape[0]} × {matrix.shape[1]}")
    if np.any(values[5:] != 0):
        raise CalibrationError(f"{path}: node distortion_coefficients: only OpenCV's five-coefficient model "
                               "(k1, k2, p1, p2, k3) is supported; the coefficients after the fifth must be 0")
    return tuple(np.concatenate([values, np.zeros(5)])[:5].tolist())


def _check_model(path: Path, node: cv2.FileNode) -> None:
    """ROS's ``distortion_model``, when present, must be one of OpenCV's polynomial models."""
    if node.empty():
        return
    model = node.string() if node.isString() else ""
    if model not in _MODELS:
        raise CalibrationError(f"{path}: node distortion_model = {model!r}: only {' or '.join(_MODELS)} "
                               "(OpenCV's polynomial model) is supported")
