"""Camera and laser settings shared by the MuJoCo cell (:mod:`vs_lines.cell.config`), the ideal-camera simulator
(:mod:`vs_lines.kinematic.sensors`) and the scenario files (:data:`vs_lines.config.scenario.SCHEMA`): each
default and valid range is written here once and read by all three.

Units: degrees for user-facing angles, metres, pixels. Imports numpy only (through :mod:`vs_lines.validation`).
"""

from __future__ import annotations

from typing import Literal, get_args

from vs_lines.validation import Spec

#: Vertical field of view of the eye-in-hand camera [deg]; f = (H / 2) / tan(fovy / 2) needs fovy < 180°.
FOVY_DEG = Spec("float", 60.0, 0.0, 179.0, open_low=True, unit="deg")
#: Image width and height [px]; the vision needs a few pixels per edge, the renderer's buffer caps the size.
WIDTH_PX = Spec("int", 640, 16, 8192, unit="px")
HEIGHT_PX = Spec("int", 480, 16, 8192, unit="px")
#: An infinite image plane (the ideal camera only): no line ever leaves the view.
UNBOUNDED = Spec("bool", False)
#: Share of an edge's segment that must project inside the image for the edge to count as seen.
MIN_VISIBLE_FRACTION = Spec("float", 0.25, 0.0, 1.0, open_low=True)

#: The camera's fields, by the name the camera dataclasses give them.
CAMERA = {"fovy_deg": FOVY_DEG, "width": WIDTH_PX, "height": HEIGHT_PX}

#: How the cell's arm follows joint velocities: through actuators and physics, or integrated directly.
DRIVING = Spec("choice", "physics", choices=("physics", "kinematic"))
#: How the cell renders the eye-in-hand camera (:mod:`vs_lines.cell.render`): multisampled, one sample per
#: pixel, or one per frame averaged over the frames of a view held still; and whether each frame is rendered
#: while the last one is measured (one cycle more latency).
Profile = Literal["quality", "fast", "progressive"]
RENDER = Spec("choice", "progressive", choices=get_args(Profile))
RENDER_AHEAD = Spec("bool", True)
#: The render profile of ``vs-lines calibrate`` by default, not ``[cell] render``'s: every frame of a calibration
#: is a still, which quality renders once with 8-sample multisampling (progressive: 8 renders averaged, as long),
#: and its corners gave about half the errors (the tests' odd camera and ``translation``'s: focal lengths 0.01
#: against 0.02 %, principal point 0.05 against 0.09 px). Any of RENDER's choices may be asked for.
CALIBRATION_RENDER: Profile = "quality"
#: The side of the trihedron's plates, the seams' length [m] (``[part] plate_size``, in both simulators;
#: ``models/trihedron.xml``'s): at most 2 m, the arm must see and reach the part (the cell's floor is 5 m
#: across); the kinematic simulator takes the same range.
PLATE_SIZE_M = Spec("float", 0.4, 0.0, 2.0, open_low=True, unit="m")
#: The time constant τ_f of the loop's exponential feature filter (:mod:`vs_lines.loop.smoothing`) [s]; 0: none.
FEATURE_FILTER = Spec("float", 0.0, 0.0, 60.0, unit="s")
#: Physics time step of the cell [s].
TIMESTEP_S = Spec("float", 0.002, 0.0, 0.05, open_low=True, open_high=True, unit="s")

#: The laser mount, as in the MuJoCo cell: origin 6 cm along the camera's +x axis [m] ... Chosen from the
#: triangulation's physics (``scripts/laser_mount.py``, docs/figures/laser-mount.png): the spot moves
#: k = f·b/z² (× the plate's obliquity) pixels per metre of depth, so the depth floor is σ_s·z²/(f·b). At the
#: taught 0.5 m, b = 0.06 m gives k ≈ 130 px/m and a floor of 0.14 mm, already below the lateral floor the edges
#: leave (≈ 0.15 mm, their orientation's 0.02° at that distance): a longer baseline no longer shortens the pose
#: error there, while it sweeps the spot farther across the image with the depth, off the part from more starts,
#: and, welding at a few centimetres, out of the image (the weld needs the spot beside the torch's seam). A
#: longer mount for a farther or noisier camera is ``scenes/long_baseline.toml`` (b = 0.10 m, 5°).
LASER_BASELINE_M = Spec("float", 0.06, 0.0, 0.5, open_low=True, unit="m")
#: ... and the beam tilted 3° about the camera's y axis, towards the optical axis [deg]: it crosses the axis at
#: b / tan(3°) = 1.14 m, beyond the working range, so the spot stays on one side of the junction, ≈ 25-30 px
#: beside it at the taught 0.5–0.6 m, on a plate, away from the seams.
LASER_TILT_DEG = Spec("float", 3.0, -60.0, 60.0, unit="deg")
#: Outer radius of the rendered laser spot [m]: the rim of its Gaussian beam profile, whose 1/e² radius is 0.76
#: of it (:mod:`vs_lines.cell.spot_marker`); ≈ 5 px at the taught 0.6 m, where it is measured to ≈ 0.003–0.005 px
#: (more through a longer lens: docs/realism.md, *Depth from the laser*).
LASER_SPOT_RADIUS_M = Spec("float", 0.008, 0.0, 0.05, open_low=True, unit="m")
