"""Which drawn starts a sweep can servo from in the cell: the arm must reach the start from the taught
configuration, and at the start its own body must not hide the trihedron from its camera.

These come on top of the kinematic checks of :func:`vs_lines.studies.sweep.initial_offset` (the lines in view,
the camera inside the trihedron's octant): a start that fails one is redrawn, and the reasons are counted.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from vs_lines import cell as vc
from vs_lines import robot as vr
from vs_lines.geometry.vectors import Array

#: Why a start was redrawn in the cell.
REJECTIONS = ("unreachable", "self_occluded")


@dataclass
class StartCheck:
    """``check(T_part_camera) → bool``, counting the refused starts by reason in ``rejected``.

    Attributes:
        cell: the live cell (its arm is moved to each start tried).
        robot: the Pinocchio twin, for inverse kinematics seeded from ``q_taught``.
        T_world_part: (4, 4) the part's pose [m].
        q_taught: (6,) joint positions of the taught pose [rad].
        rejected: starts refused so far, by reason (:data:`REJECTIONS`).
    """

    cell: vc.Cell
    robot: vr.RobotModel
    T_world_part: Array
    q_taught: Array
    rejected: Counter[str] = field(default_factory=Counter)

    def __call__(self, T_part_camera: Array) -> bool:
        try:
            q = vr.solve_ik(self.robot, self.T_world_part @ T_part_camera, self.q_taught)
        except vr.UnreachableError:
            self.rejected["unreachable"] += 1
            return False
        vc.set_joint_positions(self.cell, q)
        if vc.arm_occlusion(self.cell).occluded:
            self.rejected["self_occluded"] += 1
            return False
        return True

    def take_counts(self) -> dict[str, int]:
        """The counts since the last call, every reason listed; resets them."""
        counts = {reason: self.rejected[reason] for reason in REJECTIONS}
        self.rejected.clear()
        return counts
