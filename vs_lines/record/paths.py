"""The one entity-path scheme of every vs-lines recording (rerun), and its timeline.

::

    world/part/plates          Mesh3D, static: the part's faces (part frame = world frame of a recording)
    world/part/edges           LineStrips3D, static: the observed lines (x, y, z edges in red, green, blue)
    world/camera               Transform3D over time: T_part_camera
    world/camera/image         Pinhole, static (frustum in 3D, the image plane in 2D), and the Image if rendered
    world/camera/image/lines   LineStrips2D over time: the lines seen (detected or ideal)
    world/camera/image/desired LineStrips2D, static: the taught lines
    world/camera/image/junction, .../laser   Points2D over time
    world/camera_path          LineStrips3D: the camera trajectory
    world/laser                LineStrips3D over time: the beam from its origin to the spot
    world/arm/<body>           Transform3D over time: T_part_body; .../<i> its geoms, static (in the cell)
    plots/...                  Scalars over time: the paper's plots (see the constants below)
    world/weld/<seam>/true, .../bead, .../measured   the weld: the true seam, the bead, the measured seam
    plots/weld/<seam>/lateral, .../standoff          Scalars over the weld's time [mm]
    teaching/record            TextDocument, static: what teaching found (JSON: intrinsics, laser line, k, part)
    teaching/image             EncodedImage, static: the taught frame
"""

TIMELINE = "sim_time"  #: duration timeline [s]

PLATES = "world/part/plates"
EDGES = "world/part/edges"
CAMERA = "world/camera"
IMAGE = "world/camera/image"
IMAGE_LINES = "world/camera/image/lines"
DESIRED_LINES = "world/camera/image/desired"
JUNCTION = "world/camera/image/junction"
LASER_SPOT = "world/camera/image/laser"
CAMERA_PATH = "world/camera_path"
LASER_BEAM = "world/laser"
ARM = "world/arm"  #: the arm and its tools, one entity per body (the cell only)
WELD = "world/weld"
TEACHING_RECORD = "teaching/record"  #: what teaching found, JSON (the replay plant reads it back)
TEACHING_IMAGE = "teaching/image"  #: the taught frame
WELD_PLOTS = "plots/weld"

ROTATION_CONTROL = "plots/control/rotation"  #: Ω [rad/s], eq (43)
TRANSLATION_CONTROL = "plots/control/translation"  #: V = V_h + V_l [m/s], eqs (49), (53)
ORIENTATION_ERROR = "plots/errors/orientation"  #: Σ‖u − u*‖
IMAGE_ERROR = "plots/errors/image"  #: Σ‖h − h*‖
LASER_ERROR = "plots/laser/error_px"  #: |s − s*| [px] (a panel of its own: pixels, not unitless)
SCREW_V = "plots/screw/v"  #: a replay's camera screw, linear part [m/s], camera frame
SCREW_OMEGA = "plots/screw/omega"  #: a replay's camera screw, angular part [rad/s], camera frame
ACCURACY_TRANSLATION = "plots/accuracy/translation_mm"  #: a replay's stated bound on the pose [mm]
ACCURACY_ROTATION = "plots/accuracy/rotation_deg"  #: a replay's stated bound on the rotation [deg]
LYAPUNOV_U = "plots/lyapunov/L_u"
LYAPUNOV_H = "plots/lyapunov/L_h"

EDGE_COLORS = [[230, 60, 60], [60, 200, 80], [70, 110, 240]]  #: x, y, z edges (more lines cycle)
#: Each scalar series' own colour and name in the plots (errors, Lyapunov functions, stated bounds): two series
#: that share a panel never share a colour.
ERROR_STYLES = {ORIENTATION_ERROR: ([240, 160, 40], "Σ‖u−u*‖"), IMAGE_ERROR: ([80, 180, 240], "Σ‖h−h*‖"),
                LASER_ERROR: ([230, 70, 160], "|s−s*| [px]"), LYAPUNOV_U: ([240, 160, 40], "L_u"),
                LYAPUNOV_H: ([80, 180, 240], "L_h"), ACCURACY_TRANSLATION: ([120, 220, 120], "translation [mm]"),
                ACCURACY_ROTATION: ([200, 120, 240], "rotation [°]")}
